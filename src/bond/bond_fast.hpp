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
#pragma once

#include "bond/bond_law.hpp"
#include "bond/trent_secant.hpp"

namespace dembond {

// memo: bond k's entry (DamageFactorMemo), or null, where the exact law takes the full update.
inline BondUpdate update_trent_bond_fast(const TrentCement& m, const BondInput& in, DamageFactorMemo* memo = nullptr,
                                         std::size_t k = 0) {
    if (in.beta < in.alpha) {
        // the linear law's factors (and the intact ones) inline; the exact law's through the memo
        trent::DamageFactors factors;
        if (m.damage_law == DamageLaw::linear || in.beta <= 0.0)
            factors = trent::damage_factors(m.damage_law, in.alpha, in.beta, in.delta);
        else if (memo) factors = memo->factors(k, m.damage_law, in.alpha, in.beta, in.delta);
        else return update_trent_bond(m, in);
        BondUpdate out;
        const trent::SecantForces f = trent::secant_forces(factors, trent::Stiffness{in.kn0, in.ks0, in.kr0},
                                                           trent::Displacements{in.un, in.us, in.theta_r});
        out.fn = f.fn;
        out.fs = f.fs;
        out.moment = f.moment;
        out.beta = in.beta;
        if (!in.breakable) return out;
        if (in.beta > 0.0) {
            // Cracked and breakable (trent::advance, step 1): the crack stays where the first
            // trial is below the Griffith strength; else the law grows it. The trial's numbers
            // are the ones advance computes, from the same functions.
            const trent::BondStress s = trent::bond_stress(m, in.R, in.alpha, in.beta, out.fn, out.fs, out.moment);
            if (trent::below_strength(m, s, trent::griffith_strength(m, in.beta * in.R))) return out;
            return update_trent_bond(m, in);
        }
        // Intact and breakable: it holds while its stresses are finite (trent::intact_holds).
        const trent::BondStress s = trent::bond_stress(m, in.R, in.alpha, in.beta, out.fn, out.fs, out.moment);
        if (trent::intact_holds<double>(trent::StressOf<double>{s.normal, s.shear}, 1.0 + m.nu > 0.0)) return out;
    }
    return update_trent_bond(m, in);
}

inline BondUpdate update_bond_fast(const BondMaterial& m, const BondInput& in, DamageFactorMemo* memo = nullptr,
                                   std::size_t k = 0) {
    return visit_bond_law(
        m, [&](const TrentCement& cement) { return update_trent_bond_fast(cement, in, memo, k); },
        [&](const LinearBondSprings& springs) { return update_linear_bond(springs, in); });
}

}  // namespace dembond
