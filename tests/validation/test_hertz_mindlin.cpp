// The Hertz-Mindlin contact (docs/model.md §4b) against the closed forms of Hertz impact.
//
// Two equal elastic disks meet head-on at relative speed v. During contact the overlap u obeys
// m* u'' = -K u^{3/2}, K = (4/3) E* sqrt(R*), which conserves energy; the contact lasts
//     t_c = 2 (5 m* / (4 K))^{2/5} v^{-1/5} I,   I = int_0^1 (1 - x^{5/2})^{-1/2} dx
//         = 2.868 (m*^2 / (R* E*^2 v))^{1/5}                                  (Johnson 1985, §11.4)
// and the disks part with their approach speed (restitution 1). The law is per metre of
// thickness, so m* is per metre too. The time step is t_c / 4000: the leapfrog's error in
// where the contact starts and ends (a step or so) is well inside the 0.2 % tolerance.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/hertz_mindlin.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::make_world;

constexpr double kR = 5e-3, kE = 7e10, kNu = 0.3;

World hertz_world(double zeta = 0.0) {
    World w = make_world(Cell{}, 1e8, 5e7, 0.5, zeta);
    w.disk_material.contact_model = ContactModel::hertz_mindlin;
    w.disk_material.E = kE;
    w.disk_material.nu = kNu;
    w.disk_material.shear_damping_ratio = zeta;
    return w;
}

double hertz_contact_time(double m_eff, double R_eff, double E_star, double v) {
    const double I = std::tgamma(0.4) * std::tgamma(0.5) / (2.5 * std::tgamma(0.9));  // (2/5) B(2/5, 1/2)
    const double K = 4.0 / 3.0 * E_star * std::sqrt(R_eff);
    return 2.0 * std::pow(5.0 * m_eff / (4.0 * K), 0.4) * std::pow(v, -0.2) * I;
}

struct Impact {
    double contact_time = 0.0, expected_time = 0.0;
    double speed_before = 0.0, speed_after = 0.0;
    double peak_overlap = 0.0;
};

/// dt: the time step (0: t_c / 4000, so the contact should last 4000 steps).
Impact head_on(double v, double zeta = 0.0, double dt = 0.0) {
    World w = hertz_world(zeta);
    add_disk(w, {0.0, 0.0}, kR, {0.5 * v, 0.0});
    add_disk(w, {2.0 * kR + 1e-9, 0.0}, kR, {-0.5 * v, 0.0});
    const double m = w.disks.mass(0);
    const HertzMindlinLaw law = hertz_mindlin_law(w.disk_material);
    Impact out;
    out.expected_time = hertz_contact_time(0.5 * m, 0.5 * kR, law.E_star, v);
    w.dt = dt > 0.0 ? dt : out.expected_time / 4000.0;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    EXPECT_LT(sim.world().dt, sim.stable_time_step(0.2)) << "the test's step must be stable by the engine's bound";
    const auto& d = sim.world().disks;
    out.speed_before = d.velocity[0].x - d.velocity[1].x;
    int steps = 0;
    bool touched = false;
    for (int s = 0; s < 100000; ++s) {
        sim.step();
        if (sim.touching_pairs() > 0) {
            touched = true;
            ++steps;
            out.peak_overlap = std::max(out.peak_overlap, 2.0 * kR - norm(d.position[1] - d.position[0]));
        } else if (touched) {
            break;
        }
    }
    EXPECT_TRUE(touched);
    EXPECT_EQ(sim.touching_pairs(), 0u) << "the disks should have separated";
    out.contact_time = steps * sim.world().dt;
    out.speed_after = d.velocity[1].x - d.velocity[0].x;
    return out;
}

TEST(HertzMindlin, ContactTimeOfAHeadOnImpactIsHertzs) {
    for (double v : {0.1, 1.0, 3.0}) {
        const Impact c = head_on(v);
        EXPECT_NEAR(c.contact_time / c.expected_time, 1.0, 2e-3) << "v = " << v;
        EXPECT_NEAR(c.speed_after / c.speed_before, 1.0, 1e-4) << "restitution without damping, v = " << v;
        EXPECT_LT(c.peak_overlap, kHertzOverlapBound * 0.5 * kR) << "within the time step's bound";
    }
    // the closed form's constant
    const double m = 1.0, R = 1.0, E = 1.0, v = 1.0;
    EXPECT_NEAR(hertz_contact_time(m, R, E, v) / std::pow(m * m / (R * E * E * v), 0.2), 2.868, 1e-3);
    // t_c ~ v^(-1/5), with one time step for both speeds
    const double dt = head_on(3.2).expected_time / 4000.0;
    EXPECT_NEAR(head_on(0.1, 0.0, dt).contact_time / head_on(3.2, 0.0, dt).contact_time, 2.0, 2e-3);
}

TEST(HertzMindlin, DampingMakesTheRestitutionIndependentOfTheSpeed) {
    // Tsuji's dashpot c = 2 zeta sqrt(m* kn(u)): e depends on zeta only
    const double e1 = head_on(0.1, 0.2).speed_after / 0.1, e2 = head_on(3.0, 0.2).speed_after / 3.0;
    EXPECT_LT(e1, 0.9);
    EXPECT_GT(e1, 0.3);
    EXPECT_NEAR(e1, e2, 2e-3);
}

TEST(HertzMindlin, TangentialStiffnessIsMindlinsAndTheCoulombLimitHolds) {
    const HertzMindlinLaw law = hertz_mindlin_law(hertz_world().disk_material);
    const double R = 0.5 * kR, u = 1e-6, dt = 1e-7, vt = 1e-3;
    double history = 0.0, dissipated = 0.0, friction = 0.0;
    const ContactForce f =
        evaluate_hertz_mindlin<true>(law, u, R, 1.0, 0.0, vt, 0.0, 0.0, dt, history, dissipated, friction);
    EXPECT_NEAR(f.normal, 4.0 / 3.0 * law.E_star * std::sqrt(R) * std::pow(u, 1.5), 1e-12 * f.normal);
    EXPECT_NEAR(-history / (vt * dt), 8.0 * law.G_star * std::sqrt(R * u), 1e-9 * law.G_star);
    EXPECT_DOUBLE_EQ(law.G_star, kE / (2.0 * (1.0 + kNu)) / (2.0 * (2.0 - kNu)));
    EXPECT_DOUBLE_EQ(law.E_star, kE / (2.0 * (1.0 - kNu * kNu)));
    // a large slip: the force sits at mu Fn, the excess is friction work
    double h2 = 0.0;
    const ContactForce g =
        evaluate_hertz_mindlin<true>(law, u, R, 1.0, 0.0, 1e3, 0.0, 0.0, dt, h2, dissipated, friction);
    EXPECT_DOUBLE_EQ(std::abs(g.shear), 0.5 * g.normal);
    EXPECT_GT(friction, 0.0);
}

}  // namespace
}  // namespace dembond
