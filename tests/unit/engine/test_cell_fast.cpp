// The rectangular-cell short forms of Cell (include/dembond/cell.hpp) give the bits of the
// general 2x2 forms, zeros and signed zeros included (docs/performance.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "dembond/cell.hpp"
#include "dembond/generate.hpp"

namespace dembond {
namespace {

bool same(Vec2 a, Vec2 b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The general forms, as Cell computed them before the short forms.
Vec2 general_image(const Mat2& h, bool px, bool py, Vec2 d) {
    if (!px && !py) return d;
    Vec2 s = h.inverse() * d;
    if (px) s.x -= std::floor(s.x + 0.5);
    if (py) s.y -= std::floor(s.y + 0.5);
    return h * s;
}
Vec2 general_wrap(const Mat2& h, bool px, bool py, Vec2 x) {
    if (!px && !py) return x;
    Vec2 s = h.inverse() * x;
    if (px) s.x -= std::floor(s.x);
    if (py) s.y -= std::floor(s.y);
    return h * s;
}

TEST(CellFast, RectangularShortFormsEqualTheGeneralForms) {
    Random rng(77);
    const double special[] = {0.0, -0.0, 1e-310, -1e-310, 0.5, -0.5, 1.0, -1.0, 2.0, 1e-17, -1e-17};
    int checked = 0;
    for (int trial = 0; trial < 100000; ++trial) {
        const double w = trial % 5 == 0 ? 1.0 : std::pow(10.0, rng.uniform(-4.0, 3.0));
        const double hh = trial % 7 == 0 ? w : w * rng.uniform(0.2, 5.0);
        const bool px = trial % 4 != 3, py = trial % 3 != 2;
        const Mat2 h = Mat2::diagonal(w, hh);
        const Cell cell(h, px, py);
        auto pick = [&](double scale) {
            const int k = static_cast<int>(rng.uniform(0.0, 16.0));
            if (k < 11) return special[k] * (k >= 4 && k <= 8 ? scale : 1.0);
            return scale * rng.uniform(-2.0, 2.0);
        };
        const Vec2 d{pick(w), pick(hh)};
        const Vec2 s{pick(1.0), pick(1.0)};
        ASSERT_TRUE(same(cell.minimum_image(d), general_image(h, px, py, d))) << trial;
        ASSERT_TRUE(same(cell.wrap(d), general_wrap(h, px, py, d))) << trial;
        ASSERT_TRUE(same(cell.fractional(d), h.inverse() * d)) << trial;
        ASSERT_TRUE(same(cell.cartesian(s), h * s)) << trial;
        ++checked;
    }
    EXPECT_EQ(checked, 100000);
}

TEST(CellFast, ShearedCellsUseTheGeneralForms) {
    const Mat2 h{2.0, 0.3, 0.0, 1.5};
    const Cell cell(h, true, true);
    const Vec2 d{1.3, -0.9};
    EXPECT_TRUE(same(cell.minimum_image(d), general_image(h, true, true, d)));
    EXPECT_TRUE(same(cell.wrap(d), general_wrap(h, true, true, d)));
}

}  // namespace
}  // namespace dembond
