// A shortcut for the common case of the bond update, for the threaded engine path: a Trent
// bond whose crack does not grow in this step (unbreakable; intact: beta = 0 makes the
// Griffith strength S(0) infinite, eq. 5; or cracked and below the criterion, with the linear
// damage law or with the exact one through the bond's DamageFactorMemo entry) is the secant law
// of eqs. 3-4 with the damage factors of the current crack, and nothing else happens. Every other case goes to
// update_trent_bond (src/bond/bond_law.hpp), the single definition of the law; a linear bond
// goes to update_linear_bond.
//
// The shortcut returns the same fn, fs, moment, beta, released, surface and broken as
// update_bond, to the bit (tests/unit/bond/test_bond_fast.cpp checks it on random inputs;
// energy and mode, which the engine reads only for broken bonds, are left at zero).
//
// BondBatch (below) runs the update for many bonds: the shortcut where it applies, except for
// the cracked breakable bonds of the linear law, whose shortcut test is the first trial of
// trent::advance_many, which makes it 8 at a time; advance_many for the rest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bond/bond_law.hpp"
#include "bond/trent_secant.hpp"

namespace dembond {

// The shortcut where it applies: true, with its result in out; false where the full update
// must decide. memo: bond k's entry (DamageFactorMemo), or null, where the exact law takes the
// full update.
inline bool trent_bond_shortcut(const TrentCement& m, const BondInput& in, DamageFactorMemo* memo, std::size_t k,
                                BondUpdate& out) {
    if (!(in.beta < in.alpha)) return false;
    // the linear law's factors (and the intact ones) inline; the exact law's through the memo
    trent::DamageFactors factors;
    if (m.damage_law == DamageLaw::linear || in.beta <= 0.0)
        factors = trent::damage_factors(m.damage_law, in.alpha, in.beta, in.delta);
    else if (memo) factors = memo->factors(k, m.damage_law, in.alpha, in.beta, in.delta);
    else return false;
    out = BondUpdate{};
    const trent::SecantForces f = trent::secant_forces(factors, trent::Stiffness{in.kn0, in.ks0, in.kr0},
                                                       trent::Displacements{in.un, in.us, in.theta_r});
    out.fn = f.fn;
    out.fs = f.fs;
    out.moment = f.moment;
    out.beta = in.beta;
    if (!in.breakable) return true;
    const trent::BondStress s = trent::bond_stress(m, in.R, in.alpha, in.beta, out.fn, out.fs, out.moment);
    // Cracked and breakable (trent::advance, step 1): the crack stays where the first trial is
    // below the Griffith strength; else the law grows it. The trial's numbers are the ones
    // advance computes, from the same functions.
    if (in.beta > 0.0) return trent::below_strength(m, s, trent::griffith_strength(m, in.beta * in.R));
    // Intact and breakable: it holds while its stresses are finite (trent::intact_holds).
    return trent::intact_holds<double>(trent::StressOf<double>{s.normal, s.shear}, 1.0 + m.nu > 0.0);
}

inline BondUpdate update_trent_bond_fast(const TrentCement& m, const BondInput& in, DamageFactorMemo* memo = nullptr,
                                         std::size_t k = 0) {
    BondUpdate out;
    if (trent_bond_shortcut(m, in, memo, k, out)) return out;
    return update_trent_bond(m, in);
}

inline BondUpdate update_bond_fast(const BondMaterial& m, const BondInput& in, DamageFactorMemo* memo = nullptr,
                                   std::size_t k = 0) {
    return visit_bond_law(
        m, [&](const TrentCement& cement) { return update_trent_bond_fast(cement, in, memo, k); },
        [&](const LinearBondSprings& springs) { return update_linear_bond(springs, in); });
}

/// update_bond_fast for a batch of bonds, with advance for the ones the shortcut leaves run
/// together (trent::advance_many: the linear law's trials and arrest roots 8 at a time): the
/// same results, to the bit. The caller fills `in`, `material` (index into the materials) and
/// `bond` (the bond numbers, for the memo), runs it, and reads `out`.
class BondBatch {
public:
    std::vector<BondInput> in;
    std::vector<std::int32_t> material;
    std::vector<std::size_t> bond;
    std::vector<BondUpdate> out;

    void clear() {
        in.clear();
        material.clear();
        bond.clear();
    }
    void run(const BondMaterial* materials, DamageFactorMemo* memo) {
        out.resize(in.size());
        args_.clear();
        arg_of_.clear();
        for (std::size_t q = 0; q < in.size(); ++q) {
            const BondInput& b = in[q];
            visit_bond_law(
                materials[material[q]],
                [&](const TrentCement& cement) {
                    // A cracked breakable bond under the linear law: the shortcut's test is the
                    // first trial of advance_many, which makes it 8 at a time.
                    const bool in_lanes =
                        cement.damage_law == DamageLaw::linear && b.breakable && b.beta > 0.0 && b.beta < b.alpha;
                    if (!in_lanes && trent_bond_shortcut(cement, b, memo, bond[q], out[q])) return;
                    args_.push_back(trent::AdvanceArgs{&cement, trent::Geometry{b.R, b.alpha, b.delta},
                                                       trent::Stiffness{b.kn0, b.ks0, b.kr0},
                                                       trent::Displacements{b.un, b.us, b.theta_r}, b.beta, b.dt,
                                                       b.breakable});
                    arg_of_.push_back(q);
                },
                [&](const LinearBondSprings& springs) { out[q] = update_linear_bond(springs, b); });
        }
        results_.resize(args_.size());
        trent::advance_many(args_.data(), args_.size(), results_.data());
        for (std::size_t a = 0; a < args_.size(); ++a) out[arg_of_[a]] = bond_update_of(results_[a]);
    }

private:
    std::vector<trent::AdvanceArgs> args_;
    std::vector<std::size_t> arg_of_;
    std::vector<trent::StepResult> results_;
};

}  // namespace dembond
