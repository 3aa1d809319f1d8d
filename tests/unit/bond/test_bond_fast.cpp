// The threaded path's bond shortcut (src/bond/bond_fast.hpp) against the law itself
// (update_bond): the same numbers to the bit on random bonds of every kind, and the shortcut
// taken where it should be (docs/performance.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <variant>
#include <vector>

#include "bond/bond_fast.hpp"
#include "dembond/generate.hpp"
#include "dembond/trent_bond.hpp"

namespace dembond {
namespace {

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(BondFast, EqualsTheLawOnRandomBonds) {
    Random rng(2024);
    // a few memo entries shared by all trials: each call meets a stale entry (another bond's
    // arguments) first, then the entry it just filled
    DamageFactorMemo memo;
    memo.resize(7);
    int compared = 0, broken = 0;
    for (int trial = 0; trial < 200000; ++trial) {
        TrentCement cement;
        cement.damage_law = trial % 3 == 0 ? DamageLaw::exact : DamageLaw::linear;
        cement.stress_measure = trial % 4 == 0 ? BondStressMeasure::ligament : BondStressMeasure::nominal;
        cement.E = std::pow(10.0, rng.uniform(6.0, 10.0));
        cement.nu = rng.uniform(0.0, 0.49);
        cement.T = std::pow(10.0, rng.uniform(-2.0, 2.0));
        cement.crack_speed = rng.uniform(10.0, 500.0);
        LinearBondSprings springs;
        springs.tensile_strength = rng.uniform(1.0, 1e3);
        BondMaterial m;
        if (trial % 11 == 0) m.law = springs;  // a linear bond, its springs those of the cement below
        else m.law = cement;
        const double R = rng.uniform(0.5e-3, 2e-3), alpha = rng.uniform(0.05, 0.9), delta = rng.uniform(0.005, 0.4);
        const trent::Stiffness k = trent::intact_stiffness(cement, R, alpha, delta);
        // intact, cracked, at and past the width, and the odd negative zero
        const int kind = trial % 6;
        const double beta = kind <= 1 ? 0.0 : kind == 2 ? -0.0 : kind == 5 ? alpha * rng.uniform(1.0, 1.2)
                                                                            : alpha * rng.uniform(0.0, 0.99);
        const double scale = std::pow(10.0, rng.uniform(-9.0, -4.0));
        const BondInput in{R, alpha, delta, k.kn, k.ks, k.kr, beta,
                           scale * rng.uniform(-1.0, 1.0), scale * rng.uniform(-1.0, 1.0),
                           scale / R * rng.uniform(-1.0, 1.0), rng.uniform(1e-8, 1e-5), trial % 2 == 0};
        const BondUpdate a = update_bond(m, in);
        const std::size_t entry = static_cast<std::size_t>(trial % 7);
        for (const BondUpdate& b : {update_bond_fast(m, in), update_bond_fast(m, in, &memo, entry),
                                    update_bond_fast(m, in, &memo, entry)})
            ASSERT_TRUE(same(a.fn, b.fn) && same(a.fs, b.fs) && same(a.moment, b.moment) && same(a.beta, b.beta) &&
                        same(a.released, b.released) && same(a.surface, b.surface) && a.broken == b.broken)
                << "trial " << trial << ": fn " << a.fn << " vs " << b.fn << ", fs " << a.fs << " vs " << b.fs
                << ", beta " << a.beta << " vs " << b.beta << ", broken " << a.broken << " vs " << b.broken;
        const BondUpdate b = update_bond_fast(m, in);
        if (a.broken) {
            EXPECT_EQ(a.mode, b.mode) << "trial " << trial;
            ++broken;
        }
        ++compared;
    }
    EXPECT_EQ(compared, 200000);
    EXPECT_GT(broken, 100) << "the random bonds should include some that break";
}

// The memo returns trent::damage_factors' bits for the arguments it is asked about, whatever its
// entry held before (another crack, another bond), and leaves the linear law alone.
TEST(BondFast, DamageMemoGivesTheExactLawOfItsArguments) {
    DamageFactorMemo memo;
    memo.resize(2);
    const auto same_factors = [](const trent::DamageFactors& x, const trent::DamageFactors& y) {
        return same(x.normal, y.normal) && same(x.shear, y.shear) && same(x.bending, y.bending);
    };
    for (const double beta : {0.1, 0.2, 0.2, 0.1, 0.0, 0.5, 0.3}) {
        const trent::DamageFactors want = trent::damage_factors(DamageLaw::exact, 0.5, beta, 0.05);
        EXPECT_TRUE(same_factors(memo.factors(0, DamageLaw::exact, 0.5, beta, 0.05), want)) << beta;
        // the same crack with another gap, in the same entry
        const trent::DamageFactors other = trent::damage_factors(DamageLaw::exact, 0.5, beta, 0.01);
        EXPECT_TRUE(same_factors(memo.factors(0, DamageLaw::exact, 0.5, beta, 0.01), other)) << beta;
    }
    // exact at beta = 0.25 of 0.5 is not the linear 0.5 (the laws differ at this width)
    const trent::DamageFactors exact = memo.factors(1, DamageLaw::exact, 0.5, 0.25, 0.05);
    const trent::DamageFactors linear = memo.factors(1, DamageLaw::linear, 0.5, 0.25, 0.05);
    EXPECT_EQ(linear.normal, 0.5);
    EXPECT_LT(exact.normal, 0.45);
    // an index past the entries is computed directly
    EXPECT_TRUE(same_factors(memo.factors(9, DamageLaw::exact, 0.5, 0.25, 0.05), exact));
}

TEST(BondFast, UnbreakableIntactTrentIsTheSecantLaw) {
    BondMaterial m;
    m.breakable = false;
    const trent::Stiffness k = trent::intact_stiffness(TrentCement{}, 1e-3, 0.5, 0.05);
    const BondInput in{1e-3, 0.5, 0.05, k.kn, k.ks, k.kr, 0.0, 2e-7, -1e-7, 3e-4, 1e-6, false};
    const BondUpdate u = update_bond_fast(m, in);
    EXPECT_EQ(u.fn, k.kn * 2e-7);
    EXPECT_EQ(u.fs, k.ks * -1e-7);
    EXPECT_EQ(u.moment, k.kr * 3e-4);
    EXPECT_FALSE(u.broken);
    EXPECT_EQ(u.released, 0.0);
}

// BondBatch (the fast path's declined bonds, their trials and arrest roots 8 lanes at a time:
// trent::advance_many) gives update_bond's bits for every bond
// of a batch. The bonds are drawn at the criterion (sigma_e just above S at the old crack, or
// for one in five just below it), so that most cracks grow and stop inside the step, with
// cements that differ from bond to bond (E, nu, T, d, the stress measure, a residual ligament,
// the exact law in some), linear bonds among them, cracks from 1 % to all of the width, some
// unbreakable, and batches of 1 to 40 bonds (full groups of 8, a short last group, a single
// root), every other round with a damage memo (the exact law's shortcut through it). Every
// outcome of a step occurs: the crack stays, grows all the step, stops inside it, breaks.
TEST(BondFast, BatchGivesTheLawsBitsWithRootsEightAtATime) {
    Random rng(20261220);
    std::vector<BondMaterial> materials;
    for (int q = 0; q < 12; ++q) {
        TrentCement cement;
        cement.damage_law = q % 5 == 4 ? DamageLaw::exact : DamageLaw::linear;
        cement.stress_measure = q % 3 == 1 ? BondStressMeasure::ligament : BondStressMeasure::nominal;
        cement.E = std::pow(10.0, rng.uniform(7.0, 10.0));
        cement.nu = rng.uniform(0.0, 0.45);
        cement.T = std::pow(10.0, rng.uniform(-1.0, 1.0));
        cement.crack_speed = rng.uniform(20.0, 300.0);
        if (q % 4 == 2) cement.residual_ligament = rng.uniform(0.05, 0.3);
        BondMaterial m;
        m.law = cement;
        materials.push_back(m);
    }
    BondMaterial linear;
    linear.law = LinearBondSprings{};
    materials.push_back(linear);
    std::size_t bonds = 0, arrested = 0, arrested_linear = 0;
    std::size_t outcomes[4] = {};  // by trent::Growth
    BondBatch batch;
    for (int round = 0; round < 3000; ++round) {
        batch.clear();
        const int n = 1 + static_cast<int>(rng.uniform(0.0, 40.0));
        for (int q = 0; q < n; ++q) {
            const int mat = static_cast<int>(rng.uniform(0.0, 11.999));
            const TrentCement& cement = std::get<TrentCement>(materials[static_cast<std::size_t>(mat)].law);
            const double R = rng.uniform(0.5e-3, 2e-3), alpha = rng.uniform(0.1, 0.9), delta = rng.uniform(0.01, 0.3);
            const double beta = alpha * (q % 9 == 8 ? rng.uniform(0.9, 1.05) : rng.uniform(0.01, 0.6));
            const trent::Stiffness k = trent::intact_stiffness(cement, R, alpha, delta);
            // a direction of loading (tension, shear, bending), scaled to sigma_e = S (1 + eps)
            const trent::Displacements unit{rng.uniform(0.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0) / R};
            const trent::SecantForces f =
                trent::secant_forces(trent::damage_factors(cement.damage_law, alpha, beta, delta), k, unit);
            const double sigma = trent::effective_stress(cement, trent::bond_stress(cement, R, alpha, beta, f.fn, f.fs, f.moment));
            const double off = q % 5 == 3 ? -rng.uniform(1e-6, 2e-2) : rng.uniform(1e-6, 2e-2);
            const double scale = trent::griffith_strength(cement, beta * R) / sigma * (1.0 + off);
            const bool to_linear = q % 13 == 12;
            batch.in.push_back(BondInput{R, alpha, delta, k.kn, k.ks, k.kr, beta, scale * unit.un, scale * unit.us,
                                         scale * unit.theta_r, rng.uniform(1e-8, 1e-6), q % 17 != 16});
            batch.material.push_back(to_linear ? 12 : mat);
            batch.bond.push_back(static_cast<std::size_t>(q));
        }
        DamageFactorMemo memo;
        memo.resize(static_cast<std::size_t>(n));
        batch.run(materials.data(), round % 2 ? &memo : nullptr);
        ASSERT_EQ(batch.out.size(), batch.in.size());
        for (std::size_t q = 0; q < batch.in.size(); ++q) {
            const BondMaterial& m = materials[static_cast<std::size_t>(batch.material[q])];
            const BondUpdate want = update_bond(m, batch.in[q]), got = batch.out[q];
            // (the shortcut leaves energy and mode at zero: the engine reads them for broken bonds only)
            ASSERT_TRUE(same(want.fn, got.fn) && same(want.fs, got.fs) && same(want.moment, got.moment) &&
                        same(want.beta, got.beta) && same(want.released, got.released) &&
                        same(want.surface, got.surface) && want.broken == got.broken &&
                        (!want.broken || (same(want.energy, got.energy) && want.mode == got.mode)))
                << "round " << round << ", bond " << q << ": beta " << want.beta << " vs " << got.beta;
            ++bonds;
            if (const TrentCement* cement = std::get_if<TrentCement>(&m.law)) {
                const BondInput& in = batch.in[q];
                const trent::Geometry g{in.R, in.alpha, in.delta};
                const trent::Stiffness k{in.kn0, in.ks0, in.kr0};
                const trent::Displacements u{in.un, in.us, in.theta_r};
                const bool arrest = trent::start_advance(*cement, g, k, in.beta, u, in.dt, in.breakable).arrest;
                ++outcomes[static_cast<int>(trent::advance(*cement, g, k, in.beta, u, in.dt, in.breakable).growth)];
                arrested += arrest ? 1 : 0;
                arrested_linear += arrest && cement->damage_law == DamageLaw::linear ? 1 : 0;
            }
        }
    }
    // a third of the bonds were arrest roots (the others grew through the step or broke), most
    // of them on the lanes (the linear law)
    EXPECT_GT(arrested, bonds / 4) << bonds;
    EXPECT_GT(arrested_linear, arrested / 2);
    for (int growth = 0; growth < 4; ++growth) EXPECT_GT(outcomes[growth], bonds / 100) << "growth " << growth;
}

}  // namespace
}  // namespace dembond
