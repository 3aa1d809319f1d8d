// The bond plumbing with the linear bond (LinearBondSprings): force kn un along the line
// of centres, shear and bending springs, breakage at the tensile strength, the break
// record and breaks.csv; clusters as connected components of the intact-bond graph.
#include <gtest/gtest.h>

#include <cmath>

#include "dembond/run.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::make_world;

/// Disk 0 at the origin held still, disk 1 at (2.1 mm, 0) pulled along +x at v; a linear
/// bond of rest length 2.1 mm between them.
Simulation pulled_pair(double v, double strength, double dt) {
    World w = make_world(Cell{});
    add_disk(w, {0.0, 0.0}, 1e-3);
    add_disk(w, {2.1e-3, 0.0}, 1e-3);
    testing::add_linear_bond(w, 0, 1, 1e8, 5e7, 0.0, 2.1e-3, strength);
    const int anchor = w.add_group("anchor"), puller = w.add_group("puller");
    w.disks.groups[0] = 1u << anchor;
    w.disks.groups[1] = 1u << puller;
    w.dt = dt;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    Controls c;
    c.prescribed = {PrescribedVelocity{anchor, {0.0, 0.0}, 0.0}, PrescribedVelocity{puller, {v, 0.0}, 0.0}};
    sim.set_controls(c);
    return sim;
}

TEST(LinearBond, StretchedGivesKnTimesStretch) {
    // v = 1 cm/s, dt = 0.1 us: un = 1 nm per step; after 500 steps un = 0.5 um,
    // fn = kn un = 1e8 * 5e-7 = 50 N/m, pulling disk 0 along +x and disk 1 along -x.
    Simulation sim = pulled_pair(0.01, INFINITY, 1e-7);
    for (int s = 0; s < 500; ++s) sim.step();
    const World& w = sim.world();
    const double un = norm(w.disks.position[1] - w.disks.position[0]) - 2.1e-3;
    // positions advance by exactly v dt per step, up to rounding of 2.1e-3 + k * 1e-9
    EXPECT_NEAR(un, 5e-7, 1e-15);
    ASSERT_EQ(w.bonds.size(), 1u);
    EXPECT_NEAR(w.bonds.fn[0], 50.0, 50.0 * 1e-8);
    EXPECT_NEAR(w.disks.force[0].x, 50.0, 50.0 * 1e-8);
    EXPECT_NEAR(w.disks.force[1].x, -50.0, 50.0 * 1e-8);
    EXPECT_NEAR(w.disks.force[0].y, 0.0, 1e-12);
    // eq. 6 bond part: l (x) F_i = 2.1005e-3 * 50 xx over the bounding box of the disks
    // (4.1005 mm x 2 mm, no walls, not periodic)
    const double V = (4.1e-3 + 5e-7) * 2e-3;
    EXPECT_NEAR(sim.average_bond_stress().xx, (2.1e-3 + 5e-7) * 50.0 / V, 1e-6 * 50.0 / V);
    EXPECT_NEAR(bond_energy(w), 0.5 * 50.0 * 5e-7, 1e-9 * 50.0 * 5e-7);
    // the pull does work on the assembly equal to the stored energy (to O(dt))
    EXPECT_NEAR(w.boundary_work, bond_energy(w), 0.01 * bond_energy(w));
}

TEST(LinearBond, ShearAndBendingSprings) {
    // Disk 1 held at rest, disk 0 spinning at w0 = 10 rad/s for 100 steps of 1 us: the
    // relative rotation is theta_r = w1 - w0 integrated = -1e-3 rad, and the shear
    // displacement us = integral of vt = -(w0 li) t = -10 * 1.05e-3 * 1e-4 = -1.05e-6 m.
    // ks = 5e7, kr = 20 N/rad: fs = ks us = -52.5 N/m, M = kr theta_r = -0.02 N m/m.
    World w = make_world(Cell{});
    add_disk(w, {0.0, 0.0}, 1e-3);
    add_disk(w, {2.1e-3, 0.0}, 1e-3);
    testing::add_linear_bond(w, 0, 1, 1e8, 5e7, 20.0, 2.1e-3);
    const int g0 = w.add_group("spin"), g1 = w.add_group("hold");
    w.disks.groups[0] = 1u << g0;
    w.disks.groups[1] = 1u << g1;
    w.dt = 1e-6;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    Controls c;
    c.prescribed = {PrescribedVelocity{g0, {0.0, 0.0}, 10.0}, PrescribedVelocity{g1, {0.0, 0.0}, 0.0}};
    sim.set_controls(c);
    for (int s = 0; s < 100; ++s) sim.step();
    const World& world = sim.world();
    EXPECT_NEAR(world.bonds.rolling[0], -1e-3, 1e-15);
    EXPECT_NEAR(world.bonds.shear[0], -1.05e-6, 1e-18);
    EXPECT_NEAR(world.bonds.fs[0], -52.5, 52.5 * 1e-9);
    EXPECT_NEAR(world.bonds.moment[0], -0.02, 0.02 * 1e-9);
    EXPECT_NEAR(world.bonds.fn[0], 0.0, 1e-9);
    // the shear force on disk 1 is -fs t = +52.5 along t = +y: it is dragged along by
    // disk 0's surface, which moves along +y at the bond (w0 > 0)
    EXPECT_NEAR(world.disks.force[1].y, 52.5, 52.5 * 1e-9);
    EXPECT_NEAR(world.disks.force[0].y, -52.5, 52.5 * 1e-9);
    // moments: disk 0 gets li fs + M = 1.05e-3 * -52.5 - 0.02, disk 1 gets lj fs - M
    EXPECT_NEAR(world.disks.moment[0], 1.05e-3 * -52.5 - 0.02, 1e-9);
    EXPECT_NEAR(world.disks.moment[1], 1.05e-3 * -52.5 + 0.02, 1e-9);
}

TEST(LinearBond, BreaksAtItsTensileStrength) {
    // fn grows by 0.1 N/m per step; the strength 100.05 N/m is first exceeded at step 1001.
    Simulation sim = pulled_pair(0.01, 100.05, 1e-7);
    World& w = sim.world();
    EXPECT_EQ(find_clusters(w).count(), 1u);
    for (int s = 0; s < 1000; ++s) sim.step();
    ASSERT_EQ(w.bonds.size(), 1u) << "intact at step 1000 (fn = 100 N/m)";
    EXPECT_NEAR(w.bonds.fn[0], 100.0, 1e-6);
    EXPECT_TRUE(w.breaks.empty());
    sim.step();
    EXPECT_EQ(w.bonds.size(), 0u);
    EXPECT_EQ(w.bonds_broken, 1);
    ASSERT_EQ(w.breaks.size(), 1u);
    const BreakRecord& b = w.breaks[0];
    EXPECT_EQ(b.step, 1001);
    EXPECT_NEAR(b.time, 1001 * 1e-7, 1e-15);
    EXPECT_EQ(b.i, 0);
    EXPECT_EQ(b.j, 1);
    EXPECT_EQ(b.mode, BreakMode::tension);
    // at the middle of the gap: x = R + (gap at break) / 2 = 1e-3 + (0.1e-3 + 1.001e-6) / 2
    EXPECT_NEAR(b.position.x, 1e-3 + 0.5 * (0.1e-3 + 1.001e-6), 1e-12);
    EXPECT_NEAR(b.position.y, 0.0, 1e-15);
    // the broken bond pulls no more, its stored energy is released
    EXPECT_DOUBLE_EQ(w.disks.force[0].x, 0.0);
    EXPECT_NEAR(w.fracture_work, 0.5 * 1e8 * 1.001e-6 * 1.001e-6, 1e-9 * 5e-5);
    EXPECT_EQ(find_clusters(w).count(), 0u);
}

TEST(LinearBond, UnbreakableBondIgnoresTheStrength) {
    World w = make_world(Cell{});
    add_disk(w, {0.0, 0.0}, 1e-3);
    add_disk(w, {2.2e-3, 0.0}, 1e-3);
    testing::add_linear_bond(w, 0, 1, 1e8, 5e7, 0.0, 2.1e-3, 1.0, /*breakable=*/false);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    EXPECT_EQ(sim.world().bonds.size(), 1u);
    EXPECT_NEAR(sim.world().bonds.fn[0], 1e4, 1e-6);  // far above the strength of 1 N/m
}

TEST(LinearBond, BreaksCsvThroughARun) {
    // The same pull as a scenario (tests/data/linear_bond_pull.toml): breaks.csv gets one
    // row with the step, time, disks, position and mode, and the stage ends on bonds_intact.
    const auto out = testing::fresh_dir("bond-pull");
    const Scenario s = load_scenario(testing::data_file("linear_bond_pull.toml"));
    RunOptions o;
    o.simulation = SimulationOptions::from_environment();
    o.out_dir = out;
    const RunResult r = run_scenario(s, o);
    ASSERT_EQ(r.status, "ok") << r.error;
    const testing::Csv breaks = testing::read_csv(out / "breaks.csv");
    EXPECT_EQ(breaks.header, (std::vector<std::string>{"step", "time", "i", "j", "x", "y", "mode"}));
    ASSERT_EQ(breaks.rows.size(), 1u);
    EXPECT_EQ(breaks.rows[0][0], "1001");
    EXPECT_NEAR(std::stod(breaks.rows[0][1]), 1.001e-4, 1e-12);
    EXPECT_EQ(breaks.rows[0][2], "0");
    EXPECT_EQ(breaks.rows[0][3], "1");
    // disk 0 at x = 2 mm: midpoint 2 + 1 + (0.1 + 0.001001) / 2 mm
    EXPECT_NEAR(std::stod(breaks.rows[0][4]), 0.002 + 0.001 + 0.5 * (0.1e-3 + 1.001e-6), 1e-11);
    EXPECT_NEAR(std::stod(breaks.rows[0][5]), 0.002, 1e-12);
    EXPECT_EQ(breaks.rows[0][6], "tension");
    const testing::Csv series = testing::read_csv(out / "series.csv");
    ASSERT_FALSE(series.rows.empty());
    const std::size_t last = series.rows.size() - 1;
    EXPECT_EQ(series.number(last, "step"), 1001.0);
    EXPECT_EQ(series.number(last, "bonds_intact"), 0.0);
    EXPECT_EQ(series.number(last, "bonds_broken"), 1.0);
    EXPECT_EQ(series.number(last, "clusters"), 0.0);
    EXPECT_EQ(series.number(0, "bonds_intact"), 1.0);
    EXPECT_EQ(series.number(0, "clusters"), 1.0);
    std::filesystem::remove_all(out);
}

TEST(Bonds, EraseFlaggedKeepsTheOrderOfTheOthers) {
    BondArrays b;
    b.resize(4);
    for (int k = 0; k < 4; ++k) {
        b.i[k] = k;
        b.j[k] = 10 + k;
        b.kn0[k] = 100.0 * k;
        b.beta[k] = 0.1 * k;
    }
    b.erase_flagged({0, 1, 0, 1});
    ASSERT_EQ(b.size(), 2u);
    EXPECT_EQ(b.i, (std::vector<std::int32_t>{0, 2}));
    EXPECT_EQ(b.j, (std::vector<std::int32_t>{10, 12}));
    EXPECT_EQ(b.kn0, (std::vector<double>{0.0, 200.0}));
    EXPECT_EQ(b.beta, (std::vector<double>{0.0, 0.2}));
    EXPECT_EQ(b.fn.size(), 2u);
    EXPECT_EQ(b.breakable.size(), 2u);
}

TEST(Clusters, ConnectedComponentsOfAKnownBondGraph) {
    // 8 disks, bonds 5-7, 2-3, 0-7, 1-3, 2-1 (a cycle 1-2-3), 0-5 (a cycle 0-5-7):
    // components {0, 5, 7}, {1, 2, 3}, {4}, {6}. Clusters are the components of two or
    // more disks, numbered in the order of their lowest disk: {0, 5, 7} is 0, {1, 2, 3} is 1.
    World w = make_world(Cell{});
    for (int k = 0; k < 8; ++k) add_disk(w, {3e-3 * k, 0.0}, 1e-3);
    w.bonds.resize(6);
    const int pairs[6][2] = {{5, 7}, {2, 3}, {0, 7}, {1, 3}, {1, 2}, {0, 5}};
    for (int k = 0; k < 6; ++k) {
        w.bonds.i[k] = pairs[k][0];
        w.bonds.j[k] = pairs[k][1];
    }
    Clusters c = find_clusters(w);
    ASSERT_EQ(c.count(), 2u);
    EXPECT_EQ(c.id, (std::vector<std::int32_t>{0, 1, 1, 1, -1, 0, -1, 0}));
    EXPECT_EQ(c.sizes, (std::vector<std::int32_t>{3, 3}));
    // break 1-3 and 1-2: disk 1 leaves, {2, 3} stays a cluster (now number 1 by its disk 2)
    w.bonds.erase_flagged({0, 0, 0, 1, 1, 0});
    c = find_clusters(w);
    EXPECT_EQ(c.id, (std::vector<std::int32_t>{0, -1, 1, 1, -1, 0, -1, 0}));
    EXPECT_EQ(c.sizes, (std::vector<std::int32_t>{3, 2}));
    // add 4-6, 6-3 and 1-7: disk 1 joins {0, 5, 7}, disks 4 and 6 join {2, 3}
    w.bonds.resize(w.bonds.size() + 3);
    const std::size_t n = w.bonds.size();
    w.bonds.i[n - 3] = 4; w.bonds.j[n - 3] = 6;
    w.bonds.i[n - 2] = 6; w.bonds.j[n - 2] = 3;
    w.bonds.i[n - 1] = 1; w.bonds.j[n - 1] = 7;
    c = find_clusters(w);
    EXPECT_EQ(c.id, (std::vector<std::int32_t>{0, 0, 1, 1, 1, 0, 1, 0}));
    EXPECT_EQ(c.sizes, (std::vector<std::int32_t>{4, 4}));
}

}  // namespace
}  // namespace dembond
