// The time integration of one disk's degrees of freedom (docs/model.md §2: central
// differences, the velocity first and the position with the new velocity) and Cundall's local
// non-viscous damping (§3), written once for any lane type (src/core/lanes.hpp): the reference
// loop (ReferencePath::integrate) and the fast path's scalar loop call it with double, one
// component at a time; its AVX-512 kernel (integrate4_avx512) with the x and y components of
// 4 disks in one Lanes8 and their spins in the low half of another. The operation order is part of the law:
// the velocity takes f (dt / m) with dt / m formed first, the spin M dt / I from the left.
#pragma once

#include "dembond/vec2.hpp"
#include "core/lanes.hpp"

namespace dembond {

/// Cundall's local damping force on one degree of freedom: -alpha |f| sign(v), which opposes
/// the motion whatever the force (alpha: controls.local_damping).
template <class L>
inline L local_damping(double alpha, L force, L velocity) {
    return L(-alpha) * lanes::abs(force) * lanes::sign(velocity);
}

/// A velocity component after the step under force f, inverse mass im: v + f (dt im).
template <class L>
inline L velocity_step(L v, L force, L dt, L inv_mass) {
    return v + force * (dt * inv_mass);
}

/// The spin after the step under moment m, inverse moment of inertia ii: w + m dt ii.
template <class L>
inline L spin_step(L w, L moment, L dt, L inv_inertia) {
    return w + moment * dt * inv_inertia;
}

/// The power of a damping force fd on a velocity component going from v0 to v1 in the step,
/// at the mid-step velocity (trapezoid in time): fd (v0 + v1) / 2; and of a damping moment md.
template <class L>
inline L damping_power(L fd, L v0, L v1) {
    return fd * ((v0 + v1) * L(0.5));
}
template <class L>
inline L damping_spin_power(L md, L w0, L w1) {
    return md * L(0.5) * (w0 + w1);
}

/// The work of the local damping on one disk in the step (positive: taken from the disk's
/// motion; the damping work's sum subtracts it): the powers of its x and y components and its
/// spin, times dt.
template <class L>
inline L damping_work(L power_x, L power_y, L power_spin, L dt) {
    return (power_x + power_y + power_spin) * dt;
}

/// One disk's velocity after the step (the scalar loops' form).
inline Vec2 velocity_step(Vec2 v, Vec2 force, double dt, double inv_mass) {
    return {velocity_step(v.x, force.x, dt, inv_mass), velocity_step(v.y, force.y, dt, inv_mass)};
}

}  // namespace dembond
