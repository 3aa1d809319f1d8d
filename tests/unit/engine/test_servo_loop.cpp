// The servo law (include/dembond/servo.hpp) on the plant it is designed for, dm/dt = k u + d:
// the proportional part alone leaves the offset d N dt under a steady disturbance d (the
// reason for the integral), the integral removes it, the step response of the default tuning
// (Ti = 4 N dt, critically damped, set-point weight 1/2) does not overshoot, and after a long saturation at the cap
// the anti-windup leaves no stored overshoot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dembond/servo.hpp"

namespace dembond {
namespace {

struct Plant {
    double k = 1e9;   // Pa per unit strain
    double d = 0.0;   // Pa/s: something else loading the controlled stress
    double m = 0.0;
};

/// Runs `steps` steps towards `target`; returns the largest m seen after `from`.
double drive(Plant& p, ServoLoop& loop, const ServoTuning& t, double target, int steps, double dt, int from = 0) {
    double peak = -INFINITY;
    for (int s = 0; s < steps; ++s) {
        const double u = loop.update(target, p.m, p.k, dt, t);
        p.m += dt * (p.k * u + p.d);
        if (s >= from) peak = std::max(peak, p.m);
    }
    return peak;
}

TEST(ServoLoop, ProportionalAloneLeavesTheOffsetDNdtAndTheIntegralRemovesIt) {
    const double dt = 1e-6, N = 200.0, d = -1e8;  // a disturbance of -100 MPa/s
    Plant p{1e9, d};
    ServoLoop proportional;
    drive(p, proportional, {0.0, N, 0.0, 0.0}, 1e6, 20000, dt);
    // steady state: k g e + d = 0 with g = 1/(k N dt): e = -d N dt
    EXPECT_NEAR(1e6 - p.m, -d * N * dt, 1e-3 * -d * N * dt);
    Plant q{1e9, d};
    ServoLoop pi;
    drive(q, pi, {0.0, N, 4.0 * N, 0.0}, 1e6, 20000, dt);
    EXPECT_LT(std::abs(1e6 - q.m), 1e-6 * 1e6);
}

TEST(ServoLoop, DefaultTuningIsCriticallyDampedOnItsPlant) {
    const double dt = 1e-6, N = 200.0;
    Plant p;
    ServoLoop loop;
    const double peak = drive(p, loop, {0.0, N, 4.0 * N, 0.0}, 1e6, 20 * 200, dt);
    EXPECT_LT(peak, 1e6 * (1.0 + 1e-3));               // no overshoot beyond the discretisation
    EXPECT_NEAR(p.m, 1e6, 1e-4 * 1e6);                  // settled after 20 N steps
    EXPECT_EQ(loop.capped_steps(), 0);
}

TEST(ServoLoop, AntiWindupLeavesNoOvershootAfterALongSaturation) {
    const double dt = 1e-6, N = 200.0;
    const ServoTuning capped{0.0, N, 4.0 * N, 0.05};  // the cap makes the approach take ~20000 steps
    Plant p;
    ServoLoop loop;
    const double peak = drive(p, loop, capped, 1e6, 40000, dt);
    EXPECT_GT(loop.capped_steps(), 15000);
    EXPECT_EQ(loop.capped_after_settle(), 0) << "the approach at the cap is not a lost hold";
    EXPECT_LT(peak, 1e6 * 1.01) << "an integral wound up over the saturation would overshoot by far more";
    EXPECT_NEAR(p.m, 1e6, 1e-3 * 1e6);
    // once settled, a collapse that the cap cannot follow is counted as a lost hold
    p.d = -1e9;
    drive(p, loop, capped, 1e6, 2000, dt);
    EXPECT_GT(loop.capped_after_settle(), 0);
}

}  // namespace
}  // namespace dembond
