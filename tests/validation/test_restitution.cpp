// Two-disk collisions against the analytic linear spring-dashpot (docs/model.md §3-§4).
//
// A linear normal spring kn with a dashpot c = 2 zeta sqrt(m* kn) (m* = m1 m2 / (m1 + m2))
// is a damped oscillator during contact; the contact ends when the overlap returns to zero
// (the engine does not clip a tensile dashpot force), after half a damped period, with
// the coefficient of restitution
//     e = exp(-zeta pi / sqrt(1 - zeta^2)).
// The time step is small against the contact time (pi / omega ~ 20 us, dt = 10 ns: about
// 2000 steps per contact), so the discretisation error of the leapfrog (O(omega dt) ~ 1e-3
// in where the contact starts and ends) is well inside the 1 % tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::make_world;

constexpr double kR = 1e-3, kKn = 1e8, kDt = 1e-8;

double analytic_restitution(double zeta) { return std::exp(-zeta * testing::kPi / std::sqrt(1.0 - zeta * zeta)); }

struct Collision {
    Vec2 v_rel_before, v_rel_after;    // centre velocities, j relative to i
    double vn_touch = 0.0;             // approach speed along the normal at first touch
    double vt_contact_before = 0.0;    // tangential slip at the contact point, j relative to i
    double vt_contact_after = 0.0;
    double impulse_n = 0.0, impulse_t = 0.0;  // on j, summed in the rotating contact frame
    double ke_before = 0.0, ke_after = 0.0;
    std::vector<double> fn, fs;        // force on j along n and t at each contact step
    double friction_work = 0.0;
    int contact_steps = 0;
};

double contact_slip(const World& w) {
    const auto& d = w.disks;
    const Vec2 b = d.position[1] - d.position[0];
    const Vec2 n = b / norm(b), t = perp(n);
    return dot(d.velocity[1] - d.velocity[0], t) - (d.omega[0] * d.radius[0] + d.omega[1] * d.radius[1]);
}

/// Disk i at rest at the origin, disk j approaching along -x with speed vn and sliding
/// along +y with speed vt, the two 1 nm apart (so that the line of centres has not yet
/// turned when they touch).
Collision collide(double zeta, double vn, double vt, double ks, double friction) {
    World w = make_world(Cell{}, kKn, ks, friction, zeta);
    add_disk(w, {0.0, 0.0}, kR);
    add_disk(w, {2.0 * kR + 1e-9, 0.0}, kR, {-vn, vt});
    w.dt = kDt;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    World& world = sim.world();
    const auto& d = world.disks;
    Collision c;
    c.v_rel_before = d.velocity[1] - d.velocity[0];
    c.vt_contact_before = contact_slip(world);
    c.ke_before = kinetic_energy(world);
    bool touched = false;
    for (int s = 0; s < 200000; ++s) {
        sim.step();
        if (sim.touching_pairs() > 0) {
            const Vec2 b = d.position[1] - d.position[0];
            const Vec2 n = b / norm(b), t = perp(n);
            if (!touched) c.vn_touch = -dot(c.v_rel_before, n);  // free flight until now: vrel unchanged
            touched = true;
            ++c.contact_steps;
            const double fn = dot(d.force[1], n), fs = dot(d.force[1], t);
            c.impulse_n += fn * kDt;
            c.impulse_t += fs * kDt;
            c.fn.push_back(fn);
            c.fs.push_back(fs);
        } else if (touched) {
            break;
        }
    }
    EXPECT_TRUE(touched);
    EXPECT_EQ(sim.touching_pairs(), 0u) << "the disks should have separated";
    c.v_rel_after = d.velocity[1] - d.velocity[0];
    c.vt_contact_after = contact_slip(world);
    c.ke_after = kinetic_energy(world);
    c.friction_work = world.friction_work;
    return c;
}

/// max |Fs| / Fn over the contact steps where Fn is above `fraction` of its peak.
double max_shear_ratio(const Collision& c, double fraction) {
    double peak = 0.0, ratio = 0.0;
    for (double f : c.fn) peak = std::max(peak, f);
    for (std::size_t k = 0; k < c.fn.size(); ++k)
        if (c.fn[k] > fraction * peak) ratio = std::max(ratio, std::abs(c.fs[k]) / c.fn[k]);
    return ratio;
}

TEST(Restitution, HeadOnMatchesLinearSpringDashpot) {
    for (double zeta : {0.0, 0.1, 0.3}) {
        const Collision c = collide(zeta, 0.2, 0.0, 0.5 * kKn, 0.5);
        const double e = -c.v_rel_after.x / c.v_rel_before.x;
        const double expected = analytic_restitution(zeta);
        std::printf("[ measured ] head-on zeta %.1f: e = %.6f, analytic %.6f, rel. error %.2e, %d contact steps\n",
                    zeta, e, expected, e / expected - 1.0, c.contact_steps);
        EXPECT_NEAR(e, expected, 0.01 * expected) << "zeta " << zeta;
        // head-on: no tangential motion at all
        EXPECT_DOUBLE_EQ(c.v_rel_after.y, 0.0);
        // contact duration: half a damped period pi / (omega sqrt(1 - zeta^2)), omega^2 = kn / m*
        const double meff = 0.5 * testing::disk_mass(2650.0, kR);
        const double duration = testing::kPi / (std::sqrt(kKn / meff) * std::sqrt(1.0 - zeta * zeta));
        EXPECT_NEAR(c.contact_steps * kDt, duration, 0.01 * duration) << "zeta " << zeta;
    }
}

TEST(Restitution, ObliqueNormalRestitution) {
    // With a tangential component and sliding friction, the normal restitution is that of
    // the normal spring-dashpot alone, measured through the normal impulse J = m* (1 + e) vn
    // summed in the rotating contact frame. The line of centres turns while the disks slide
    // past each other, which adds a centripetal vt^2 / d to the normal acceleration: a
    // relative error of about vt^2 t_c / (2 d vn) in J (2.5 % at vn = 0.2, vt = 1 m/s,
    // t_c = 20 us, d = 2 mm). At vn = 4 mm/s, vt = 2 cm/s it is 0.05 %, inside the tolerance.
    // vn is the approach speed along the normal at first touch.
    const double vn = 0.004, vt = 0.02;
    const double meff = 0.5 * testing::disk_mass(2650.0, kR);
    for (double zeta : {0.0, 0.1, 0.3}) {
        const Collision c = collide(zeta, vn, vt, 0.5 * kKn, 0.3);
        const double e = c.impulse_n / (meff * c.vn_touch) - 1.0;
        const double expected = analytic_restitution(zeta);
        std::printf("[ measured ] oblique zeta %.1f: e_n = %.6f, analytic %.6f, rel. error %.2e\n", zeta, e, expected,
                    e / expected - 1.0);
        EXPECT_NEAR(e, expected, 0.01 * expected) << "zeta " << zeta;
        EXPECT_GT(c.friction_work, 0.0) << "the contact should slide";
    }
}

TEST(Restitution, ObliqueSlidingImpulseIsMuTimesNormalImpulse) {
    // Large slip (vt = 5 vn) with mu = 0.3 and no damping: the contact slides from first
    // touch to separation, so the tangential impulse is mu times the normal impulse and
    // opposes the slip. The normal impulse is m* (1 + e) vn = 2 m* vn with e = 1 (low
    // speeds: see ObliqueNormalRestitution for the centripetal error).
    const double mu = 0.3, vn = 0.004, vt = 0.02;
    const Collision c = collide(0.0, vn, vt, 0.5 * kKn, mu);
    const double meff = 0.5 * testing::disk_mass(2650.0, kR);
    std::printf("[ measured ] sliding: Jt/Jn = %.6f (mu %.2f), Jn/(2 m* vn) = %.6f\n", -c.impulse_t / c.impulse_n, mu,
                c.impulse_n / (2.0 * meff * vn));
    EXPECT_NEAR(c.impulse_n, 2.0 * meff * vn, 0.01 * 2.0 * meff * vn);
    // sliding at every step means |Fs| = mu Fn at every step: the ratio of the sums is mu
    // up to the steps where the spring is still building (the first few of ~2000)
    EXPECT_NEAR(-c.impulse_t, mu * c.impulse_n, 0.005 * mu * c.impulse_n);
    EXPECT_LE(max_shear_ratio(c, 0.0), mu * (1.0 + 1e-12));
    // the momentum of j changed by the impulse (along the initial axes, to the turning of
    // the normal: 2 %), and the slip at the contact slowed down but did not reverse
    const double m = testing::disk_mass(2650.0, kR);
    EXPECT_NEAR(0.5 * m * (c.v_rel_after.y - c.v_rel_before.y), c.impulse_t, 0.02 * std::abs(c.impulse_t));
    EXPECT_GT(c.vt_contact_after, 0.0);
    EXPECT_LT(c.vt_contact_after, c.vt_contact_before);
    EXPECT_GT(c.friction_work, 0.0);
}

TEST(Restitution, ObliqueStickingReversesTheSlip) {
    // ks = kn / 3 makes the tangential oscillator (effective mass 1/(2/m + 2 a^2/I) = m/6
    // for equal disks with I = m R^2 / 2) as fast as the normal one (effective mass m/2):
    // omega_t^2 = 6 ks / m = 2 kn / m = omega_n^2. If the contact sticks, the shear spring
    // makes exactly half an oscillation while the disks touch, so the slip at the contact
    // point comes out reversed (tangential restitution -1) and no energy is lost.
    // It sticks when |Fs| / Fn = (ks / kn)(vt / vn) = 1/3 stays below mu = 0.5.
    const double vn = 0.2, vt = 0.2;
    const Collision c = collide(0.0, vn, vt, kKn / 3.0, 0.5);
    // The contact begins between two steps, so its first step sees a fraction of a step's
    // overlap against a whole step's shear increment: the shear spring leads the normal one
    // by up to omega dt = 1.5e-3 rad of phase, which may make the first and last steps slide
    // (a loss of order (ks vt dt)^2 / ks, far below 1e-5 of the kinetic energy) and inflates
    // |Fs| / Fn by omega dt / phase near the ends. Where Fn is above half its peak (phase
    // > 0.5 rad) that is < 0.3 %, and the ratio is the analytic 1/3 to 1 %.
    const double ratio = max_shear_ratio(c, 0.5);
    std::printf("[ measured ] sticking: slip after / before = %.6f, max |Fs|/Fn = %.4f, KE after/before = %.8f, "
                "friction work / KE = %.2e\n",
                c.vt_contact_after / c.vt_contact_before, ratio, c.ke_after / c.ke_before, c.friction_work / c.ke_before);
    EXPECT_LT(c.friction_work, 1e-5 * c.ke_before);
    EXPECT_NEAR(ratio, 1.0 / 3.0, 0.01 / 3.0);
    EXPECT_NEAR(c.vt_contact_after, -c.vt_contact_before, 0.01 * vt);
    EXPECT_NEAR(c.ke_after, c.ke_before, 1e-3 * c.ke_before);
    // normal restitution unaffected
    EXPECT_NEAR(-c.v_rel_after.x / c.v_rel_before.x, 1.0, 0.01);
}

}  // namespace
}  // namespace dembond
