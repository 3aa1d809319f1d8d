// The linear contact law (docs/model.md §4; Cundall & Strack 1979): a normal spring and
// dashpot, and a shear spring carried incrementally with Coulomb friction. A pure function
// of the contact's geometry and rates plus its shear history; the loops in
// src/engine/reference_path.cpp and fast_path.cpp own the iteration and the kinematics.
#pragma once

#include <algorithm>
#include <cmath>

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

/// One evaluation of the contact law.
///  overlap   > 0 (m); vn: normal relative velocity (> 0 separating); vt: tangential slip
///  velocity of the second body's surface relative to the first's at the contact (m/s);
///  cn, cs: viscous coefficients (kg/(m s)); shear_history: the elastic shear force on
///  the second body, updated here (carried in the rotating contact frame: in 2D a scalar
///  along t turns with the normal by construction).
inline ContactForce evaluate_linear_contact(const LinearContactLaw& law, double overlap, double vn, double vt,
                                            double cn, double cs, double dt, double& shear_history) {
    ContactForce f;
    f.normal = law.kn * overlap - cn * vn;
    const double limit = law.friction * std::max(f.normal, 0.0);
    const double trial = shear_history - law.ks * vt * dt;  // incremental shear spring
    if (std::abs(trial) > limit) {
        // sliding: the spring is reset to the Coulomb limit; no dashpot while sliding
        shear_history = std::copysign(limit, trial);
        f.shear = shear_history;
    } else {
        shear_history = trial;
        f.shear = trial - cs * vt;
    }
    return f;
}

/// Viscous coefficient giving the damping ratio `ratio` to an oscillator of stiffness k
/// and mass m: c = 2 ratio sqrt(m k).
inline double viscous_coefficient(double ratio, double mass, double stiffness) {
    return ratio > 0.0 ? 2.0 * ratio * std::sqrt(mass * stiffness) : 0.0;
}

}  // namespace dembond
