// The linear contact law (docs/model.md §4) by hand: one overlapping pair with given
// velocities, evaluated directly, through Simulation::refresh_forces and through one
// Simulation::step; the Coulomb cap; Newton's third law; and the conservation of total
// linear and angular momentum through frictional collisions without damping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "contact/linear_contact.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::disk_mass;
using testing::make_world;

// Relative tolerance for quantities computed from a handful of floating-point operations
// on inputs of order 1e-3 m (positions) and 1e8 N/m^2 (stiffness): the worst term is the
// overlap, a difference of numbers 10x larger than itself, so ~1e-15 relative; 1e-9 leaves
// ample room and still catches any wrong term (the smallest term tested is ~1e-3 of the total).
constexpr double kRel = 1e-9;

// The hand-worked pair used throughout (numbers chosen so that the geometry is exact):
//   branch vector i -> j  b = (1.2, 1.6) mm, |b| = 2.0 mm, n = (0.6, 0.8), t = perp(n) = (-0.8, 0.6)
//   radii 1.05 mm and 1.15 mm: overlap u = 2.2 - 2.0 = 0.2 mm
//   lever arms to the middle of the overlap: ai = 1.05 - 0.1 = 0.95 mm, aj = 1.15 - 0.1 = 1.05 mm
//   vi = (0.1, -0.2), vj = (-0.3, 0.4) m/s: vrel = vj - vi = (-0.4, 0.6)
//   vn = vrel . n = -0.24 + 0.48 = 0.24 m/s (separating)
//   vrel . t = 0.32 + 0.36 = 0.68 m/s; spins wi = 5, wj = -3 rad/s
//   vt = 0.68 - (wi ai + wj aj) = 0.68 - (4.75e-3 - 3.15e-3) = 0.6784 m/s
constexpr double kOverlap = 0.2e-3, kVn = 0.24, kVt = 0.6784;
const Vec2 kN{0.6, 0.8}, kT{-0.8, 0.6};
constexpr double kAi = 0.95e-3, kAj = 1.05e-3;

TEST(ContactLaw, HandComputedNormalAndShear) {
    const LinearContactLaw law{1e8, 5e7, 0.5};
    double history = 0.0;
    // cn = 1000, cs = 500 kg/(m s), dt = 1 us:
    //   normal = kn u - cn vn = 1e8 * 2e-4 - 1000 * 0.24 = 20000 - 240 = 19760 N/m
    //   trial shear spring = 0 - ks vt dt = -5e7 * 0.6784 * 1e-6 = -33.92 N/m  (|.| < mu Fn = 9880: sticks)
    //   shear = spring - cs vt = -33.92 - 339.2 = -373.12 N/m
    const ContactForce f = evaluate_linear_contact(law, kOverlap, kVn, kVt, 1000.0, 500.0, 1e-6, history);
    EXPECT_NEAR(f.normal, 19760.0, 19760.0 * kRel);
    EXPECT_NEAR(history, -33.92, 33.92 * kRel);
    EXPECT_NEAR(f.shear, -373.12, 373.12 * kRel);
}

TEST(ContactLaw, CoulombCapBothSigns) {
    const LinearContactLaw law{1e8, 5e7, 0.5};
    // Fn = 1e8 * 2e-4 = 20000 N/m, limit mu Fn = 10000 N/m. A spring at -9990 plus an
    // increment of -33.92 would exceed it: the spring is set to the limit, with no dashpot.
    double history = -9990.0;
    ContactForce f = evaluate_linear_contact(law, kOverlap, 0.0, kVt, 0.0, 500.0, 1e-6, history);
    EXPECT_DOUBLE_EQ(f.normal, 20000.0);
    EXPECT_DOUBLE_EQ(history, -10000.0);
    EXPECT_DOUBLE_EQ(f.shear, -10000.0);
    history = 9990.0;
    f = evaluate_linear_contact(law, kOverlap, 0.0, -kVt, 0.0, 500.0, 1e-6, history);
    EXPECT_DOUBLE_EQ(history, 10000.0);
    EXPECT_DOUBLE_EQ(f.shear, 10000.0);
    // Just below the limit it sticks and keeps the dashpot: -9960 - 33.92 = -9993.92.
    history = -9960.0;
    f = evaluate_linear_contact(law, kOverlap, 0.0, kVt, 0.0, 500.0, 1e-6, history);
    EXPECT_NEAR(history, -9993.92, 9993.92 * kRel);
    EXPECT_NEAR(f.shear, -9993.92 - 500.0 * kVt, 10400.0 * kRel);
    // Net tensile normal force (dashpot pulling while separating fast): no friction at all.
    history = 50.0;
    f = evaluate_linear_contact(law, 1e-6, 1.0, kVt, 1000.0, 500.0, 1e-6, history);
    EXPECT_DOUBLE_EQ(f.normal, 100.0 - 1000.0);
    EXPECT_DOUBLE_EQ(history, 0.0);
    EXPECT_DOUBLE_EQ(f.shear, 0.0);
}

TEST(ContactLaw, ViscousCoefficient) {
    // c = 2 zeta sqrt(m k): zeta 0.25, m 4 kg/m, k 1e8 N/m^2 -> 2 * 0.25 * 2e4 = 1e4
    EXPECT_DOUBLE_EQ(viscous_coefficient(0.25, 4.0, 1e8), 1e4);
    EXPECT_DOUBLE_EQ(viscous_coefficient(0.0, 4.0, 1e8), 0.0);
}

/// The hand-worked pair as a World, with disk i at xi.
World hand_pair(Vec2 xi, double zeta_n, double zeta_s) {
    World w = make_world(Cell{}, 1e8, 5e7, 0.5, zeta_n);
    w.disk_material.shear_damping_ratio = zeta_s;
    add_disk(w, xi, 1.05e-3, {0.1, -0.2}, 5.0);
    add_disk(w, xi + Vec2{1.2e-3, 1.6e-3}, 1.15e-3, {-0.3, 0.4}, -3.0);
    return w;
}

struct PairExpectation {
    double fn, fs;  // on j, along n and t
};

void expect_pair_forces(const World& w, const PairExpectation& e) {
    const auto& d = w.disks;
    const Vec2 fj = kN * e.fn + kT * e.fs;
    EXPECT_NEAR(d.force[1].x, fj.x, std::abs(e.fn) * kRel);
    EXPECT_NEAR(d.force[1].y, fj.y, std::abs(e.fn) * kRel);
    // Newton's third law: the force on i is exactly the opposite
    EXPECT_EQ(d.force[0].x, -d.force[1].x);
    EXPECT_EQ(d.force[0].y, -d.force[1].y);
    // moments: force on i is -fj at ai n from its centre, cross(ai n, -fs t) = -ai fs;
    // force on j is fj at -aj n: cross(-aj n, fs t) = -aj fs
    EXPECT_NEAR(d.moment[0], -kAi * e.fs, std::abs(kAi * e.fs) * 1e-7);
    EXPECT_NEAR(d.moment[1], -kAj * e.fs, std::abs(kAj * e.fs) * 1e-7);
    // both forces act at one point, so the total moment about the origin vanishes
    const double torque = cross(d.position[0], d.force[0]) + cross(d.position[1], d.force[1]) + d.moment[0] + d.moment[1];
    EXPECT_NEAR(torque, 0.0, std::abs(e.fn) * 1e-3 * 1e-9);
}

TEST(ContactForces, HandComputedThroughRefreshForces) {
    const double zn = 0.2, zs = 0.1;
    World w = hand_pair({0.01, 0.01}, zn, zs);
    const double mi = disk_mass(2650.0, 1.05e-3), mj = disk_mass(2650.0, 1.15e-3);
    const double meff = mi * mj / (mi + mj);
    const double cn = 2.0 * zn * std::sqrt(meff * 1e8), cs = 2.0 * zs * std::sqrt(meff * 5e7);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    // refresh_forces: no displacement increment, so the shear spring stays 0 and only the dashpot acts
    //   fn = kn u - cn vn, fs = 0 - cs vt
    expect_pair_forces(sim.world(), {1e8 * kOverlap - cn * kVn, -cs * kVt});
    EXPECT_EQ(sim.touching_pairs(), 1u);
    EXPECT_DOUBLE_EQ(sim.world().pairs.shear_force[0], 0.0);
}

TEST(ContactForces, HandComputedThroughStep) {
    // Start one step earlier, at x - v dt, with the forces cleared, so that the step moves
    // every disk by exactly v dt onto the hand-worked configuration and then evaluates it
    // with the shear increment -ks vt dt.
    const double dt = 1e-7, zn = 0.2, zs = 0.1;
    World w = hand_pair({0.01, 0.01}, zn, zs);
    for (std::size_t k = 0; k < 2; ++k) w.disks.position[k] -= w.disks.velocity[k] * dt;
    w.dt = dt;
    const double mi = disk_mass(2650.0, 1.05e-3), mj = disk_mass(2650.0, 1.15e-3);
    const double meff = mi * mj / (mi + mj);
    const double cn = 2.0 * zn * std::sqrt(meff * 1e8), cs = 2.0 * zs * std::sqrt(meff * 5e7);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    auto& d = sim.world().disks;
    for (std::size_t k = 0; k < 2; ++k) {
        d.force[k] = {};
        d.moment[k] = 0.0;
    }
    sim.step();
    const double spring = -5e7 * kVt * dt;  // -3.392 N/m
    expect_pair_forces(sim.world(), {1e8 * kOverlap - cn * kVn, spring - cs * kVt});
    EXPECT_NEAR(sim.world().pairs.shear_force[0], spring, std::abs(spring) * 1e-7);
    // and the spins moved the rotations by w dt
    EXPECT_DOUBLE_EQ(d.theta[0], 5.0 * dt);
    EXPECT_DOUBLE_EQ(d.theta[1], -3.0 * dt);
}

TEST(ContactForces, ShearSpringAccumulatesAndSlides) {
    // Two disks held in place with a constant relative slip: the shear spring grows by
    // ks vt dt per step until it reaches mu Fn, then stays there (sliding), and the friction
    // work then grows by mu Fn vt dt per step.
    World w = make_world(Cell{}, 1e8, 5e7, 0.4);
    add_disk(w, {0.0, 0.0}, 1e-3);
    add_disk(w, {1.99e-3, 0.0}, 1e-3);  // overlap 10 um, Fn = 1000 N/m, limit 400 N/m
    const int anchor = w.add_group("anchor"), spinner = w.add_group("spinner");
    w.disks.groups[0] = 1u << anchor;
    w.disks.groups[1] = 1u << spinner;
    w.dt = 1e-7;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    World& world = sim.world();
    // disk 0 held still, disk 1 held in place but spinning at wj: the slip of j's surface
    // at the contact is vt = -wj aj along t = perp(+x) = +y
    const double wj = 100.0;  // rad/s
    Controls c;
    c.prescribed = {PrescribedVelocity{anchor, {0.0, 0.0}, 0.0}, PrescribedVelocity{spinner, {0.0, 0.0}, wj}};
    sim.set_controls(c);
    const double aj = 1e-3 - 0.5 * 1e-5;
    const double vt = -wj * aj;                 // m/s
    const double per_step = -5e7 * vt * 1e-7;   // +0.49975 N/m per step
    for (int s = 1; s <= 100; ++s) {
        sim.step();
        EXPECT_NEAR(world.pairs.shear_force[0], s * per_step, s * per_step * 1e-9) << "step " << s;
    }
    for (int s = 0; s < 1000; ++s) sim.step();
    // 1100 steps * 0.49975 = 550 > 400: sliding at the cap, force on j along t = +y is +400
    EXPECT_NEAR(world.pairs.shear_force[0], 400.0, 400.0 * 1e-12);
    EXPECT_NEAR(world.disks.force[1].y, 400.0, 400.0 * 1e-9);
    EXPECT_NEAR(world.disks.force[0].y, -400.0, 400.0 * 1e-9);
    EXPECT_GT(world.friction_work, 0.0);
    const double before = world.friction_work;
    sim.step();
    // one more sliding step dissipates mu Fn |vt| dt = 400 * 0.0995 * 1e-7
    EXPECT_NEAR(world.friction_work - before, 400.0 * std::abs(vt) * 1e-7, 400.0 * std::abs(vt) * 1e-7 * 1e-6);
}

/// Total linear momentum and angular momentum about the origin (translation + spin).
struct Momenta {
    Vec2 p;
    double L = 0.0;
    double scale = 0.0;  // sum of the magnitudes of the terms of L, for a relative tolerance
};
Momenta momenta(const World& w) {
    Momenta m;
    const auto& d = w.disks;
    for (std::size_t k = 0; k < d.size(); ++k) {
        const double mass = 1.0 / d.inv_mass[k], inertia = 1.0 / d.inv_inertia[k];
        m.p += d.velocity[k] * mass;
        const double orbital = mass * cross(d.position[k], d.velocity[k]);
        m.L += orbital + inertia * d.omega[k];
        m.scale += std::abs(orbital) + std::abs(inertia * d.omega[k]);
    }
    return m;
}

TEST(ContactForces, AngularMomentumConservedThroughFrictionalCollisions) {
    // Three spinning disks, away from the origin, hit each other obliquely with friction
    // (some contacts slide, some stick) and no damping. The contact force acts on both disks
    // at the same point (the middle of the overlap), so the leapfrog update conserves
    // sum m x(t) x v(t+dt/2) + I w(t+dt/2) exactly, up to rounding.
    World w = make_world(Cell{}, 1e8, 5e7, 0.3);
    add_disk(w, {0.05, 0.02}, 1.0e-3, {1.0, 0.1}, 300.0);
    add_disk(w, {0.05 + 2.3e-3, 0.02 + 0.9e-3}, 1.2e-3, {-1.5, -0.2}, -500.0);
    add_disk(w, {0.05 + 1.0e-3, 0.02 - 2.6e-3}, 0.9e-3, {0.2, 1.8}, 50.0);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    sim.world().dt = sim.stable_time_step(0.1);
    const Momenta before = momenta(sim.world());
    std::size_t touched = 0;
    for (int s = 0; s < 4000; ++s) {
        sim.step();
        touched += sim.touching_pairs();
    }
    const Momenta after = momenta(sim.world());
    ASSERT_GT(touched, 40u) << "the disks should have collided (each contact lasts ~25 steps)";
    ASSERT_GT(sim.world().friction_work, 0.0) << "some contact should have slid";
    std::printf("[ measured ] angular momentum drift %.3e of scale %.3e; omega0 %.3f -> %.3f\n",
                after.L - before.L, before.scale, 300.0, sim.world().disks.omega[0]);
    // rounding: ~4000 steps * 1e-16 relative to the largest term
    EXPECT_NEAR(after.L, before.L, before.scale * 1e-11);
    const double pscale = 0.05;  // kg m/s: |p| of the fastest disk is ~0.01
    EXPECT_NEAR(after.p.x, before.p.x, pscale * 1e-12);
    EXPECT_NEAR(after.p.y, before.p.y, pscale * 1e-12);
    // the collision did exchange angular momentum between spin and orbit
    const auto& d = sim.world().disks;
    EXPECT_GT(std::abs(d.omega[0] - 300.0), 1.0);
}

TEST(ContactForces, NewtonThirdLawInADensePacking) {
    // A compressed periodic packing: the sum of all contact forces is zero (each pair adds
    // +f and -f), and the total moment of the pair forces about each contact point cancels.
    World w = testing::random_packing(150, 0.8e-3, 1.2e-3, 0.5, 3);
    // squeeze the cell (and the positions) by 15 % along both axes so that many disks overlap
    const Mat2 squeeze = Mat2::diagonal(0.85, 0.85);
    w.cell.set_h(squeeze * w.cell.h());
    for (auto& p : w.disks.position) p = squeeze * p;
    testing::randomize_velocities(w, 0.05, 20.0, 9);
    w.dt = 1e-7;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    for (int s = 0; s < 20; ++s) sim.step();
    ASSERT_GT(sim.touching_pairs(), 100u);
    const auto& d = sim.world().disks;
    Vec2 total;
    double magnitude = 0.0, moment_sum = 0.0, moment_mag = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        total += d.force[k];
        magnitude += norm(d.force[k]);
    }
    EXPECT_NEAR(total.x, 0.0, magnitude * 1e-13);
    EXPECT_NEAR(total.y, 0.0, magnitude * 1e-13);
    // moments: a contact puts -a fs on both of its disks (no damping here, so fs is the
    // shear spring): the sum over disks of M equals -sum over touching pairs of (ai + aj) fs.
    const auto& pr = sim.world().pairs;
    for (std::size_t k = 0; k < pr.size(); ++k) {
        const int i = pr.i[k], j = pr.j[k];
        const Vec2 b = sim.world().cell.minimum_image(d.position[j] - d.position[i]);
        const double rs = d.radius[i] + d.radius[j], dist = norm(b);
        if (dist >= rs) continue;
        const double u = rs - dist;
        moment_sum += (d.radius[i] - 0.5 * u + d.radius[j] - 0.5 * u) * pr.shear_force[k];
        moment_mag += std::abs(pr.shear_force[k]) * rs;
    }
    double total_moment = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) total_moment += d.moment[k];
    ASSERT_GT(moment_mag, 0.0);
    EXPECT_NEAR(total_moment, -moment_sum, moment_mag * 1e-12);
}

}  // namespace
}  // namespace dembond
