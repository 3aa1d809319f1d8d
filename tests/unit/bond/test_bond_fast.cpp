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
        const BondUpdate a = update_bond(m, in), b = update_bond_fast(m, in);
        ASSERT_TRUE(same(a.fn, b.fn) && same(a.fs, b.fs) && same(a.moment, b.moment) && same(a.beta, b.beta) &&
                    same(a.released, b.released) && same(a.surface, b.surface) && a.broken == b.broken)
            << "trial " << trial << ": fn " << a.fn << " vs " << b.fn << ", fs " << a.fs << " vs " << b.fs << ", beta "
            << a.beta << " vs " << b.beta << ", broken " << a.broken << " vs " << b.broken;
        if (a.broken) {
            EXPECT_EQ(a.mode, b.mode) << "trial " << trial;
            ++broken;
        }
        ++compared;
    }
    EXPECT_EQ(compared, 200000);
    EXPECT_GT(broken, 100) << "the random bonds should include some that break";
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
