// The linear contact law (docs/model.md §4; Cundall & Strack 1979): a normal spring and
// dashpot, and a shear spring carried incrementally with Coulomb friction. A pure function
// of the contact's geometry and rates plus its shear history; the loops in
// src/engine/reference_path.cpp and fast_path.cpp own the iteration and the kinematics.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace dembond {

struct LinearContactLaw {
    double kn = 0.0;        ///< N/m^2
    double ks = 0.0;        ///< N/m^2
    double friction = 0.0;  ///< Coulomb mu
};

struct ContactForce {
    double normal = 0.0;  ///< repulsive normal force on the second body along n, N/m
    double shear = 0.0;   ///< shear force on the second body along t = perp(n), N/m
};

/// c ? a : b without a branch (the outcome of a contact's tests is data, not predictable).
inline double branchless_select(bool c, double a, double b) {
    const std::uint64_t mask = 0 - static_cast<std::uint64_t>(c);
    return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) | (std::bit_cast<std::uint64_t>(b) & ~mask));
}

/// One evaluation of the contact law: the one definition that the reference loops, the walls
/// and the fast path's scalar loop call (the AVX-512 kernel, kernels_avx512.hpp, is its
/// lane-wise copy, checked bit for bit by tests/regression/test_determinism.cpp).
///  overlap   > 0 (m); vn: normal relative velocity (> 0 separating); vt: tangential slip
///  velocity of the second body's surface relative to the first's at the contact (m/s);
///  cn, cs: viscous coefficients (kg/(m s)); shear_history: the elastic shear force on
///  the second body, updated here (carried in the rotating contact frame: in 2D a scalar
///  along t turns with the normal by construction).
/// With kEnergy it adds the step's dissipation to the sums: the normal dashpot's cn vn^2 dt,
/// then the Coulomb force times the plastic slip if the contact slid, else the shear
/// dashpot's cs vt^2 dt (a sum gains +0 where nothing is dissipated, which leaves it as it is:
/// the sums are never -0).
template <bool kEnergy>
inline ContactForce evaluate_linear_contact(const LinearContactLaw& law, double overlap, double vn, double vt,
                                            double cn, double cs, double dt, double& shear_history,
                                            double& dissipated, double& friction) {
    ContactForce f;
    f.normal = law.kn * overlap - cn * vn;
    const double limit = law.friction * std::max(f.normal, 0.0);
    const double trial = shear_history - law.ks * vt * dt;  // incremental shear spring
    // sliding: the spring is reset to the Coulomb limit; no dashpot while sliding
    const bool sliding = std::abs(trial) > limit;
    shear_history = branchless_select(sliding, std::copysign(limit, trial), trial);
    f.shear = branchless_select(sliding, shear_history, trial - cs * vt);
    if constexpr (kEnergy) {
        dissipated += cn * vn * vn * dt;
        const double held = std::abs(shear_history);
        const bool slipped = std::abs(trial) > held;
        friction += branchless_select(slipped, held * (std::abs(trial) - held) / law.ks, 0.0);
        dissipated += branchless_select(slipped, 0.0, cs * vt * vt * dt);
    }
    return f;
}

/// The same without the energy sums.
inline ContactForce evaluate_linear_contact(const LinearContactLaw& law, double overlap, double vn, double vt,
                                            double cn, double cs, double dt, double& shear_history) {
    double unused_dissipated = 0.0, unused_friction = 0.0;
    return evaluate_linear_contact<false>(law, overlap, vn, vt, cn, cs, dt, shear_history, unused_dissipated,
                                          unused_friction);
}

/// Viscous coefficient giving the damping ratio `ratio` to an oscillator of stiffness k
/// and mass m: c = 2 ratio sqrt(m k).
inline double viscous_coefficient(double ratio, double mass, double stiffness) {
    return ratio > 0.0 ? 2.0 * ratio * std::sqrt(mass * stiffness) : 0.0;
}

}  // namespace dembond
