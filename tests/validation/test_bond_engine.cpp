// The Trent bond inside the engine (issue 3): objectivity under a large rigid rotation,
// the energy balance of one bond pulled to failure, and rate dependence of the peak force.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dembond/generate.hpp"
#include "dembond/series.hpp"
#include "dembond/simulation.hpp"
#include "dembond/trent_bond.hpp"

namespace {

using namespace dembond;

// Two disks of radius 1 mm, centres 2.1 mm apart (delta = 0.05), joined by one Trent bond
// with alpha = 0.5 and an initial crack of 0.2 alpha; disk 0 in group 0, disk 1 in group 1.
World bonded_pair(double beta0_fraction = 0.2, bool breakable = true) {
    World w;
    w.cell = Cell::rectangle(1.0, 1.0, false, false);
    w.disk_material.kn = 1e9;
    w.add_disk({0.0, 0.0}, 1e-3, 2650.0);
    w.add_disk({2.1e-3, 0.0}, 1e-3, 2650.0);
    w.add_group("first");
    w.add_group("second");
    w.disks.groups[0] = 1u;
    w.disks.groups[1] = 2u;
    BondingSpec spec;
    spec.enabled = true;
    spec.material.law = TrentCement{.E = 1e9, .nu = 0.25, .T = 10.0, .crack_speed = 10.0};
    spec.material.breakable = breakable;
    spec.alpha = {0.5, 0.5};
    spec.initial_crack = {beta0_fraction, beta0_fraction};
    Random rng(1);
    EXPECT_EQ(bond_close_pairs(w, spec, rng), 1u);
    return w;
}

TEST(BondInEngine, RigidRotationByALargeAngleCarriesNoForce) {
    // Both disks are driven along the exact rigid rotation of the pair about its midpoint:
    // each step the prescribed velocities are the chords of the rotation, so the centre
    // distance stays exact and the disks spin at the same rate. An objective bond law then
    // carries no force. (Lever arms equal to the radii instead of the gap's middle would
    // give a shear displacement of about gap * angle = 0.1 mm * 3 rad here: 1.4e-1 of the
    // centre distance.)
    Simulation sim(bonded_pair(0.2, false), SimulationOptions::from_environment());
    World& w = sim.world();
    w.dt = 1e-7;
    const double omega = 1e4;  // rad/s: omega dt = 1e-3 per step
    const Vec2 centre{1.05e-3, 0.0};
    const double c = std::cos(omega * w.dt), s = std::sin(omega * w.dt);
    const int steps = 3000;  // 3 rad
    const double length = norm(w.disks.position[1] - w.disks.position[0]);
    for (int k = 0; k < steps; ++k) {
        Controls ctl;
        for (int d = 0; d < 2; ++d) {
            const Vec2 r = w.disks.position[d] - centre;
            const Vec2 turned{c * r.x - s * r.y, s * r.x + c * r.y};
            ctl.prescribed.push_back(PrescribedVelocity{d, (turned - r) / w.dt, omega});
        }
        sim.set_controls(ctl);
        sim.step();
    }
    const Vec2 b = w.disks.position[1] - w.disks.position[0];
    EXPECT_NEAR(std::atan2(b.y, b.x), 3.0, 1e-9);  // turned by 3 rad
    ASSERT_EQ(w.bonds.size(), 1u);
    const double ks_scale = w.bonds.ks0[0] * length;  // force of a shear equal to the length
    // chord vs arc: the residual shear is |b| (omega dt)^2 angle / 6 = 1.5e-6 |b|
    EXPECT_LT(std::abs(w.bonds.shear[0]), 2e-6 * length);
    EXPECT_LT(std::abs(w.bonds.fs[0]), 2e-6 * ks_scale);
    EXPECT_LT(std::abs(w.bonds.fn[0]), 1e-9 * ks_scale);
    EXPECT_LT(std::abs(w.bonds.rolling[0]), 1e-12);
    EXPECT_LT(std::abs(w.bonds.moment[0]), 1e-12 * ks_scale * length);
}

// Pulls disk 1 away from the held disk 0 at speed v until the bond breaks; returns the
// peak bond force and checks the energy balance on the way.
double pull_to_failure(double v, double dt, bool check_energy) {
    Simulation sim(bonded_pair(), SimulationOptions::from_environment());
    World& w = sim.world();
    w.dt = dt;
    Controls ctl;
    ctl.prescribed = {PrescribedVelocity{0, {0.0, 0.0}, 0.0}, PrescribedVelocity{1, {v, 0.0}, 0.0}};
    sim.set_controls(ctl);
    double peak = 0.0, max_imbalance = 0.0, max_work = 0.0;
    for (int k = 0; k < 2'000'000 && w.bonds.size() == 1; ++k) {
        sim.step();
        if (w.bonds.size() == 1) peak = std::max(peak, w.bonds.fn[0]);
        // work done by the pulling agent = strain energy stored + energy released by the crack
        const double stored = bond_energy(w);
        max_imbalance = std::max(max_imbalance, std::abs(w.boundary_work - stored - w.fracture_work));
        max_work = std::max(max_work, w.boundary_work);
    }
    EXPECT_EQ(w.bonds.size(), 0u) << "the bond should break";
    EXPECT_EQ(w.bonds_broken, 1);
    if (check_energy) {
        EXPECT_GT(w.fracture_work, 0.0);
        EXPECT_EQ(bond_energy(w), 0.0);
        // The agent's work is a rectangle rule on the force history (force at the start of
        // each step times the step's displacement): first order in the opening per step,
        // v dt = 2e-10 m against openings of ~1e-5 m here.
        EXPECT_LT(max_imbalance, 1e-3 * max_work);
        EXPECT_NEAR(w.boundary_work, w.fracture_work, 1e-3 * w.fracture_work);
    }
    return peak;
}

TEST(BondInEngine, EnergyBalanceOfOneBondPulledToFailure) { pull_to_failure(0.01, 2e-8, true); }

TEST(BondInEngine, PeakForceRisesWithTheLoadingRate) {
    // lambda = v/d = 0.001, 0.02, 0.1 with d = 10 m/s. The quasi-static strength of the
    // initial crack: 2 alpha R S(beta0 R) with S from eq. 5.
    TrentCement m;
    m.E = 1e9;
    m.nu = 0.25;
    m.T = 10.0;
    const double strength = 2.0 * 0.5e-3 * trent::griffith_strength(m, 0.1e-3);
    const double slow = pull_to_failure(0.01, 2e-8, false);
    const double medium = pull_to_failure(0.2, 2e-8, false);
    const double fast = pull_to_failure(1.0, 2e-8, false);
    EXPECT_NEAR(slow / strength, 1.0, 0.01);  // slow: the crack starts at the quasi-static strength
    EXPECT_GT(medium, 1.2 * slow);
    EXPECT_GT(fast, 2.5 * medium);  // measured: 1.36 and 4.4 times the strength
}

}  // namespace
