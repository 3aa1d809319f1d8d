// The Trent bond's elastic stiffness: eq. 1 in closed form against quadrature, the bending
// integral, Fig. 4 of the paper, the damage laws (eq. 2 and the exact ratio) and the intact
// stiffness of one bond by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "dembond/materials.hpp"
#include "dembond/trent_bond.hpp"

namespace {

using namespace dembond;
using namespace dembond::trent;
constexpr double pi = std::numbers::pi;

const std::vector<double> grid_alpha = {0.05, 0.2, 0.5, 0.8, 0.99, 1.0};
const std::vector<double> grid_beta_fraction = {0.0, 0.1, 0.5, 0.9, 0.999, 1.0 - 1e-6, 1.0 - 1e-9};
const std::vector<double> grid_delta = {0.01, 0.02, 0.05, 0.1, 0.2, 0.5};

TEST(TrentStiffness, TensionClosedFormMatchesQuadratureOverGrid) {
    double worst = 0.0;
    for (double alpha : grid_alpha)
        for (double fraction : grid_beta_fraction)
            for (double delta : grid_delta) {
                const double beta = fraction * alpha;
                const double closed = tension_integral(alpha, beta, delta);
                const double quadrature = tension_integral_quadrature(alpha, beta, delta);
                ASSERT_GT(quadrature, 0.0);
                const double relative = std::abs(closed - quadrature) / quadrature;
                worst = std::max(worst, relative);
                EXPECT_LT(relative, 1e-10)
                    << "alpha " << alpha << " beta " << beta << " delta " << delta;
            }
    // Observed: about 2e-11 at alpha = 1, beta = 1 - 1e-9 (cancellation near w = pi/2).
    EXPECT_LT(worst, 1e-10);
}

TEST(TrentStiffness, BendingClosedFormMatchesQuadratureOverGrid) {
    for (double alpha : grid_alpha)
        for (double fraction : grid_beta_fraction)
            for (double delta : grid_delta) {
                const double beta = fraction * alpha;
                const double closed = bending_integral(alpha, beta, delta);
                const double quadrature = bending_integral_quadrature(alpha, beta, delta);
                ASSERT_GT(quadrature, 0.0);
                EXPECT_LT(std::abs(closed - quadrature) / quadrature, 1e-10)
                    << "alpha " << alpha << " beta " << beta << " delta " << delta;
            }
}

TEST(TrentStiffness, ClosedFormIsThePapersBracketDifference) {
    // Where the limits are well apart the literal eq. 1 bracket is accurate; the stable form
    // used by tension_integral must give the same number.
    for (double delta : grid_delta)
        for (double alpha : {0.3, 0.6, 1.0})
            for (double beta : {0.0, 0.1, 0.25}) {
                const double bracket = tension_antiderivative(std::asin(alpha), delta) -
                                       tension_antiderivative(std::asin(beta), delta);
                EXPECT_NEAR(tension_integral(alpha, beta, delta), bracket, 1e-12 * bracket);
            }
}

TEST(TrentStiffness, BracketDerivativeIsTheFibreIntegrand) {
    // d/dw [-w + a/sqrt(a^2-1) arccos((a cos w - 1)/(a - cos w))] = cos w / (a - cos w).
    const double h = 1e-5;
    for (double delta : {0.01, 0.05, 0.5})
        for (double w : {0.05, 0.3, 0.7, 1.2, 1.5}) {
            const double difference = (tension_antiderivative(w + h, delta) -
                                        tension_antiderivative(w - h, delta)) / (2.0 * h);
            const double integrand = std::cos(w) / (1.0 + delta - std::cos(w));
            EXPECT_NEAR(difference, integrand, 1e-8 * integrand) << "delta " << delta << " w " << w;
            EXPECT_DOUBLE_EQ(tension_integrand(w, delta), integrand);
            EXPECT_DOUBLE_EQ(bending_integrand(w, delta), std::sin(w) * std::sin(w) * integrand);
        }
}

TEST(TrentStiffness, HandValuesForFullWidthBond) {
    // alpha = 1, beta = 0, delta = 1 (a = 2): the bracket at pi/2 is -pi/2 + 2/sqrt(3) acos(-1/2)
    // and vanishes at 0, so K = -pi/2 + 4 pi / (3 sqrt 3); then
    // B = pi/4 + 0 + a - (a^2 - 1) K = 2 + 7 pi / 4 - 4 pi / sqrt 3.
    const double K = -pi / 2.0 + 4.0 * pi / (3.0 * std::sqrt(3.0));
    const double B = 2.0 + 7.0 * pi / 4.0 - 4.0 * pi / std::sqrt(3.0);
    EXPECT_NEAR(K, 0.8476028255173937, 1e-15);
    EXPECT_NEAR(B, 0.2425896868452666, 1e-14);
    EXPECT_NEAR(tension_integral(1.0, 0.0, 1.0), K, 1e-14);
    EXPECT_NEAR(tension_integral_quadrature(1.0, 0.0, 1.0), K, 1e-13);
    EXPECT_NEAR(bending_integral(1.0, 0.0, 1.0), B, 1e-14);
    EXPECT_NEAR(bending_integral_quadrature(1.0, 0.0, 1.0), B, 1e-13);
}

TEST(TrentStiffness, IntactStiffnessByHand) {
    TrentCement m;
    m.E = 1.0e9;
    m.nu = 0.25;
    const double R = 2.0e-3;
    const Stiffness s = intact_stiffness(m, R, 1.0, 1.0);
    // kn = E K = 8.476028e8 N/m^2; ks = E/(2 (1.25)) K = 3.390411e8; kr = E R^2 B = 970.3588 N/rad.
    EXPECT_NEAR(s.kn, 8.476028255173937e8, 1e-3);
    EXPECT_NEAR(s.ks, 3.390411302069575e8, 1e-3);
    EXPECT_NEAR(s.kr, 970.3587473810664, 1e-9);
}

TEST(TrentStiffness, Figure4RatiosFallBelowTheStraightLine) {
    // Relative tension stiffness K(0.5, 0.25, delta) / K(0.5, 0, delta) at beta/alpha = 0.5.
    const auto ratio = [](double delta) {
        return tension_integral(0.5, 0.25, delta) / tension_integral(0.5, 0.0, delta);
    };
    EXPECT_NEAR(ratio(0.01), 0.180553, 1e-6);
    EXPECT_NEAR(ratio(0.05), 0.331147, 1e-6);
    EXPECT_NEAR(ratio(0.1), 0.390324, 1e-6);
    EXPECT_NEAR(ratio(0.2), 0.434756, 1e-6);
    EXPECT_NEAR(ratio(0.5), 0.470316, 1e-6);
    // The same from the independent quadrature.
    EXPECT_NEAR(tension_integral_quadrature(0.5, 0.25, 0.01) /
                    tension_integral_quadrature(0.5, 0.0, 0.01), 0.180553, 1e-6);
    // Every ratio is below the linear law 1 - beta/alpha, and approaches it as delta grows.
    for (double delta : {0.01, 0.05, 0.1, 0.2, 0.5})
        for (double fraction : {0.1, 0.3, 0.5, 0.7, 0.9}) {
            const double exact = tension_integral(0.5, 0.5 * fraction, delta) /
                                 tension_integral(0.5, 0.0, delta);
            EXPECT_LT(exact, 1.0 - fraction);
        }
    EXPECT_LT(ratio(0.01), ratio(0.05));
    EXPECT_LT(ratio(0.05), ratio(0.5));
}

TEST(TrentStiffness, StraightLineHoldsForANarrowBond) {
    // docs/bond-model.md §2: the largest gap between K(beta)/K(0) and 1 - beta/alpha over
    // beta/alpha in (0, 1), sampled every 0.01, for delta >= 0.05: about 1 % at alpha = 0.1
    // (the paper's statement about Fig. 4), 17 % at alpha = 0.5.
    const auto largest_gap = [](double alpha, double delta) {
        double gap = 0.0;
        for (int k = 1; k < 100; ++k) {
            const double f = k / 100.0;
            const double exact = tension_integral(alpha, f * alpha, delta) / tension_integral(alpha, 0.0, delta);
            gap = std::max(gap, std::abs(exact - (1.0 - f)));
        }
        return gap;
    };
    for (double delta : {0.05, 0.1, 0.2, 0.5}) EXPECT_LT(largest_gap(0.1, delta), 0.0125) << delta;
    EXPECT_NEAR(largest_gap(0.1, 0.05), 0.0123, 1e-4);
    EXPECT_NEAR(largest_gap(0.5, 0.05), 0.1692, 1e-4);
    EXPECT_GT(largest_gap(0.2, 0.05), 0.04);
}

TEST(TrentStiffness, LinearAndExactDamageFactors) {
    const DamageFactors linear = damage_factors(DamageLaw::linear, 0.5, 0.25, 0.01);
    EXPECT_DOUBLE_EQ(linear.normal, 0.5);
    EXPECT_DOUBLE_EQ(linear.shear, 0.5);
    EXPECT_DOUBLE_EQ(linear.bending, 0.5);
    const DamageFactors exact = damage_factors(DamageLaw::exact, 0.5, 0.25, 0.01);
    EXPECT_NEAR(exact.normal, 0.180553, 1e-6);
    EXPECT_DOUBLE_EQ(exact.shear, exact.normal);
    // Bending weights the outer fibres (y^2), which the central crack spares: B(beta)/B(0)
    // stays well above the tension ratio.
    EXPECT_NEAR(exact.bending, bending_integral(0.5, 0.25, 0.01) / bending_integral(0.5, 0.0, 0.01),
                1e-15);
    EXPECT_NEAR(exact.bending, 0.6758, 1e-4);

    for (DamageLaw law : {DamageLaw::linear, DamageLaw::exact}) {
        const DamageFactors intact = damage_factors(law, 0.5, 0.0, 0.05);
        EXPECT_EQ(intact.normal, 1.0);
        EXPECT_EQ(intact.bending, 1.0);
        const DamageFactors gone = damage_factors(law, 0.5, 0.5, 0.05);
        EXPECT_EQ(gone.normal, 0.0);
        EXPECT_EQ(gone.shear, 0.0);
        EXPECT_EQ(gone.bending, 0.0);
        double previous = 1.0;
        for (int i = 1; i < 50; ++i) {  // monotone loss of stiffness with the crack
            const double f = damage_factors(law, 0.5, 0.5 * i / 50.0, 0.05).normal;
            EXPECT_LT(f, previous);
            previous = f;
        }
    }
}

TEST(TrentStiffness, DegenerateArguments) {
    EXPECT_EQ(tension_integral(0.5, 0.5, 0.1), 0.0);
    EXPECT_EQ(bending_integral(0.5, 0.5, 0.1), 0.0);
    EXPECT_TRUE(std::isnan(tension_integral(0.5, 0.6, 0.1)));  // beta > alpha
    EXPECT_TRUE(std::isnan(tension_integral(0.5, 0.1, 0.0)));  // delta > 0 is required
    EXPECT_TRUE(std::isnan(bending_integral(1.5, 0.1, 0.1)));  // alpha > 1
}

TEST(TrentStiffness, BreakModeNames) {
    EXPECT_STREQ(to_string(BreakMode::tension), "tension");
    EXPECT_STREQ(to_string(BreakMode::shear), "shear");
    EXPECT_STREQ(to_string(BreakMode::mixed), "mixed");
}

}  // namespace
