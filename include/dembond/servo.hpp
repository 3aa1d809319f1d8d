// One stress servo loop: the strain rate of a cell component, or the velocity of a wall,
// that drives a measured stress (or force) to its target. Used by the periodic cell's
// stress and pressure controls and by servo-controlled walls (Simulation::apply_controls).
//
// The plant is taken as dm/dt = k u: the measured quantity m answers the output u with the
// stiffness k of the present contacts and bonds (the affine estimate, recomputed every step,
// so it follows damage and lost contacts). The law is proportional-integral,
//
//     u = g (b r - m + I / Ti),   I = integral of (r - m) dt,   g = 1 / (k N dt),
//
// with r the target and N = relax_steps: the proportional part alone (b = 1, no integral)
// closes a gap in about N steps, as the earlier proportional servo did, but leaves a steady
// offset whenever something else keeps loading m (the axial strain of a biaxial test, bonds
// breaking in shear); the integral removes it. Ti = integral_steps dt; 4 N makes the loop's
// poles critically damped on the affine plant (s^2 + s/(N dt) + 1/(N dt Ti) = 0 has a double
// root for Ti = 4 N dt), and it stays stable, a little under-damped, when the real stiffness
// is a few times lower (non-affine relaxation). With the integral the proportional part acts
// on b r - m with b = 1/2 (set-point weighting): with b = 1 the loop's zero would make a step
// of the target (a new stage) overshoot by 14 %, with b = 1/2 it does not overshoot and
// settles to 1 % in about 9 N steps; against disturbances, with r constant, b changes nothing.
// A loop starts (a new stage) with the integral of one that was holding the present value,
// so that a stage that keeps its target starts without a bump. Anti-windup: while u sits at the cap, the integral only moves in the direction that leaves
// the cap, so a long saturation (a collapse) does not leave a stored overshoot behind.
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
    /// The output for a target and a measured value, the plant's stiffness `k` (dm/dt = k u)
    /// and the time step.
    double update(double target, double measured, double k, double dt, const ServoTuning& t) {
        const double error = target - measured;
        double g = t.gain;
        if (!(g > 0.0)) g = k > 0.0 ? 1.0 / (k * t.relax_steps * dt) : 1e300;
        const double integral_time = t.integral_steps * dt;
        const double weight = integral_time > 0.0 ? 0.5 : 1.0;  // b, set-point weighting
        // bumpless start (a new stage): the integral a loop holding the present value would carry
        if (steps_ == 0) integral_ = (1.0 - weight) * measured * integral_time;
        double u = g * (error - (1.0 - weight) * target);
        if (integral_time > 0.0) u += g * integral_ / integral_time;
        ++steps_;
        // settled: the measured value has reached its target once (the gap changed sign, or
        // closed to 1 % of the target)
        if (!settled_ && steps_ > 1 &&
            (std::abs(error) <= 0.01 * std::abs(target) || (error > 0.0) != (first_error_ > 0.0)))
            settled_ = true;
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
