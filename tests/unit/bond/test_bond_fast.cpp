// The threaded path's bond shortcut (src/bond/bond_fast.hpp) against the law itself
// (update_bond): the same numbers to the bit on random bonds of every kind, and the shortcut
// taken where it should be (docs/performance.md).
#include <gtest/gtest.h>

#include <cstring>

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

}  // namespace
}  // namespace dembond
