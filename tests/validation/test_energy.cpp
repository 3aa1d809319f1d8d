// Energy conservation without damping (docs/model.md §2: the central-difference scheme).
//
// The leapfrog is the velocity-Verlet scheme in disguise: with x(t), F(t) and the stored
// half-step velocity v(t - dt/2), the on-step velocity is v(t) = v(t - dt/2) + dt F(t)/(2m).
// The energy ke(v(t)) + elastic energy(x(t)) of a conservative system then stays within
// O(dt^2) of its initial value (the energy of the half-step velocities wobbles at O(dt),
// which is why the test synchronises them). Halving dt must divide the largest deviation
// by about 4.
//
// Elastic energies: contacts kn u^2 / 2 (shear springs off: a frictional contact that
// separates loses its stored shear energy, and one that slides dissipates, neither of
// which is an integration error); linear bonds kn un^2/2 + ks us^2/2 + kr theta^2/2,
// as dembond::bond_energy reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/builders.hpp"

namespace dembond {
namespace {

/// ke with on-step (synchronised) velocities plus contact and bond energy, at the state
/// after a step.
double total_energy(const Simulation& sim) {
    const World& w = sim.world();
    const auto& d = w.disks;
    const double dt = w.dt;
    double e = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        const Vec2 v = d.velocity[k] + d.force[k] * (0.5 * dt * d.inv_mass[k]);
        const double om = d.omega[k] + d.moment[k] * 0.5 * dt * d.inv_inertia[k];
        e += 0.5 * (norm2(v) / d.inv_mass[k] + om * om / d.inv_inertia[k]);
    }
    const double kn = w.disk_material.kn;
    for (std::size_t k = 0; k < w.pairs.size(); ++k) {
        const int i = w.pairs.i[k], j = w.pairs.j[k];
        const double u = d.radius[i] + d.radius[j] - norm(w.cell.minimum_image(d.position[j] - d.position[i]));
        if (u > 0.0) e += 0.5 * kn * u * u;
    }
    return e + bond_energy(w);
}

struct Drift {
    double max_relative = 0.0;  ///< max |E - E0| / E0
    std::size_t max_contacts = 0;
    std::int64_t contact_steps = 0;
};

/// Runs `duration` seconds at time step dt and returns the largest energy deviation.
Drift run_conservative(World world, double dt, double duration) {
    world.dt = dt;
    Simulation sim(std::move(world), SimulationOptions::from_environment());
    const double e0 = total_energy(sim);
    Drift d;
    const auto steps = static_cast<std::int64_t>(std::llround(duration / dt));
    for (std::int64_t s = 0; s < steps; ++s) {
        sim.step();
        d.max_relative = std::max(d.max_relative, std::abs(total_energy(sim) - e0) / e0);
        d.max_contacts = std::max(d.max_contacts, sim.touching_pairs());
        d.contact_steps += static_cast<std::int64_t>(sim.touching_pairs());
    }
    return d;
}

TEST(Energy, RandomPeriodicPackingWithoutDamping) {
    // 60 disks, radii 0.8-1.2 mm, solid fraction 0.6 after a 10 % squeeze of a 0.5 random
    // packing (so that contacts are made and broken all the time), random velocities up to
    // 1 m/s and spins. Frictionless contacts (ks = 0), no damping.
    World w = testing::random_packing(60, 0.8e-3, 1.2e-3, 0.5, 11, 1e8, 0.0, 0.0);
    const Mat2 squeeze = Mat2::diagonal(0.92, 0.92);
    w.cell.set_h(squeeze * w.cell.h());
    for (auto& p : w.disks.position) p = squeeze * p;
    testing::randomize_velocities(w, 1.0, 100.0, 5);
    const double m_min = testing::disk_mass(2650.0, 0.8e-3);
    const double t0 = std::sqrt(m_min / 1e8);  // 8.2 us
    const double dt1 = 0.1 * t0, duration = 300 * t0;
    const Drift a = run_conservative(w, dt1, duration);
    const Drift b = run_conservative(w, 0.5 * dt1, duration);
    std::printf("[ measured ] random packing: max |dE|/E = %.3e at dt = %.3g s, %.3e at dt/2 (ratio %.2f); "
                "up to %zu contacts\n",
                a.max_relative, dt1, b.max_relative, a.max_relative / b.max_relative, a.max_contacts);
    ASSERT_GT(a.max_contacts, 20u) << "the test needs many collisions";
    // dt = 0.1 sqrt(m/k): a deviation of order (omega dt)^2 / 8 ~ 1e-3; the bound is 1 %
    EXPECT_LT(a.max_relative, 1e-2);
    // second order: the ratio is 4 for a smooth force; contacts switching on and off at
    // u = 0 (a kink in the force) and the chaotic trajectories make it only roughly 4
    EXPECT_GT(a.max_relative / b.max_relative, 3.0);
    EXPECT_LT(a.max_relative / b.max_relative, 5.5);
}

TEST(Energy, BondedHexLatticeWithoutDamping) {
    // A periodic hexagonal lattice of 8 x 8 disks, spacing 2.1 mm (0.1 mm gaps), every
    // neighbour joined by a linear bond with normal, shear and bending springs; random
    // velocities and spins large enough that some disks touch (frictionless contacts).
    // This exercises the rotation, the bond shear and bending terms and the minimum image.
    World w = testing::make_world(Cell{}, 1e8, 0.0, 0.0);
    PackingSpec spec;
    spec.kind = PackingSpec::Kind::hex;
    spec.nx = 8;
    spec.ny = 8;
    spec.spacing = 2.1e-3;
    spec.radius = {1e-3, 1e-3};
    spec.periodic = true;
    generate_hex(w, spec, 2650.0);
    BondingSpec bonding;
    bonding.enabled = true;
    bonding.gap_ratio = 0.2;
    bonding.material.law = LinearBondSprings{.kn = 5e7, .ks = 2e7, .kr = 20.0};  // kr in N/rad: comparable to ks R^2 = 20
    bonding.material.breakable = false;
    Random rng(1);
    const std::size_t bonds = bond_close_pairs(w, bonding, rng);
    ASSERT_EQ(bonds, 3u * 64u);  // three bonds per disk in a triangular lattice
    testing::randomize_velocities(w, 2.0, 2000.0, 17);
    const double t0 = std::sqrt(testing::disk_mass(2650.0, 1e-3) / 1e8);
    const double dt1 = 0.1 * t0, duration = 300 * t0;
    const Drift a = run_conservative(w, dt1, duration);
    const Drift b = run_conservative(w, 0.5 * dt1, duration);
    std::printf("[ measured ] bonded lattice: max |dE|/E = %.3e at dt = %.3g s, %.3e at dt/2 (ratio %.2f); "
                "%lld contact-steps\n",
                a.max_relative, dt1, b.max_relative, a.max_relative / b.max_relative,
                static_cast<long long>(a.contact_steps));
    EXPECT_LT(a.max_relative, 1e-2);
    EXPECT_GT(a.max_relative / b.max_relative, 3.0);
    EXPECT_LT(a.max_relative / b.max_relative, 5.5);
}

}  // namespace
}  // namespace dembond
