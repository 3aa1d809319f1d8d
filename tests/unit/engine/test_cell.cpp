// The periodic cell (docs/model.md §11): the minimum image in a sheared (non-rectangular)
// cell against a brute-force search over images, wrapping, deformation, and a contact
// across the boundary of a sheared cell.
#include <gtest/gtest.h>

#include <cmath>

#include "support/builders.hpp"

namespace dembond {
namespace {

/// The shortest of d + h k over integer k in [-6, 6]^2 (along the periodic axes only).
Vec2 brute_force_image(const Cell& cell, Vec2 d) {
    Vec2 best = d;
    const int r0 = cell.periodic(0) ? 6 : 0, r1 = cell.periodic(1) ? 6 : 0;
    for (int a = -r0; a <= r0; ++a)
        for (int b = -r1; b <= r1; ++b) {
            const Vec2 c = d + cell.h().col0() * a + cell.h().col1() * b;
            if (norm2(c) < norm2(best)) best = c;
        }
    return best;
}

double min_width(const Cell& c) { return std::min(c.perpendicular_width(0), c.perpendicular_width(1)); }

TEST(Cell, MinimumImageMatchesBruteForceInShearedCells) {
    // Cells sheared by up to 45 degrees, one also stretched and rotated: for every vector
    // whose shortest image is shorter than half the smallest perpendicular width (all the
    // engine ever asks, since pair reach < width / 3), the rounding rule gives exactly that
    // image; and always an image of d (d minus a lattice vector) with fractional
    // components in [-1/2, 1/2).
    const Mat2 cells[] = {
        Mat2::from_columns({1.0, 0.0}, {0.7, 0.9}),
        Mat2::from_columns({1.0, 0.0}, {-1.0, 1.0}),
        Mat2::from_columns({0.8, 0.3}, {0.5, 1.1}),
        Mat2::from_columns({2.0, 0.0}, {0.3, 0.5}),
    };
    Random rng(42);
    for (const Mat2& h : cells) {
        const Cell cell(h, true, true);
        int checked_short = 0;
        for (int trial = 0; trial < 20000; ++trial) {
            const Vec2 d{rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)};
            const Vec2 m = cell.minimum_image(d);
            // an image of d
            const Vec2 k = cell.fractional(d - m);
            EXPECT_NEAR(k.x, std::round(k.x), 1e-9);
            EXPECT_NEAR(k.y, std::round(k.y), 1e-9);
            const Vec2 s = cell.fractional(m);
            EXPECT_GE(s.x, -0.5 - 1e-12);
            EXPECT_LT(s.x, 0.5 + 1e-12);
            EXPECT_GE(s.y, -0.5 - 1e-12);
            EXPECT_LT(s.y, 0.5 + 1e-12);
            const Vec2 best = brute_force_image(cell, d);
            if (norm(best) < 0.5 * min_width(cell)) {
                ++checked_short;
                EXPECT_NEAR(m.x, best.x, 1e-12) << "d = (" << d.x << ", " << d.y << ")";
                EXPECT_NEAR(m.y, best.y, 1e-12) << "d = (" << d.x << ", " << d.y << ")";
            }
        }
        EXPECT_GT(checked_short, 100);
    }
}

TEST(Cell, MinimumImageAlongOnePeriodicAxisOnly) {
    const Cell cell(Mat2::from_columns({1.0, 0.0}, {0.4, 1.0}), true, false);
    // periodic along the first vector only: x shifts by whole cell widths, y never
    EXPECT_NEAR(cell.minimum_image({0.9, 0.0}).x, -0.1, 1e-15);
    // d = (0, 3): fractional (-1.2, 3), the first component brought to -0.2: x = -0.2 + 0.4 * 3
    EXPECT_NEAR(cell.minimum_image({0.0, 3.0}).x, 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(cell.minimum_image({0.0, 3.0}).y, 3.0);
    const Cell open;
    EXPECT_EQ(open.minimum_image({5.0, -7.0}), (Vec2{5.0, -7.0}));
}

TEST(Cell, WrapDeformAndWidths) {
    Cell cell(Mat2::from_columns({1.0, 0.0}, {0.5, 2.0}), true, true);
    // area |det h| = 2; perpendicular widths: area / |other vector|
    EXPECT_DOUBLE_EQ(cell.area(), 2.0);
    EXPECT_DOUBLE_EQ(cell.perpendicular_width(0), 2.0 / std::sqrt(0.25 + 4.0));
    EXPECT_DOUBLE_EQ(cell.perpendicular_width(1), 2.0);
    // wrap: fractional components into [0, 1)
    const Vec2 x{-0.3, 4.5};  // s = h^-1 x = (-0.3 - 0.25 * 4.5, 2.25) = (-1.425, 2.25)
    const Vec2 s = cell.fractional(cell.wrap(x));
    EXPECT_NEAR(s.x, 0.575, 1e-14);
    EXPECT_NEAR(s.y, 0.25, 1e-14);
    // deform: h <- (I + L dt) h
    const Mat2 L{0.1, 0.2, 0.0, -0.3};
    cell.deform(L, 0.5);
    const Mat2 expected = (Mat2::identity() + L * 0.5) * Mat2::from_columns({1.0, 0.0}, {0.5, 2.0});
    EXPECT_EQ(cell.h(), expected);
    EXPECT_NEAR((cell.h() * cell.h_inverse()).xx, 1.0, 1e-15);
    EXPECT_NEAR((cell.h() * cell.h_inverse()).xy, 0.0, 1e-15);
}

TEST(Cell, ContactAcrossTheBoundaryOfAShearedCell) {
    // Cell vectors (10, 0) mm and (4, 8) mm: the top edge is the bottom edge shifted by
    // (4, 8) mm. Disk 0 near the top edge, disk 1 near the bottom edge at the image of
    // x0 + b minus the second cell vector, so that the minimum image of x1 - x0 is
    // b = 1.9 (0.6, 0.8) mm = (1.14, 1.52) mm.
    // A rectangular rule (ignoring the shear) would see them 4 mm apart along x.
    const Mat2 h = Mat2::from_columns({10e-3, 0.0}, {4e-3, 8e-3});
    World w = testing::make_world(Cell(h, true, true));
    const Vec2 x0{7.0e-3, 7.5e-3};
    const Vec2 b{1.14e-3, 1.52e-3};
    const Vec2 x1 = w.cell.wrap(x0 + b);
    ASSERT_LT(x1.y, 2e-3) << "disk 1 should sit at the bottom of the cell";
    testing::add_disk(w, x0, 1e-3);
    testing::add_disk(w, x1, 1e-3);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    ASSERT_EQ(sim.touching_pairs(), 1u);
    // overlap 2 - 1.9 = 0.1 mm, Fn = kn u = 1e8 * 1e-4 = 1e4 N/m on disk 1 along n = (0.6, 0.8)
    const auto& d = sim.world().disks;
    EXPECT_NEAR(d.force[1].x, 1e4 * 0.6, 1e4 * 1e-9);
    EXPECT_NEAR(d.force[1].y, 1e4 * 0.8, 1e4 * 1e-9);
    EXPECT_NEAR(d.force[0].x, -1e4 * 0.6, 1e4 * 1e-9);
    EXPECT_NEAR(d.force[0].y, -1e4 * 0.8, 1e4 * 1e-9);
    // and the stress uses the short branch vector: sum l (x) F_i = -1.9e-3 * 1e4 n (x) n
    const Mat2 s = sim.stress_sums().contact;
    EXPECT_NEAR(s.xx, -19.0 * 0.36, 19.0 * 1e-9);
    EXPECT_NEAR(s.xy, -19.0 * 0.48, 19.0 * 1e-9);
    EXPECT_NEAR(s.yy, -19.0 * 0.64, 19.0 * 1e-9);
}

TEST(Cell, ContactAcrossTheCornerOfAShearedCell) {
    // The same cell, disk 1 across both edges at once (the corner).
    const Mat2 h = Mat2::from_columns({10e-3, 0.0}, {4e-3, 8e-3});
    World w = testing::make_world(Cell(h, true, true));
    // x0 at fractional (0.97, 0.95); b points up and right
    const Vec2 x0 = w.cell.cartesian({0.97, 0.95});
    const Vec2 b{1.52e-3, 1.14e-3};  // |b| = 1.9 mm, n = (0.8, 0.6)
    const Vec2 x1 = w.cell.wrap(x0 + b);
    const Vec2 s1 = w.cell.fractional(x1);
    ASSERT_LT(s1.x, 0.5);
    ASSERT_LT(s1.y, 0.5);
    testing::add_disk(w, x0, 1e-3);
    testing::add_disk(w, x1, 1e-3);
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    ASSERT_EQ(sim.touching_pairs(), 1u);
    const auto& d = sim.world().disks;
    EXPECT_NEAR(d.force[1].x, 1e4 * 0.8, 1e4 * 1e-9);
    EXPECT_NEAR(d.force[1].y, 1e4 * 0.6, 1e4 * 1e-9);
}

}  // namespace
}  // namespace dembond
