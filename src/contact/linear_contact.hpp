// The linear contact law (docs/model.md §4; Cundall & Strack 1979): a normal spring and
// dashpot, and a shear spring carried incrementally with Coulomb friction. A pure function
// of the contact's geometry and rates plus its shear history; the loops in
// src/engine/reference_path.cpp and src/engine/fast/ own the iteration and the kinematics.
#pragma once

#include <span>

#include "core/lanes.hpp"
#include "dembond/materials.hpp"

namespace dembond {

/// The law's parameters, declared once (src/contact/linear_contact.cpp): kn, ks, wall_kn.
std::span<const ParameterSpec<DiskMaterial>> linear_contact_parameters();

struct LinearContactLaw {
    double kn = 0.0;        ///< N/m^2
    double ks = 0.0;        ///< N/m^2
    double friction = 0.0;  ///< Coulomb mu
};

/// The forces of a contact law, per lane (L = double for one contact: ContactForce).
template <class L>
struct ContactForceOf {
    L normal = L(0.0);  ///< repulsive normal force on the second body along n, N/m
    L shear = L(0.0);   ///< shear force on the second body along t = perp(n), N/m
};
using ContactForce = ContactForceOf<double>;

/// The energy a contact dissipates in one step, in the order the sums take its terms: the
/// normal dashpot's, then the Coulomb slip's (friction) or the shear dashpot's; each term is
/// +0 where it does not act, which leaves a sum as it is (the sums are never -0).
template <class L>
struct ContactDissipationOf {
    L normal_dashpot = L(0.0), friction = L(0.0), shear_dashpot = L(0.0);
};

/// One evaluation of the linear contact law for any lane type (src/core/lanes.hpp): the one
/// definition that the reference loops, the walls, the fast path's scalar loop (L = double,
/// through evaluate_linear_contact) and its AVX-512 kernel (L = Lanes8) call.
///  overlap   > 0 (m); vn: normal relative velocity (> 0 separating); vt: tangential slip
///  velocity of the second body's surface relative to the first's at the contact (m/s);
///  cn, cs: viscous coefficients (kg/(m s)); shear_history: the elastic shear force on
///  the second body, updated here (carried in the rotating contact frame: in 2D a scalar
///  along t turns with the normal by construction).
/// With kEnergy it also fills `energy` with the step's dissipation: the normal dashpot's
/// cn vn^2 dt, then the Coulomb force times the plastic slip if the contact slid, else the
/// shear dashpot's cs vt^2 dt.
template <bool kEnergy, class L>
inline ContactForceOf<L> linear_contact_law(const LinearContactLaw& law, L overlap, L vn, L vt, L cn, L cs, L dt,
                                            L& shear_history, ContactDissipationOf<L>& energy) {
    const L ks = law.ks;
    ContactForceOf<L> f;
    f.normal = L(law.kn) * overlap - cn * vn;
    const L limit = L(law.friction) * lanes::max(f.normal, L(0.0));
    const L trial = shear_history - ks * vt * dt;  // incremental shear spring
    // sliding: the spring is reset to the Coulomb limit; no dashpot while sliding
    const auto sliding = lanes::abs(trial) > limit;
    shear_history = lanes::select(sliding, lanes::copysign(limit, trial), trial);
    f.shear = lanes::select(sliding, shear_history, trial - cs * vt);
    if constexpr (kEnergy) {
        energy.normal_dashpot = cn * vn * vn * dt;
        const L held = lanes::abs(shear_history);
        const auto slipped = lanes::abs(trial) > held;
        energy.friction = lanes::select(slipped, held * (lanes::abs(trial) - held) / ks, L(0.0));
        energy.shear_dashpot = lanes::select(slipped, L(0.0), cs * vt * vt * dt);
    }
    return f;
}

/// linear_contact_law for one contact, adding its dissipation (with kEnergy) to the running
/// sums in the order of ContactDissipationOf.
template <bool kEnergy>
inline ContactForce evaluate_linear_contact(const LinearContactLaw& law, double overlap, double vn, double vt,
                                            double cn, double cs, double dt, double& shear_history,
                                            double& dissipated, double& friction) {
    ContactDissipationOf<double> energy;
    const ContactForce f = linear_contact_law<kEnergy>(law, overlap, vn, vt, cn, cs, dt, shear_history, energy);
    if constexpr (kEnergy) {
        dissipated += energy.normal_dashpot;
        friction += energy.friction;
        dissipated += energy.shear_dashpot;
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

/// The viscous coefficient c = 2 ratio sqrt(m k) that gives the damping ratio `ratio` (> 0) to
/// an oscillator of stiffness k and mass m, per lane.
template <class L>
inline L dashpot_coefficient(L ratio, L mass, L stiffness) {
    return L(2.0) * ratio * lanes::sqrt(mass * stiffness);
}

/// dashpot_coefficient, 0 for a ratio that is not positive (no dashpot).
template <class L>
inline L viscous_coefficient(double ratio, L mass, L stiffness) {
    return ratio > 0.0 ? dashpot_coefficient(L(ratio), mass, stiffness) : L(0.0);
}

/// The effective mass m1 m2 / (m1 + m2) of two bodies from their inverse masses, per lane.
template <class L>
inline L effective_mass(L inv_mass1, L inv_mass2) {
    return L(1.0) / (inv_mass1 + inv_mass2);
}

}  // namespace dembond
