// The neighbour search: the cell-grid Verlet list equals the brute-force list of pairs
// within reach (ri + rj + skin), in rectangular, sheared and open cells, and while a
// periodic cell deforms a lot the contacts the engine acts on are exactly the brute-force
// overlaps at every step (no missed contacts).
#include <gtest/gtest.h>

#include <set>
#include <utility>

#include "neighbors/neighbor_list.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using PairSet = std::set<std::pair<int, int>>;

PairSet brute_force_within(const World& w, double skin) {
    PairSet out;
    const auto& d = w.disks;
    for (std::size_t i = 0; i < d.size(); ++i)
        for (std::size_t j = i + 1; j < d.size(); ++j) {
            const double reach = d.radius[i] + d.radius[j] + skin;
            if (norm2(w.cell.minimum_image(d.position[j] - d.position[i])) < reach * reach)
                out.insert({static_cast<int>(i), static_cast<int>(j)});
        }
    return out;
}

PairSet listed(const World& w) {
    PairSet out;
    for (std::size_t k = 0; k < w.pairs.size(); ++k) {
        EXPECT_LT(w.pairs.i[k], w.pairs.j[k]) << "the half list stores i < j";
        if (k > 0) {
            const bool sorted = w.pairs.i[k - 1] < w.pairs.i[k] ||
                                (w.pairs.i[k - 1] == w.pairs.i[k] && w.pairs.j[k - 1] < w.pairs.j[k]);
            EXPECT_TRUE(sorted) << "the list is sorted by (i, j) without duplicates";
        }
        out.insert({w.pairs.i[k], w.pairs.j[k]});
    }
    EXPECT_EQ(out.size(), w.pairs.size());
    return out;
}

/// The packing with its cell replaced by h and every disk moved to the same fractional place.
void reshape(World& w, const Mat2& h) {
    std::vector<Vec2> s;
    for (const Vec2& p : w.disks.position) s.push_back(w.cell.fractional(p));
    w.cell = Cell(h, w.cell.periodic(0), w.cell.periodic(1));
    for (std::size_t k = 0; k < s.size(); ++k) w.disks.position[k] = w.cell.cartesian(s[k]);
}

void expect_grid_equals_brute_force(World& w, double skin, const char* what) {
    NeighborList list(skin);
    list.update(w, true);
    const PairSet grid = listed(w), brute = brute_force_within(w, skin);
    ASSERT_GT(brute.size(), 100u) << what;
    EXPECT_EQ(grid, brute) << what << ": " << grid.size() << " listed, " << brute.size() << " within reach";
}

TEST(NeighborList, CellGridEqualsBruteForce) {
    // 400 disks, radii 0.5-1.5 mm (the grid cell is sized by the largest), solid fraction 0.5:
    // a 20 x 20 grid, so the grid path (not its brute-force fallback for tiny cells) is used.
    World w = testing::random_packing(400, 0.5e-3, 1.5e-3, 0.5, 21);
    const double skin = 0.5e-3;
    expect_grid_equals_brute_force(w, skin, "rectangular periodic cell");

    const Mat2 h0 = w.cell.h();
    reshape(w, Mat2::from_columns(h0.col0(), {0.6 * h0.xx, h0.yy}));
    expect_grid_equals_brute_force(w, skin, "cell sheared by 0.6");
    reshape(w, Mat2::from_columns({h0.xx, 0.2 * h0.xx}, {-0.8 * h0.xx, 0.9 * h0.yy}));
    expect_grid_equals_brute_force(w, skin, "cell sheared both ways, negative tilt");
}

TEST(NeighborList, OpenCellEqualsBruteForce) {
    World w = testing::random_packing(300, 0.5e-3, 1.5e-3, 0.45, 5, 1e8, 5e7, 0.5, /*periodic=*/false);
    expect_grid_equals_brute_force(w, 0.4e-3, "open box");
}

TEST(NeighborList, PeriodicAlongOneAxis) {
    World w = testing::random_packing(300, 0.5e-3, 1.5e-3, 0.45, 8);
    w.cell = Cell(w.cell.h(), true, false);
    expect_grid_equals_brute_force(w, 0.4e-3, "periodic along x only");
}

TEST(NeighborList, NoMissedContactsInADeformingCell) {
    // A periodic packing, squeezed into many contacts, then sheared (L_xy = L_yx = 90 /s) while
    // compressed (L_xx = L_yy = -2 /s) and with random velocities up to 2 m/s: over 2000
    // steps (shear strain ~0.45) the list must rebuild many times and never miss a contact.
    World w = testing::random_packing(200, 0.7e-3, 1.3e-3, 0.5, 31);
    const Mat2 squeeze = Mat2::diagonal(0.9, 0.9);
    reshape(w, squeeze * w.cell.h());
    testing::randomize_velocities(w, 2.0, 500.0, 3);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    World& world = sim.world();
    world.dt = sim.stable_time_step(0.2);
    Controls c;
    c.cell.xx = {StrainControl::Mode::rate, -2.0, 0.0};
    c.cell.yy = {StrainControl::Mode::rate, -2.0, 0.0};
    c.cell.xy = {StrainControl::Mode::rate, 90.0, 0.0};
    sim.set_controls(c);
    const int steps = 2000;
    std::size_t checked = 0, max_contacts = 0;
    for (int s = 0; s < steps; ++s) {
        sim.step();
        const PairSet brute = testing::brute_force_contacts(world);
        const PairSet engine = testing::listed_contacts(world);
        ASSERT_EQ(engine, brute) << "step " << s << ": " << engine.size() << " contacts found, " << brute.size()
                                 << " overlapping pairs";
        ASSERT_EQ(sim.touching_pairs(), brute.size()) << "step " << s;
        checked += brute.size();
        max_contacts = std::max(max_contacts, brute.size());
    }
    const double gamma = 2.0 * 90.0 * world.dt * steps;  // engineering shear strain 2 e12
    std::printf("[ measured ] deforming cell: %lld rebuilds in %d steps, up to %zu contacts, shear strain %.2f\n",
                static_cast<long long>(sim.neighbor_rebuilds()), steps, max_contacts, gamma);
    EXPECT_GT(checked, 10000u);
    EXPECT_GT(sim.neighbor_rebuilds(), 20);
    EXPECT_GT(gamma, 0.3);
    // the strain accumulated is the integral of sym(L)
    EXPECT_NEAR(world.strain.xy, 90.0 * world.dt * steps, 1e-9);
}

TEST(NeighborList, NoMissedContactsUnderPurelyAffineDeformation) {
    // Disks at rest carried only by the cell's deformation (shear L_xy = L_yx = 50 /s with
    // compression -20 /s), with a contact stiffness so small (1 N/m^2) that touching disks
    // do not push each other: they never move relative to the cell, so only the cell's part
    // of the rebuild criterion can bring new pairs into the list before they overlap.
    World w = testing::random_packing(200, 0.7e-3, 1.3e-3, 0.45, 41, /*kn=*/1.0, /*ks=*/0.0, /*friction=*/0.0);
    w.dt = 1e-5;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    World& world = sim.world();
    Controls c;
    c.cell.xx = {StrainControl::Mode::rate, -20.0, 0.0};
    c.cell.yy = {StrainControl::Mode::rate, -20.0, 0.0};
    c.cell.xy = {StrainControl::Mode::rate, 50.0, 0.0};
    sim.set_controls(c);
    std::size_t max_contacts = 0;
    double max_move = 0.0;
    for (int s = 1; s <= 1000; ++s) {  // to e12 = 0.5, 20 % compression of each axis
        sim.step();
        const PairSet brute = testing::brute_force_contacts(world);
        ASSERT_EQ(testing::listed_contacts(world), brute) << "step " << s << ": " << brute.size() << " overlapping pairs";
        max_contacts = std::max(max_contacts, brute.size());
    }
    for (const Vec2& v : world.disks.velocity) max_move = std::max(max_move, norm(v) * 1000 * world.dt);
    // far below half the skin (0.3 * 0.7 mm / 2): no rebuild is due to the disks' own motion
    EXPECT_LT(max_move, 0.1 * 0.3 * 0.7e-3) << "the disks should hardly move relative to the cell";
    EXPECT_GT(max_contacts, 100u);
    EXPECT_GE(sim.neighbor_rebuilds(), 5);
}

}  // namespace
}  // namespace dembond
