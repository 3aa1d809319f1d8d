// The average stress of eq. 6 (docs/model.md §10) on small configurations worked by hand,
// contact and bond parts separately, through Simulation and through the series columns.
//
// Convention (include/dembond/measure.hpp): sum over pairs of l (x) F, with l the branch
// vector from disk i to disk j (minimum image) and F the force on disk i, divided by the
// cell area: tension positive. Entry (a, b) = l_a F_b.
#include <gtest/gtest.h>

#include <cmath>

#include "dembond/series.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::make_world;

// Stresses are ~1e5 Pa from forces ~1e4 N/m; positions are exact to ~1e-18 m on
// overlaps of 1e-4 m, so 1e-8 relative is far above rounding and far below any wrong term.
constexpr double kTol = 1e-8;

double column(const SeriesSampler& s, const std::vector<double>& v, const std::string& name) {
    const int k = s.index(name);
    EXPECT_GE(k, 0) << name;
    return k >= 0 ? v[static_cast<std::size_t>(k)] : NAN;
}

TEST(Stress, ContactPartByHand) {
    // Periodic 10 x 10 mm cell (V = 1e-4 m^2), disks of radius 1 mm, kn = 1e8 N/m^2.
    //   disk 0 (1.0, 5.0) mm     disk 1 (2.9, 5.0)     disk 2 (1.0, 6.8)
    //   disk 3 (9.1, 5.0)        disk 4 (4.04, 6.52)
    // contacts (l = |b|, u = 2 - l, Fn = kn u, n = b / l):
    //   0-1: b = (1.9, 0) mm,     u = 0.1 mm, Fn = 1e4 N/m, n = (1, 0)
    //   0-2: b = (0, 1.8) mm,     u = 0.2 mm, Fn = 2e4 N/m, n = (0, 1)
    //   3-0: b = (1.9, 0) mm across the x boundary (1.0 + 10 - 9.1), Fn = 1e4, n = (1, 0)
    //   1-4: b = (1.14, 1.52) mm, |b| = 1.9 mm, Fn = 1e4, n = (0.6, 0.8)
    // every other pair is more than 2 mm apart (the closest: 1-2 and 3-2 at 2.62 mm).
    // The force on i is -Fn n, so each contact adds -Fn l n (x) n:
    //   0-1: -19 xx;  0-2: -36 yy;  3-0: -19 xx;
    //   1-4: -19 [0.36 0.48; 0.48 0.64] = [-6.84 -9.12; -9.12 -12.16]     (N/m * m)
    // sum: xx = -44.84, yy = -48.16, xy = yx = -9.12; divided by V:
    //   s11 = -448400 Pa, s22 = -481600 Pa, s12 = -91200 Pa
    //   p = (448400 + 481600) / 2 = 465000 Pa
    //   tau = sqrt(((s11 - s22)/2)^2 + s12^2) = sqrt(16600^2 + 91200^2) = sqrt(8.593e9) Pa
    World w = make_world(Cell::rectangle(10e-3, 10e-3, true, true), 1e8, 5e7, 0.5);
    for (Vec2 p : {Vec2{1.0, 5.0}, Vec2{2.9, 5.0}, Vec2{1.0, 6.8}, Vec2{9.1, 5.0}, Vec2{4.04, 6.52}})
        add_disk(w, p * 1e-3, 1e-3);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    EXPECT_EQ(sim.touching_pairs(), 4u);
    const Mat2 sc = sim.average_contact_stress(), sb = sim.average_bond_stress(), s = sim.average_stress();
    EXPECT_NEAR(sc.xx, -448400.0, 448400.0 * kTol);
    EXPECT_NEAR(sc.yy, -481600.0, 481600.0 * kTol);
    EXPECT_NEAR(sc.xy, -91200.0, 91200.0 * kTol);
    EXPECT_NEAR(sc.yx, -91200.0, 91200.0 * kTol);
    EXPECT_EQ(sb, Mat2{});
    EXPECT_EQ(s, sc);
    EXPECT_DOUBLE_EQ(measurement_volume(sim.world()), 1e-4);

    const SeriesSampler sampler(sim.world(), {}, std::nullopt);
    const std::vector<double> v = sampler.sample(sim);
    EXPECT_NEAR(column(sampler, v, "p"), 465000.0, 465000.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "p_contact"), 465000.0, 465000.0 * kTol);
    EXPECT_DOUBLE_EQ(column(sampler, v, "p_bond"), 0.0);
    EXPECT_NEAR(column(sampler, v, "s11"), -448400.0, 448400.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "s22"), -481600.0, 481600.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "s12"), -91200.0, 91200.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "tau"), std::sqrt(8.593e9), 1e5 * kTol);
    EXPECT_DOUBLE_EQ(column(sampler, v, "volume"), 1e-4);
    EXPECT_DOUBLE_EQ(column(sampler, v, "contacts"), 4.0);
    // contact energy: kn u^2 / 2 = 0.5 (3 * 1e8 * 1e-8 + 1e8 * 4e-8) = 0.5 * (3 + 4) = 3.5 J/m
    EXPECT_NEAR(column(sampler, v, "e_contact"), 3.5, 3.5 * kTol);
}

TEST(Stress, BondPartByHandAndContactBetweenBondedDisks) {
    // The same cell; linear bonds (LinearBondSprings), kn = 1e8 N/m^2, ks = 5e7 N/m^2:
    //   bond A 0-1: disks at (2, 2) and (4.5, 2) mm, rest length 2.4 mm: un = +0.1 mm,
    //     fn = 1e4 N/m (tension); shear displacement set to us = 10 um: fs = 500 N/m.
    //     Force on i: +fn n + fs t = (1e4, 500) (n = (1, 0), t = (0, 1)); l = (2.5, 0) mm:
    //     l (x) F = [25 1.25; 0 0]   (asymmetric: l_x F_y = 1.25, l_y F_x = 0)
    //   bond B 2-3: disks at (7, 9) and (7, 1.3) mm, across the y boundary: b = (0, 2.3) mm,
    //     rest length 2.5 mm: un = -0.2 mm, fn = -2e4 N/m (compression); F_i = (0, -2e4):
    //     l (x) F = -46 yy
    //   bond C 4-5: disks at (2, 6) and (3.8, 6) mm, rest length 2.0 mm: un = -0.2 mm,
    //     fn = -2e4 N/m; l (x) F = 1.8e-3 * -2e4 = -36 xx. These two disks also overlap
    //     by 0.2 mm, so the contact acts as well: Fn = 2e4 N/m, contact part -36 xx.
    // bond sum: xx = 25 - 36 = -11, xy = 1.25, yx = 0, yy = -46 -> / V:
    //   bond stress [-110000 12500; 0 -460000] Pa, p_bond = (110000 + 460000)/2 = 285000 Pa
    // contact stress: xx = -360000 Pa, p_contact = 180000 Pa; total p = 465000 Pa
    // bond energy: 0.5 (fn un + fs us): A 0.5 (1 + 0.005) = 0.5025, B 2, C 2 -> 4.5025 J/m
    World w = make_world(Cell::rectangle(10e-3, 10e-3, true, true), 1e8, 5e7, 0.5);
    for (Vec2 p : {Vec2{2.0, 2.0}, Vec2{4.5, 2.0}, Vec2{7.0, 9.0}, Vec2{7.0, 1.3}, Vec2{2.0, 6.0}, Vec2{3.8, 6.0}})
        add_disk(w, p * 1e-3, 1e-3);
    const std::size_t a = testing::add_linear_bond(w, 0, 1, 1e8, 5e7, 0.0, 2.4e-3);
    testing::add_linear_bond(w, 2, 3, 1e8, 5e7, 0.0, 2.5e-3);
    testing::add_linear_bond(w, 4, 5, 1e8, 5e7, 0.0, 2.0e-3);
    w.bonds.shear[a] = 1e-5;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    const World& world = sim.world();
    EXPECT_NEAR(world.bonds.fn[0], 1e4, 1e4 * kTol);
    EXPECT_NEAR(world.bonds.fs[0], 500.0, 500.0 * kTol);
    EXPECT_NEAR(world.bonds.fn[1], -2e4, 2e4 * kTol);
    EXPECT_NEAR(world.bonds.fn[2], -2e4, 2e4 * kTol);
    EXPECT_EQ(sim.touching_pairs(), 1u);

    const Mat2 sb = sim.average_bond_stress(), sc = sim.average_contact_stress();
    EXPECT_NEAR(sb.xx, -110000.0, 110000.0 * kTol);
    EXPECT_NEAR(sb.xy, 12500.0, 12500.0 * kTol);
    EXPECT_NEAR(sb.yx, 0.0, 1e5 * kTol);
    EXPECT_NEAR(sb.yy, -460000.0, 460000.0 * kTol);
    EXPECT_NEAR(sc.xx, -360000.0, 360000.0 * kTol);
    EXPECT_NEAR(sc.xy, 0.0, 1e5 * kTol);
    EXPECT_NEAR(sc.yy, 0.0, 1e5 * kTol);

    // forces and moments of bond A on its disks (disk 0 has only bond A): lever arm to
    // the middle of the gap li = R + gap/2 = 1 + 0.25 = 1.25 mm: M = li fs = 0.625 N m/m
    EXPECT_NEAR(world.disks.force[0].x, 1e4, 1e4 * kTol);
    EXPECT_NEAR(world.disks.force[0].y, 500.0, 500.0 * kTol);
    EXPECT_NEAR(world.disks.force[1].x, -1e4, 1e4 * kTol);
    EXPECT_NEAR(world.disks.force[1].y, -500.0, 500.0 * kTol);
    EXPECT_NEAR(world.disks.moment[0], 0.625, 0.625 * kTol);
    EXPECT_NEAR(world.disks.moment[1], 0.625, 0.625 * kTol);
    // the compressed bond C and the contact both push disks 4 and 5 apart, 2e4 N/m each
    EXPECT_NEAR(world.disks.force[4].x, -4e4, 4e4 * kTol);
    EXPECT_NEAR(world.disks.force[5].x, 4e4, 4e4 * kTol);

    const SeriesSampler sampler(world, {}, std::nullopt);
    const std::vector<double> v = sampler.sample(sim);
    EXPECT_NEAR(column(sampler, v, "p_bond"), 285000.0, 285000.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "p_contact"), 180000.0, 180000.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "p"), 465000.0, 465000.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "s11"), -470000.0, 470000.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "s22"), -460000.0, 460000.0 * kTol);
    EXPECT_NEAR(column(sampler, v, "s12"), 6250.0, 6250.0 * kTol);  // symmetric part of 12500 and 0
    EXPECT_NEAR(column(sampler, v, "e_bond"), 4.5025, 4.5025 * kTol);
    EXPECT_NEAR(bond_energy(world), 4.5025, 4.5025 * kTol);
    EXPECT_DOUBLE_EQ(column(sampler, v, "bonds_intact"), 3.0);
    EXPECT_DOUBLE_EQ(column(sampler, v, "clusters"), 3.0);
}

TEST(Stress, MeasurementVolumeOfAnOpenSample) {
    // No periodic axis: the box between a pair of opposite walls along x (0 and 8 mm),
    // the disks' bounding box along y (disks at y = 1 and 4 mm, radius 1 mm: 0 to 5 mm).
    World w = make_world(Cell{});
    add_disk(w, {2e-3, 1e-3}, 1e-3);
    add_disk(w, {5e-3, 4e-3}, 1e-3);
    w.walls.push_back(Wall{"left", {0.0, 0.0}, {1.0, 0.0}, {}, true, {}});
    w.walls.push_back(Wall{"right", {8e-3, 0.0}, {-1.0, 0.0}, {}, true, {}});
    EXPECT_NEAR(measurement_volume(w), 8e-3 * 5e-3, 1e-18);
    w.walls[1].active = false;  // one wall alone bounds nothing: the bounding box, 1..6 mm in x
    EXPECT_NEAR(measurement_volume(w), 5e-3 * 5e-3, 1e-18);
}

}  // namespace
}  // namespace dembond
