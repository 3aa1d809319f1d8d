// One stress servo loop: the strain rate of a cell component, or the velocity of a wall,
// that drives a measured stress (or force) to its target. Used by the periodic cell's
// stress and pressure controls and by servo-controlled walls (Simulation::apply_controls).
//
// The plant is taken as dm/dt = k u: the measured quantity m answers the output u with the
// stiffness k of the present contacts and bonds (the affine estimate, recomputed every step,
// so it follows damage and lost contacts). The law is proportional-integral,
//
//     u = g (e + I / Ti),   e = target - m,   I = integral of e dt,   g = 1 / (k N dt),
//
// with N = relax_steps: the proportional part alone closes a gap in about N steps, as the
// earlier proportional servo did, but leaves a steady offset whenever something else keeps
// loading m (the axial strain of a biaxial test, bonds breaking in shear); the integral
// removes it. Ti = integral_steps dt; 4 N makes the loop critically damped on the affine
// plant (s^2 + s/(N dt) + 1/(N dt Ti) = 0 has a double root for Ti = 4 N dt), and stays
// stable, a little under-damped, when the real stiffness is a few times lower (non-affine
// relaxation). Anti-windup: while u sits at the cap, the integral only moves in the
// direction that leaves the cap, so a long saturation (a collapse) does not leave a stored
// overshoot behind.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace dembond {

struct ServoTuning {
    double gain = 0.0;            ///< explicit proportional gain (units of u per unit of m); 0: 1 / (k N dt)
    double relax_steps = 2000.0;  ///< N
    double integral_steps = 0.0;  ///< Ti in steps; 0: proportional only
    double cap = 0.0;             ///< |u| at most this (0: no cap)
};

class ServoLoop {
public:
    /// The output for a gap `error` = target - measured, the plant's stiffness `k` (dm/dt = k u)
    /// and the time step.
    double update(double error, double k, double dt, const ServoTuning& t) {
        double g = t.gain;
        if (!(g > 0.0)) g = k > 0.0 ? 1.0 / (k * t.relax_steps * dt) : 1e300;
        const double integral_time = t.integral_steps * dt;
        double u = g * error;
        if (integral_time > 0.0) u += g * integral_ / integral_time;
        ++steps_;
        // settled: the measured value has reached its target once (the gap changed sign)
        if (!settled_ && steps_ > 1 && (error == 0.0 || (error > 0.0) != (first_error_ > 0.0))) settled_ = true;
        if (steps_ == 1) first_error_ = error;
        bool capped = false;
        if (t.cap > 0.0 && std::abs(u) > t.cap) {
            u = std::copysign(t.cap, u);
            capped = true;
            ++capped_steps_;
            if (settled_) ++capped_after_settle_;
        } else if (!std::isfinite(u)) {
            u = 0.0;  // no stiffness and no cap: nothing sensible to do (the reader requires a cap)
        }
        // anti-windup: integrate unless the output is at the cap and the gap pushes it further
        if (integral_time > 0.0 && !(capped && (error > 0.0) == (u > 0.0))) integral_ += error * dt;
        return u;
    }

    void reset() { *this = ServoLoop{}; }
    /// The loop's memory, for a checkpoint (include/dembond/checkpoint.hpp).
    template <class Out>
    void save(Out& out) const {
        out.put(integral_), out.put(first_error_), out.put(settled_), out.put(steps_), out.put(capped_steps_),
            out.put(capped_after_settle_);
    }
    template <class In>
    void load(In& in) {
        in.get(integral_), in.get(first_error_), in.get(settled_), in.get(steps_), in.get(capped_steps_),
            in.get(capped_after_settle_);
    }
    std::int64_t steps() const { return steps_; }
    std::int64_t capped_steps() const { return capped_steps_; }
    /// Steps at the cap after the target was first reached: a servo that lost its hold (the
    /// approach to a distant target at the cap is expected, and not counted here).
    std::int64_t capped_after_settle() const { return capped_after_settle_; }

private:
    double integral_ = 0.0;
    double first_error_ = 0.0;
    bool settled_ = false;
    std::int64_t steps_ = 0;
    std::int64_t capped_steps_ = 0;
    std::int64_t capped_after_settle_ = 0;
};

}  // namespace dembond
