// Fracture of the Trent bond: stresses, the modified Griffith criterion (eq. 5) and one step
// of crack growth at a finite speed (eqs. 2-4): no growth, full growth, arrest inside the
// step, breakage, the energy balance, the Kaiser effect, rate dependence, and the different
// behaviour of the nominal and ligament stress measures (docs/bond-model.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "dembond/materials.hpp"
#include "dembond/trent_bond.hpp"

namespace {

using namespace dembond;
using namespace dembond::trent;

// One bond: R = 1 mm, alpha = 0.5, delta = 0.05, E = 1 GPa, nu = 0.25, T = 1 J/m^2,
// d = 100 m/s. The crack grows by d dt / R = 1e-3 (dt = 1e-8 s) or 1e-2 (dt = 1e-7 s) of R
// per step; kn0 = 6.318e9 N/m^2.
struct Bond {
    TrentCement m;
    Geometry g{1.0e-3, 0.5, 0.05};
    Stiffness k;
    Bond(BondStressMeasure measure = BondStressMeasure::nominal,
         DamageLaw law = DamageLaw::linear) {
        m.E = 1.0e9;
        m.nu = 0.25;
        m.T = 1.0;
        m.crack_speed = 100.0;
        m.stress_measure = measure;
        m.damage_law = law;
        m.residual_ligament = 0.0;  // the literal rule (break at alpha) unless a test sets one
        k = intact_stiffness(m, g.R, g.alpha, g.delta);
    }
    double half_width(double beta) const {
        return m.stress_measure == BondStressMeasure::ligament ? (g.alpha - beta) * g.R
                                                               : g.alpha * g.R;
    }
    // The opening at which pure tension meets the strength with crack beta.
    double initiation_opening(double beta) const {
        const double f = damage_factors(m.damage_law, g.alpha, beta, g.delta).normal;
        return 2.0 * half_width(beta) * griffith_strength(m, beta * g.R) / (k.kn * f);
    }
    double growth_per_step(double dt) const { return m.crack_speed * dt / g.R; }
    StepResult step(double beta, double un, double dt, double us = 0.0, double theta = 0.0,
                    bool breakable = true) const {
        return advance(m, g, k, beta, Displacements{un, us, theta}, dt, breakable);
    }
    double excess(double beta, const Displacements& u) const {
        const DamageFactors f = damage_factors(m.damage_law, g.alpha, beta, g.delta);
        const double fn = (u.un >= 0.0 ? f.normal : 1.0) * k.kn * u.un;
        const BondStress s = bond_stress(m, g.R, g.alpha, beta, fn, f.shear * k.ks * u.us,
                                         f.bending * k.kr * u.theta_r);
        return effective_stress(m, s) - griffith_strength(m, beta * g.R);
    }
};

constexpr double fast_dt = 1.0e-7;  // growth 1e-2 per step
constexpr double fine_dt = 1.0e-8;  // growth 1e-3 per step

// ---- stresses and strength ----------------------------------------------------------------

TEST(TrentFracture, GriffithStrengthHandValue) {
    TrentCement m;
    m.E = 1.0e9;
    m.nu = 0.25;
    m.T = 2.0;
    // sqrt(pi * 2 * 1e9 / (2 * 0.9375 * 1e-4)) = 5.788810036e6 Pa.
    EXPECT_NEAR(griffith_strength(m, 1.0e-4), 5.788810036466141e6, 1e-6);
    // S falls as c^(-1/2).
    EXPECT_NEAR(griffith_strength(m, 4.0e-4), 0.5 * 5.788810036466141e6, 1e-6);
    EXPECT_EQ(griffith_strength(m, 0.0), std::numeric_limits<double>::infinity());
}

TEST(TrentFracture, BondStressWithBendingByHand) {
    TrentCement m;
    const double R = 1.0e-3, alpha = 0.5;
    // nominal: h = alpha R = 5e-4; sigma_n = 1000 / 1e-3 + 3 * 0.01 / (2 * 2.5e-7) = 1.06e6.
    BondStress s = bond_stress(m, R, alpha, 0.25, 1000.0, 500.0, 0.01);
    EXPECT_NEAR(s.normal, 1.06e6, 1e-6);
    EXPECT_NEAR(s.shear, 5.0e5, 1e-7);
    // The bending term has no sign: one edge is in tension either way.
    EXPECT_NEAR(bond_stress(m, R, alpha, 0.25, 1000.0, 500.0, -0.01).normal, 1.06e6, 1e-6);
    // ligament: h = (alpha - beta) R = 2.5e-4; 1000 / 5e-4 + 0.03 / (2 * 6.25e-8) = 2.24e6.
    m.stress_measure = BondStressMeasure::ligament;
    s = bond_stress(m, R, alpha, 0.25, 1000.0, 500.0, 0.01);
    EXPECT_NEAR(s.normal, 2.24e6, 1e-6);
    EXPECT_NEAR(s.shear, 1.0e6, 1e-7);
    // No ligament left: infinite stress if anything is carried, zero otherwise (no NaN).
    s = bond_stress(m, R, alpha, alpha, 1.0, -1.0, 0.0);
    EXPECT_EQ(s.normal, std::numeric_limits<double>::infinity());
    EXPECT_EQ(s.shear, -std::numeric_limits<double>::infinity());
    s = bond_stress(m, R, alpha, alpha, 0.0, 0.0, 0.0);
    EXPECT_EQ(s.normal, 0.0);
    EXPECT_EQ(s.shear, 0.0);
}

TEST(TrentFracture, BelowStrengthIsTheHypotComparison) {
    // below_strength settles sigma_e < S from the squares where they can; it must agree with
    // the hypot comparison everywhere, most of all at strengths a few ulps from sigma_e and
    // where the squares overflow, underflow or are NaN
    TrentCement m;
    m.nu = 0.25;
    std::uint64_t state = 12345;
    auto uniform = [&state] {  // splitmix64 in [0, 1)
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    };
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<BondStress> stresses = {{0.0, 0.0}, {-1e6, 0.0}, {inf, 1.0}, {1.0, -inf}, {nan, 1.0}, {1.0, nan},
                                        {1e200, 1e200}, {1e-200, 3e-200}, {1e160, 0.0}, {0.0, 1e-170}};
    for (int k = 0; k < 20000; ++k) {
        const double scale = std::pow(10.0, -12.0 + 24.0 * uniform());
        stresses.push_back({scale * (2.0 * uniform() - 0.5), scale * (2.0 * uniform() - 1.0)});
    }
    int below = 0, not_below = 0;
    for (const BondStress& s : stresses) {
        const double e = effective_stress(m, s);
        std::vector<double> strengths = {0.0, inf, nan, 1e-130, 1e155, 2.0 * e, 0.5 * e, e};
        for (double x = e, y = e, k = 0; k < 4; ++k) {  // the ulps on either side of sigma_e
            x = std::nextafter(x, inf);
            y = std::nextafter(y, 0.0);
            strengths.push_back(x);
            strengths.push_back(y);
        }
        for (double S : strengths) {
            const bool expected = e < S;
            ASSERT_EQ(below_strength(m, s, S), expected) << "sigma_n " << s.normal << ", sigma_s " << s.shear << ", S " << S;
            (expected ? below : not_below) += 1;
        }
    }
    EXPECT_GT(below, 50000);
    EXPECT_GT(not_below, 50000);
}

TEST(TrentFracture, EffectiveStressAndMode) {
    TrentCement m;
    m.nu = 0.25;
    // sqrt(3e6^2 + 4e6^2 / 2.5) = 3.924283374e6.
    EXPECT_NEAR(effective_stress(m, {3.0e6, 4.0e6}), 3.924283374069717e6, 1e-6);
    // Compression does not drive the crack: only the shear term remains, sqrt(6.4e12).
    EXPECT_NEAR(effective_stress(m, {-3.0e6, 4.0e6}), 2.529822128134704e6, 1e-6);
    EXPECT_EQ(effective_stress(m, {-3.0e6, 0.0}), 0.0);
    EXPECT_EQ(dominant_mode(m, {3.0e6, 0.0}), BreakMode::tension);
    EXPECT_EQ(dominant_mode(m, {3.0e6, 1.0e6}), BreakMode::tension);  // 9 vs 0.4
    EXPECT_EQ(dominant_mode(m, {-1.0e6, 1.0e6}), BreakMode::shear);
    EXPECT_EQ(dominant_mode(m, {1.0e6, 2.0e6}), BreakMode::mixed);   // 1 vs 1.6
    EXPECT_EQ(dominant_mode(m, {0.0, 0.0}), BreakMode::tension);
}

TEST(TrentFracture, CrackFrictionRelievesTheShearOfAClosedCrackOnly) {
    TrentCement m;
    m.nu = 0.25;
    m.crack_friction = 0.5;
    // compression 3 MPa: the driving shear is 4 - 0.5 x 3 = 2.5 MPa, sigma_e = 2.5e6 / sqrt(2.5)
    EXPECT_NEAR(effective_stress(m, {-3.0e6, 4.0e6}), 1.5811388300841898e6, 1e-6);
    EXPECT_NEAR(effective_stress(m, {-3.0e6, -4.0e6}), 1.5811388300841898e6, 1e-6);  // either sense of shear
    // in tension the faces are open: eq. 5 as printed
    EXPECT_NEAR(effective_stress(m, {3.0e6, 4.0e6}), 3.924283374069717e6, 1e-6);
    // friction holds the whole shear: nothing drives the crack, and the mode is no shear
    EXPECT_EQ(effective_stress(m, {-10.0e6, 4.0e6}), 0.0);
    EXPECT_EQ(dominant_mode(m, {-10.0e6, 4.0e6}), BreakMode::tension);
    EXPECT_EQ(dominant_mode(m, {-3.0e6, 4.0e6}), BreakMode::shear);
    // an infinite compression (the ligament measure with no ligament) is no NaN
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(effective_stress(m, {-inf, 4.0e6}), 0.0);
    EXPECT_EQ(effective_stress(m, {-inf, inf}), 0.0);
    EXPECT_EQ(below_strength(m, {-10.0e6, 4.0e6}, 1.0), true);
    EXPECT_EQ(below_strength(m, {-3.0e6, 4.0e6}, 1.5e6), false);
    EXPECT_EQ(below_strength(m, {-3.0e6, 4.0e6}, 1.6e6), true);
}

TEST(TrentFracture, CrackFrictionHoldsACrackThatShearUnderCompressionWouldGrow) {
    // a crack beta = 0.05 closed by a compression |sigma_n| equal to its shear stress sigma_s,
    // with sigma_s / sqrt(2 (1 + nu)) = 1.2 S: without friction it grows; with mu_c = 1/3 the
    // driving shear is 2/3 sigma_s, 0.8 S, and it holds, forces as without growth
    Bond b;
    const double beta = 0.05;
    const double h = b.half_width(beta), S = griffith_strength(b.m, beta * b.g.R);
    const DamageFactors f = damage_factors(b.m.damage_law, b.g.alpha, beta, b.g.delta);
    const double sigma_s = 1.2 * S * std::sqrt(2.0 * (1.0 + b.m.nu));
    const double us = sigma_s * 2.0 * h / (f.shear * b.k.ks);
    const double un = -sigma_s * 2.0 * h / b.k.kn;  // intact kn in compression
    const StepResult plain = b.step(beta, un, fast_dt, us);
    EXPECT_GT(plain.beta, beta) << "shear under compression grows the crack of eq. 5 as printed";
    b.m.crack_friction = 1.0 / 3.0;
    const StepResult held = b.step(beta, un, fast_dt, us);
    EXPECT_EQ(held.growth, Growth::none);
    EXPECT_EQ(held.beta, beta);
    EXPECT_EQ(held.fs, f.shear * b.k.ks * us);
    // and in tension the same shear with the same friction grows it as before
    const StepResult open = b.step(beta, -un, fast_dt, us);
    b.m.crack_friction = 0.0;
    const StepResult open_plain = b.step(beta, -un, fast_dt, us);
    EXPECT_EQ(open.beta, open_plain.beta);
    EXPECT_GT(open.beta, beta);
}

// ---- one step -------------------------------------------------------------------------------

TEST(TrentFracture, NoGrowthBelowStrength) {
    const Bond b;
    const double beta = 0.05;
    const double un = 0.9 * b.initiation_opening(beta);
    const StepResult r = b.step(beta, un, fast_dt, 1.0e-8, 1.0e-4);
    EXPECT_EQ(r.growth, Growth::none);
    EXPECT_EQ(r.beta, beta);
    const DamageFactors f = damage_factors(DamageLaw::linear, b.g.alpha, beta, b.g.delta);
    EXPECT_EQ(r.fn, f.normal * b.k.kn * un);
    EXPECT_EQ(r.fs, f.shear * b.k.ks * 1.0e-8);
    EXPECT_EQ(r.moment, f.bending * b.k.kr * 1.0e-4);
    EXPECT_DOUBLE_EQ(r.energy, 0.5 * (r.fn * un + r.fs * 1.0e-8 + r.moment * 1.0e-4));
    EXPECT_EQ(r.released, 0.0);
    EXPECT_EQ(r.surface, 0.0);
}

TEST(TrentFracture, FullGrowthIsExactlyCrackSpeedTimesStep) {
    // Nominal measure below alpha/3: the stress ratio rises with the crack, so the whole
    // step's growth d dt / R is kept.
    const Bond b;
    const double beta = 0.05;
    const double un = 1.01 * b.initiation_opening(beta);
    const StepResult r = b.step(beta, un, fast_dt);
    ASSERT_EQ(r.growth, Growth::full);
    const double expected = beta + b.m.crack_speed * fast_dt / b.g.R;
    EXPECT_EQ(r.beta, expected);
    EXPECT_NEAR(r.beta - beta, 0.01, 1e-15);
    EXPECT_DOUBLE_EQ(r.fn, (1.0 - expected / b.g.alpha) * b.k.kn * un);
    EXPECT_NEAR(r.surface, 4.0 * b.m.T * b.g.R * 0.01, 1e-17);
    // The stiffness lost, at this step's opening: 1/2 (0.01 / alpha) kn0 un^2.
    EXPECT_NEAR(r.released, 0.5 * (0.01 / b.g.alpha) * b.k.kn * un * un, 1e-12 * r.released);
    EXPECT_EQ(r.mode, BreakMode::tension);
}

TEST(TrentFracture, ArrestInsideTheStepSatisfiesTheCriterion) {
    const Bond b;
    const double beta = 0.3;  // past alpha/3: the stress ratio falls as the crack grows
    const double un = 1.001 * b.initiation_opening(beta);
    const StepResult r = b.step(beta, un, fast_dt);
    ASSERT_EQ(r.growth, Growth::arrested);
    EXPECT_GT(r.beta, beta);
    EXPECT_LT(r.beta, beta + b.growth_per_step(fast_dt));
    const double strength = griffith_strength(b.m, r.beta * b.g.R);
    const double effective = effective_stress(b.m, bond_stress(b.m, b.g.R, b.g.alpha, r.beta,
                                                               r.fn, r.fs, r.moment));
    EXPECT_NEAR(effective, strength, 1e-12 * strength);
    // sigma ~ (1 - beta/alpha) beta^(1/2): the arrest is where that falls by 1/1.001.
    EXPECT_NEAR((1.0 - r.beta / b.g.alpha) * std::sqrt(r.beta),
                (1.0 - beta / b.g.alpha) * std::sqrt(beta) / 1.001, 1e-13);

    // The same holds for mixed loading, the exact law and the ligament measure, wherever the
    // step arrests.
    int arrested = 0;
    for (DamageLaw law : {DamageLaw::linear, DamageLaw::exact})
        for (BondStressMeasure measure : {BondStressMeasure::nominal, BondStressMeasure::ligament})
            for (double beta0 : {0.2, 0.3, 0.4})
                for (double shear_share : {0.0, 0.5, 1.0})
                    for (double overload : {1.0001, 1.003, 1.03}) {
                        const Bond c(measure, law);
                        const double opening = overload * c.initiation_opening(beta0);
                        const Displacements u{opening * (1.0 - shear_share),
                                              2.0 * opening * shear_share, 0.3 * opening / c.g.R};
                        // Scale the displacements to sit just past the criterion.
                        double lo = 0.0, hi = 1.0;
                        while (c.excess(beta0, {u.un * hi, u.us * hi, u.theta_r * hi}) < 0.0)
                            hi *= 2.0;
                        for (int i = 0; i < 200; ++i) {
                            const double mid = 0.5 * (lo + hi);
                            (c.excess(beta0, {u.un * mid, u.us * mid, u.theta_r * mid}) < 0.0
                                 ? lo : hi) = mid;
                        }
                        const double s = hi * overload;
                        const Displacements v{u.un * s, u.us * s, u.theta_r * s};
                        const StepResult q = advance(c.m, c.g, c.k, beta0, v, fast_dt, true);
                        if (q.growth != Growth::arrested) continue;
                        ++arrested;
                        EXPECT_GT(q.beta, beta0);
                        EXPECT_LT(q.beta, beta0 + c.growth_per_step(fast_dt));
                        const double S = griffith_strength(c.m, q.beta * c.g.R);
                        EXPECT_NEAR(c.excess(q.beta, v), 0.0, 1e-12 * S);
                    }
    EXPECT_GE(arrested, 40);  // 48 of the 108 cases arrest
}

TEST(TrentFracture, CompressionIsUndamaged) {
    const Bond b;
    const double beta = 0.4;  // 80 % cracked
    const double un = -5.0e-6;
    const StepResult r = b.step(beta, un, fast_dt);
    EXPECT_EQ(r.growth, Growth::none);  // compression does not drive the crack
    EXPECT_EQ(r.fn, b.k.kn * un);       // the crack closes: intact kn
    EXPECT_DOUBLE_EQ(r.energy, 0.5 * b.k.kn * un * un);
    // A shear-driven step in compression keeps kn0 and releases only shear stiffness.
    const double us = 4.0e-5;
    const StepResult s = b.step(0.3, un, fast_dt, us);
    ASSERT_NE(s.growth, Growth::none);
    EXPECT_EQ(s.fn, b.k.kn * un);
    const double lost = 1.0 - s.beta / b.g.alpha;
    EXPECT_NEAR(s.released, 0.5 * ((1.0 - 0.3 / b.g.alpha) - lost) * b.k.ks * us * us,
                1e-12 * s.released);
    EXPECT_EQ(s.mode, BreakMode::shear);
}

TEST(TrentFracture, UnbreakableAndPerfectBondsNeverGrow) {
    const Bond b;
    const double un = 1.0e3 * b.initiation_opening(0.2);
    const StepResult r = b.step(0.2, un, fast_dt, un, 1.0, /*breakable=*/false);
    EXPECT_EQ(r.growth, Growth::none);
    EXPECT_EQ(r.beta, 0.2);
    EXPECT_EQ(r.fn, (1.0 - 0.2 / b.g.alpha) * b.k.kn * un);
    // beta = 0: S is infinite, whatever the load.
    const StepResult p = b.step(0.0, un, fast_dt, un, 1.0);
    EXPECT_EQ(p.growth, Growth::none);
    EXPECT_EQ(p.beta, 0.0);
    EXPECT_EQ(p.fn, b.k.kn * un);
}

TEST(TrentFracture, BreaksWhenTheStepReachesAlphaAndReleasesEverything) {
    const Bond b;
    const double beta = b.g.alpha - 0.5 * b.growth_per_step(fast_dt);
    const double un = 1.01 * b.initiation_opening(beta);
    const double us = 0.2 * un, theta = 0.1 * un / b.g.R;
    const StepResult r = b.step(beta, un, fast_dt, us, theta);
    ASSERT_EQ(r.growth, Growth::broken);
    EXPECT_EQ(r.fn, 0.0);
    EXPECT_EQ(r.fs, 0.0);
    EXPECT_EQ(r.moment, 0.0);
    EXPECT_EQ(r.energy, 0.0);
    EXPECT_EQ(r.beta, b.g.alpha);
    const double f = 1.0 - beta / b.g.alpha;
    const double stored = 0.5 * f * (b.k.kn * un * un + b.k.ks * us * us + b.k.kr * theta * theta);
    EXPECT_NEAR(r.released, stored, 1e-12 * stored);
    EXPECT_NEAR(r.surface, 4.0 * b.m.T * b.g.R * (b.g.alpha - beta), 1e-18);
    EXPECT_EQ(r.mode, BreakMode::tension);
    // Below the strength the same crack does not break.
    EXPECT_EQ(b.step(beta, 0.99 * b.initiation_opening(beta), fast_dt).growth, Growth::none);
}

// ---- loading histories ----------------------------------------------------------------------

struct RampRecord {
    double u = 0.0;
    StepResult r;
};

// Drives one bond through the openings `openings` (shear and rotation proportional to it).
std::vector<RampRecord> drive(const Bond& b, double beta, const std::vector<double>& openings,
                              double dt, double shear_per_opening = 0.0,
                              double rotation_per_opening = 0.0) {
    std::vector<RampRecord> history;
    history.reserve(openings.size());
    for (double u : openings) {
        const StepResult r =
            b.step(beta, u, dt, shear_per_opening * u, rotation_per_opening * u);
        history.push_back({u, r});
        beta = r.beta;
        if (r.growth == Growth::broken) break;
    }
    return history;
}

// 0, then from `start` geometrically by `ratio` per step up to `stop`.
std::vector<double> geometric_ramp(double start, double ratio, double stop) {
    std::vector<double> u{0.0};
    for (double x = start; x < stop; x *= ratio) u.push_back(x);
    return u;
}

TEST(TrentFracture, EnergyBalanceOverAnOpeningRampToBreakage) {
    // Nominal measure, linear law, growth 1e-2 per step, openings rising by 1e-4 per step.
    const Bond b;
    const double beta0 = 0.05;
    const double ui = b.initiation_opening(beta0);
    for (double shear : {0.0, 0.5}) {
        const double rotation = 0.2 / b.g.R;
        const auto history =
            drive(b, beta0, geometric_ramp(0.5 * ui, 1.0 + 1e-4, 1.0e3 * ui), fast_dt, shear,
                  shear > 0.0 ? rotation : 0.0);
        ASSERT_EQ(history.back().r.growth, Growth::broken);
        ASSERT_EQ(history[1].r.growth, Growth::none);  // the jump from 0 is elastic
        double trapezoid_work = 0.0, secant_work = 0.0, released = 0.0, surface = 0.0;
        for (std::size_t i = 1; i < history.size(); ++i) {
            const RampRecord& a = history[i - 1];
            const RampRecord& c = history[i];
            const double du = c.u - a.u;
            // Trapezoid in u of all three generalized forces.
            trapezoid_work += 0.5 * (a.r.fn + c.r.fn) * du +
                              0.5 * (a.r.fs + c.r.fs) * shear * du +
                              0.5 * (a.r.moment + c.r.moment) * (shear > 0.0 ? rotation : 0.0) * du;
            // The secant law's own path: the old stiffness up to the new opening, then the
            // drop at fixed opening (released). Exact up to round-off.
            if (a.u > 0.0)
                secant_work += 0.5 * (a.r.fn / a.u) * (c.u * c.u - a.u * a.u) +
                               0.5 * (a.r.fs / a.u) * shear * (c.u * c.u - a.u * a.u) +
                               (shear > 0.0 ? 0.5 * (a.r.moment / a.u) * rotation *
                                                  (c.u * c.u - a.u * a.u)
                                            : 0.0);
            else
                secant_work += 0.5 * (c.r.fn * c.u + c.r.fs * shear * c.u +
                                      c.r.moment * (shear > 0.0 ? rotation : 0.0) * c.u);
            EXPECT_GE(c.r.released, 0.0);
            released += c.r.released;
            surface += c.r.surface;
        }
        const double stored = history.back().r.energy;  // zero: broken
        EXPECT_EQ(stored, 0.0);
        EXPECT_NEAR(secant_work, stored + released, 1e-11 * released);
        // First-order in the step: observed 1.0e-4 relative for openings growing 1e-4 per step.
        EXPECT_NEAR(trapezoid_work, stored + released, 2.0e-4 * released);
        EXPECT_GT(std::abs(trapezoid_work - released), 1e-6 * released);  // and not exact
        EXPECT_NEAR(surface, 4.0 * b.m.T * b.g.R * (b.g.alpha - beta0), 1e-15);
    }
}

TEST(TrentFracture, NominalMeasureSlowRampRunsThenGrowsStably) {
    // Nominal measure, linear law: at fixed opening sigma/S ~ (1 - beta/alpha) sqrt(beta),
    // largest at beta = alpha/3. A crack started at beta0 = 0.1 alpha runs at d past alpha/3
    // to the conjugate length with the same ratio (0.647 alpha), then grows stably: the force
    // follows 2 alpha R S(beta R), and it breaks only when a full step reaches alpha.
    const Bond b;
    const double beta0 = 0.05;
    const double ui = b.initiation_opening(beta0);
    const double initiation_force = 2.0 * b.g.alpha * b.g.R * griffith_strength(b.m, beta0 * b.g.R);
    const auto history = drive(b, beta0, geometric_ramp(0.99 * ui, 1.0 + 1e-4, 1.0e3 * ui), fast_dt);
    ASSERT_EQ(history.back().r.growth, Growth::broken);
    double peak = 0.0, first_arrest = -1.0;
    int full_steps = 0;
    for (const RampRecord& h : history) {
        peak = std::max(peak, h.r.fn);
        if (h.r.growth == Growth::full) ++full_steps;
        if (h.r.growth == Growth::arrested) {
            if (first_arrest < 0.0) first_arrest = h.r.beta;
            const double follows = 2.0 * b.g.alpha * b.g.R * griffith_strength(b.m, h.r.beta * b.g.R);
            EXPECT_NEAR(h.r.fn, follows, 1e-12 * follows);
        }
    }
    EXPECT_NEAR(peak / initiation_force, 1.0, 1.5e-4);  // 5789 N/m
    EXPECT_EQ(full_steps, 27);                           // the unstable run, 0.05 -> 0.32
    EXPECT_NEAR(first_arrest / b.g.alpha, 0.647, 0.002);
    // Break: when beta reaches alpha - d dt/R = 0.49, i.e. (1 - 0.98) sqrt(0.49) u =
    // 0.9 sqrt(0.05) ui, u = 14.375 ui; the force there is still 2 alpha R S(0.49 R) = 1849 N/m,
    // a third of the peak.
    EXPECT_NEAR(history.back().u / ui, 14.375, 0.01);
    const RampRecord& last_intact = history[history.size() - 2];
    EXPECT_GE(last_intact.r.beta, b.g.alpha - b.growth_per_step(fast_dt) - 1e-12);
    EXPECT_NEAR(last_intact.r.fn, 1849.17, 0.05);
}

TEST(TrentFracture, ResidualLigamentMakesTheBreakingOpeningIndependentOfTheStep) {
    // With the literal rule the slow-ramp breaking opening scales with 1/dt (the test above:
    // 14.4 ui at growth 1e-2 per step). With a residual ligament of 1% of alpha the bond breaks
    // where the stable arrest length reaches 0.99 alpha: (1 - 0.99) sqrt(0.495) u =
    // 0.9 sqrt(0.05) ui, so u = 28.6 ui, for any step small enough to resolve the run.
    Bond b;
    b.m.residual_ligament = 0.01;
    const double beta0 = 0.05;
    const double ui = b.initiation_opening(beta0);
    const double expected = 0.9 * std::sqrt(0.05) / (0.01 * std::sqrt(0.495));
    for (double dt : {fast_dt, fine_dt}) {
        const auto history = drive(b, beta0, geometric_ramp(0.99 * ui, 1.0 + 1e-4, 1.0e3 * ui), dt);
        ASSERT_EQ(history.back().r.growth, Growth::broken);
        // the ramp's own resolution (1e-4 per step) bounds the agreement
        EXPECT_NEAR(history.back().u / ui, expected, 2e-4 * expected) << "dt = " << dt;
        EXPECT_LT(history[history.size() - 2].r.beta, 0.99 * b.g.alpha);
    }
}

TEST(TrentFracture, NominalMeasureAtFixedOpeningArrestsAtConjugateLength) {
    const Bond b;
    const double beta0 = 0.05;
    const double un = 1.001 * b.initiation_opening(beta0);
    // Expected arrest: (1 - x/alpha) sqrt(x) = (1 - beta0/alpha) sqrt(beta0) / 1.001, x > alpha/3.
    const double target = (1.0 - beta0 / b.g.alpha) * std::sqrt(beta0) / 1.001;
    double lo = b.g.alpha / 3.0, hi = b.g.alpha;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((1.0 - mid / b.g.alpha) * std::sqrt(mid) > target ? lo : hi) = mid;
    }
    double beta = beta0;
    Growth last = Growth::full;
    int steps = 0;
    while (last == Growth::full && steps < 1000) {
        const StepResult r = b.step(beta, un, fine_dt);
        beta = r.beta;
        last = r.growth;
        ++steps;
    }
    ASSERT_EQ(last, Growth::arrested);
    EXPECT_GT(beta, b.g.alpha / 3.0);
    EXPECT_NEAR(beta, lo, 1e-12);
    EXPECT_NEAR(beta / b.g.alpha, 0.6455, 1e-3);
    EXPECT_EQ(b.step(beta, un, fine_dt).growth, Growth::none);  // and it stays there
}

TEST(TrentFracture, LigamentMeasureRunsThroughAtFixedOpening) {
    const Bond b(BondStressMeasure::ligament);
    const double beta0 = 0.05;
    const double un = 1.001 * b.initiation_opening(beta0);
    EXPECT_EQ(b.step(beta0, 0.999 * b.initiation_opening(beta0), fine_dt).growth, Growth::none);
    double beta = beta0;
    int steps = 0;
    StepResult r;
    do {
        r = b.step(beta, un, fine_dt);
        if (r.growth != Growth::broken) {
            ASSERT_EQ(r.growth, Growth::full) << "at beta " << beta;
            EXPECT_NEAR(r.beta - beta, 1e-3, 1e-12);
        }
        const double stored_before = 0.5 * (1.0 - beta / b.g.alpha) * b.k.kn * un * un;
        if (r.growth == Growth::broken) {
            EXPECT_NEAR(r.released, stored_before, 1e-12 * stored_before);
        }
        beta = r.beta;
        ++steps;
    } while (r.growth != Growth::broken && steps < 2000);
    EXPECT_EQ(r.growth, Growth::broken);
    EXPECT_EQ(steps, 450);  // (alpha - beta0) / 1e-3, the crossing time alpha R / d
}

TEST(TrentFracture, KaiserEffectAfterSlowLoadingWithNominalMeasure) {
    const Bond b;
    const double beta0 = 0.05;
    const double ui = b.initiation_opening(beta0);
    // Load slowly into stable growth (beta > alpha/3) up to 3 ui.
    std::vector<double> loading = geometric_ramp(0.99 * ui, 1.0 + 1e-4, 3.0 * ui);
    auto history = drive(b, beta0, loading, fast_dt);
    ASSERT_EQ(history.back().r.growth, Growth::arrested);
    const double peak_u = history.back().u;
    const double beta = history.back().r.beta;
    EXPECT_GT(beta, b.g.alpha / 3.0);
    EXPECT_LT(beta, b.g.alpha);
    const double damaged = (1.0 - beta / b.g.alpha) * b.k.kn;
    // Unload to zero and on into compression, reload past the previous peak.
    std::vector<double> cycle;
    for (int i = 1; i <= 200; ++i) cycle.push_back(peak_u * (1.0 - i / 100.0));  // to -peak
    for (int i = 1; i <= 200; ++i) cycle.push_back(-peak_u + peak_u * i / 100.0);  // back to peak
    cycle.back() = peak_u * (1.0 - 1e-9);
    for (double u : cycle) {
        const StepResult r = b.step(beta, u, fast_dt);
        ASSERT_EQ(r.growth, Growth::none) << "u/peak " << u / peak_u;
        EXPECT_EQ(r.beta, beta);
        if (u > 0.0) {
            EXPECT_NEAR(r.fn / u, damaged, 1e-12 * damaged);  // secant to the origin
        } else if (u < 0.0) {
            EXPECT_NEAR(r.fn / u, b.k.kn, 1e-12 * b.k.kn);  // crack closed
        } else {
            EXPECT_EQ(r.fn, 0.0);
        }
    }
    // Growth resumes just past the previous peak.
    const StepResult past = b.step(beta, peak_u * (1.0 + 1e-4), fast_dt);
    EXPECT_EQ(past.growth, Growth::arrested);
    EXPECT_GT(past.beta, beta);
}

TEST(TrentFracture, LigamentMeasureRestartsBelowThePreviousPeak) {
    // Partial crack by unloading while it runs (paper Fig. 6): the crack kept growing at the
    // peak, so on reloading it restarts where 2 alpha R S(beta R) / kn0 is reached, well
    // below the previous peak opening: no Kaiser effect with this measure.
    const Bond b(BondStressMeasure::ligament);
    const double beta0 = 0.05;
    const double peak_u = 1.02 * b.initiation_opening(beta0);
    double beta = beta0;
    for (int i = 0; i < 50; ++i) beta = b.step(beta, peak_u, fine_dt).beta;
    EXPECT_NEAR(beta, 0.1, 1e-12);
    EXPECT_EQ(b.step(beta, 0.0, fine_dt).growth, Growth::none);  // unloaded: the crack stops
    const double restart_expected =
        2.0 * b.g.alpha * b.g.R * griffith_strength(b.m, beta * b.g.R) / b.k.kn;
    double u = 0.0, restart = -1.0;
    for (int i = 1; i <= 2000 && restart < 0.0; ++i) {
        u = peak_u * i / 1000.0;
        if (b.step(beta, u, fine_dt).growth != Growth::none) restart = u;
    }
    ASSERT_GT(restart, 0.0);
    EXPECT_NEAR(restart, restart_expected, peak_u / 1000.0);
    EXPECT_LT(restart, 0.75 * peak_u);  // 0.707 / 1.02 of the peak
}

TEST(TrentFracture, PeakForceRisesWithLoadingRate) {
    // Ramps un = v t, lambda = v / d; start just below initiation (the elastic part is
    // rate-independent) and run until the crack passes 0.9 alpha or the bond breaks.
    for (BondStressMeasure measure : {BondStressMeasure::nominal, BondStressMeasure::ligament}) {
        const Bond b(measure);
        const double beta0 = 0.05;
        const double ui = b.initiation_opening(beta0);
        const double initiation_force = (1.0 - beta0 / b.g.alpha) * b.k.kn * ui;
        std::vector<double> peaks;
        for (double lambda : {1e-3, 1e-2, 3e-2, 1e-1}) {
            const double v = lambda * b.m.crack_speed;
            double beta = beta0, u = 0.9 * ui, peak = 0.0;
            for (int n = 0; n < 100000; ++n) {
                u += v * fine_dt;
                const StepResult r = b.step(beta, u, fine_dt);
                peak = std::max(peak, r.fn);
                beta = r.beta;
                if (r.growth == Growth::broken || beta > 0.9 * b.g.alpha) break;
            }
            peaks.push_back(peak / initiation_force);
        }
        // Slow: the quasi-static strength (less one step's load increment). Fast: far above.
        EXPECT_NEAR(peaks[0], 1.0, 2e-3);
        for (std::size_t i = 1; i < peaks.size(); ++i) EXPECT_GT(peaks[i], 1.2 * peaks[i - 1]);
        EXPECT_GT(peaks.back(), 10.0);
    }
}

}  // namespace
