// Packing generators: random sequential addition in a periodic cell, the hexagonal lattice
// and the CSV file; and the bonding rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/builders.hpp"

namespace dembond {
namespace {

TEST(Generate, RandomPackingHasNoOverlapAndTheTargetSolidFraction) {
    World w = testing::random_packing(300, 0.5e-3, 1.5e-3, 0.45, 12);
    ASSERT_EQ(w.disks.size(), 300u);
    double solid = 0.0;
    for (std::size_t k = 0; k < w.disks.size(); ++k) {
        const double r = w.disks.radius[k];
        EXPECT_GE(r, 0.5e-3);
        EXPECT_LE(r, 1.5e-3);
        solid += testing::kPi * r * r;
        const Vec2 s = w.cell.fractional(w.disks.position[k]);
        EXPECT_GE(s.x, 0.0);
        EXPECT_LT(s.x, 1.0);
        EXPECT_GE(s.y, 0.0);
        EXPECT_LT(s.y, 1.0);
        // m = rho pi r^2, I = m r^2 / 2
        EXPECT_NEAR(1.0 / w.disks.inv_mass[k], 2650.0 * testing::kPi * r * r, 1e-12);
        EXPECT_NEAR(1.0 / w.disks.inv_inertia[k], 0.5 * 2650.0 * testing::kPi * r * r * r * r, 1e-18);
    }
    EXPECT_NEAR(solid / w.cell.area(), 0.45, 1e-12);
    EXPECT_TRUE(w.cell.periodic(0) && w.cell.periodic(1));
    EXPECT_TRUE(testing::brute_force_contacts(w).empty()) << "random sequential addition places no overlaps";
    // the same seed gives the same packing, another seed another one
    const World again = testing::random_packing(300, 0.5e-3, 1.5e-3, 0.45, 12);
    EXPECT_EQ(again.disks.position, w.disks.position);
    const World other = testing::random_packing(300, 0.5e-3, 1.5e-3, 0.45, 13);
    EXPECT_NE(other.disks.position, w.disks.position);
}

TEST(Generate, RandomPackingNeedsDisks) {
    // a count of 0 used to read the largest radius from an empty vector (a crash)
    World w;
    PackingSpec spec;
    spec.count = 0;
    Random rng(1);
    EXPECT_THROW(generate_random(w, spec, 2650.0, rng), std::runtime_error);
}

TEST(Generate, PeriodicHexLatticeHasSixNeighboursAtTheSpacing) {
    World w;
    PackingSpec spec;
    spec.kind = PackingSpec::Kind::hex;
    spec.nx = 6;
    spec.ny = 4;
    spec.spacing = 2.5e-3;
    spec.radius = {1e-3, 1e-3};
    generate_hex(w, spec, 2650.0);
    ASSERT_EQ(w.disks.size(), 24u);
    // cell nx * a by ny * a sqrt(3)/2
    EXPECT_NEAR(w.cell.h().xx, 6 * 2.5e-3, 1e-15);
    EXPECT_NEAR(w.cell.h().yy, 4 * 2.5e-3 * std::sqrt(3.0) / 2.0, 1e-15);
    for (std::size_t i = 0; i < w.disks.size(); ++i) {
        int neighbours = 0;
        double nearest = 1.0;
        for (std::size_t j = 0; j < w.disks.size(); ++j) {
            if (i == j) continue;
            const double d = norm(w.cell.minimum_image(w.disks.position[j] - w.disks.position[i]));
            nearest = std::min(nearest, d);
            if (std::abs(d - 2.5e-3) < 1e-12) ++neighbours;
        }
        EXPECT_EQ(neighbours, 6) << "disk " << i;
        EXPECT_NEAR(nearest, 2.5e-3, 1e-12);
    }
}

TEST(Generate, PackingFromACsvFile) {
    World w;
    PackingSpec spec;
    spec.kind = PackingSpec::Kind::file;
    spec.file = testing::data_file("two_disks.csv");
    spec.periodic = false;
    generate_from_file(w, spec, 2650.0);
    ASSERT_EQ(w.disks.size(), 2u);
    EXPECT_EQ(w.disks.position[0], (Vec2{0.002, 0.002}));
    EXPECT_EQ(w.disks.position[1], (Vec2{0.0041, 0.002}));
    EXPECT_EQ(w.disks.radius[1], 0.001);
    EXPECT_FALSE(w.cell.any_periodic());
}

TEST(Generate, DepositionDrawsRadiiFromARangeAndSettlesTheFirstRowOnTheFloor) {
    // the polydisperse wave deposit's settings (experiments/paper/data/wave-deposit-poly.toml),
    // two rows: rows are sized by the largest radius, 40 mm / (2.2 x 1.2 mm) = 15 disks
    World w;
    PackingSpec spec;
    spec.kind = PackingSpec::Kind::deposition;
    spec.count = 30;
    spec.radius = {0.8e-3, 1.2e-3};
    spec.width = 40e-3;
    DiskMaterial material;
    Random rng(14);
    generate_deposition(w, spec, material, rng);
    ASSERT_EQ(w.disks.size(), 30u);
    double rmin = 1.0, rmax = 0.0;
    for (std::size_t k = 0; k < w.disks.size(); ++k) {
        const double r = w.disks.radius[k];
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
        EXPECT_GE(r, 0.8e-3);
        EXPECT_LT(r, 1.2e-3);
        // inside the box: the walls push back only by overlap, which gravity keeps tiny
        EXPECT_GT(w.disks.position[k].x - r, -1e-6 * r);
        EXPECT_LT(w.disks.position[k].x + r, spec.width + 1e-6 * r);
        const double bottom = w.disks.position[k].y - r;
        if (k < 15) {
            // the first row falls onto the empty floor and stays there
            EXPECT_NEAR(bottom, 0.0, 1e-5 * r) << "disk " << k;
        } else {
            EXPECT_GT(bottom, 0.1 * r) << "disk " << k << " of the second row reached the floor";
        }
        EXPECT_EQ(w.disks.velocity[k], (Vec2{}));
    }
    EXPECT_GT(rmax - rmin, 0.2e-3) << "30 draws from 0.8-1.2 mm";
    // settled: overlaps are the weight's squeeze (kn = 1e9 N/m^2), far below a micron
    const auto touching = testing::brute_force_contacts(w);
    EXPECT_GE(touching.size(), 15u);
    for (const auto& [i, j] : touching) {
        const double overlap = w.disks.radius[i] + w.disks.radius[j] - norm(w.disks.position[j] - w.disks.position[i]);
        EXPECT_LT(overlap, 1e-6 * w.disks.radius[i]) << i << "-" << j;
    }
}

TEST(Generate, BondingRuleBondsPairsCloserThanTheGapRatio) {
    // three disks of radius 1 mm in a row, gaps 0.4 mm and 0.6 mm; gap_ratio 0.5 (of R = 1 mm)
    // bonds the first pair only, with rest length = the centre distance and delta = gap / 2R
    World w = testing::make_world(Cell{});
    testing::add_disk(w, {0.0, 0.0}, 1e-3);
    testing::add_disk(w, {2.4e-3, 0.0}, 1e-3);
    testing::add_disk(w, {5.0e-3, 0.0}, 1e-3);
    BondingSpec b;
    b.enabled = true;
    b.gap_ratio = 0.5;
    b.material.law = LinearBondSprings{.kn = 3e7};
    Random rng(1);
    ASSERT_EQ(bond_close_pairs(w, b, rng), 1u);
    EXPECT_EQ(w.bonds.i[0], 0);
    EXPECT_EQ(w.bonds.j[0], 1);
    EXPECT_NEAR(w.bonds.rest_length[0], 2.4e-3, 1e-15);
    EXPECT_NEAR(w.bonds.delta[0], 0.2, 1e-12);
    EXPECT_NEAR(w.bonds.radius[0], 1e-3, 1e-18);
    EXPECT_DOUBLE_EQ(w.bonds.kn0[0], 3e7);
}

}  // namespace
}  // namespace dembond
