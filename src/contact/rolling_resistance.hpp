// Rolling resistance of a contact (docs/rolling-resistance.md; PFC's rolling-resistance linear
// model, Iwashita & Oda 1998, Ai et al. 2011's type C without its dashpot): an incremental
// rolling spring k_r on the relative rotation of the two disks, held to the limit
// mu_r |F_n| R_eff. A pure function of the contact's normal force, relative rotation increment
// and rolling history; the loops in src/engine/reference_path.cpp and kernels.hpp own the
// iteration, the kinematics and where the moment goes (equal and opposite on the two disks).
#pragma once

#include <span>

#include "dembond/materials.hpp"
#include "core/lanes.hpp"

namespace dembond {

/// The term's parameters, declared once (src/contact/rolling_resistance.cpp): rolling_friction,
/// rolling_stiffness_factor.
std::span<const ParameterSpec<DiskMaterial>> rolling_resistance_parameters();

struct RollingResistanceLaw {
    double friction = 0.0;       ///< mu_r (dimensionless); 0: no rolling resistance
    double kr_per_r2 = 0.0;      ///< k_r / R_eff^2 = rolling_stiffness_factor * ks, N/m^2
    bool on() const { return friction > 0.0; }
};

/// The material's rolling resistance. Only the linear contact law carries one (its k_r is
/// taken from ks; the Hertz-Mindlin law's tangential stiffness changes with the overlap and
/// has no rolling term yet: the scenario reader refuses the combination), so for any other
/// law the result is off: this is the one place that decides whether a contact rolls freely.
inline RollingResistanceLaw rolling_resistance_law(const DiskMaterial& m) {
    if (m.contact_model != ContactModel::linear || !(m.rolling_friction > 0.0)) return {};
    return {m.rolling_friction, m.rolling_stiffness_factor * m.ks};
}

/// R_eff = r1 r2 / (r1 + r2), the radius of the rolling lever arm and of k_r, per lane.
template <class L>
inline L rolling_radius(L r1, L r2) {
    return r1 * r2 / (r1 + r2);
}

/// k_r = rolling_stiffness_factor ks R_eff^2 (PFC's k_s R_bar^2), N/rad.
template <class L>
inline L rolling_stiffness(const RollingResistanceLaw& law, L r_eff) {
    return L(law.kr_per_r2) * (r_eff * r_eff);
}

/// One step of an incremental moment spring of stiffness kr (N/rad) held to |M| <= limit
/// (N m/m, >= 0), for any lane type: the arithmetic the contacts' rolling resistance and the
/// broken cement face's moment (src/contact/cement_face.hpp) share. `moment` (on the second
/// body) is updated; where the trial moment - kr dtheta is cut back to the limit the spring
/// slips and `slip` is the energy that costs, |M| (|trial| - |M|) / kr, else +0.
template <class L>
inline void held_moment_spring(L kr, L limit, L dtheta, L& moment, L& slip) {
    const L trial = moment - kr * dtheta;  // incremental moment spring
    const auto rolling = lanes::abs(trial) > limit;
    moment = lanes::select(rolling, lanes::copysign(limit, trial), trial);
    const L held = lanes::abs(moment);
    slip = lanes::select(rolling, held * (lanes::abs(trial) - held) / kr, L(0.0));
}

/// One step of the rolling spring for any lane type (src/core/lanes.hpp), the one definition
/// the reference loops and the fast path call.
///  r_eff: rolling_radius of the two disks (m); normal: the contact's normal force (N/m,
///  repulsive positive: the same force the Coulomb limit reads); dtheta: the relative rotation
///  increment (omega_j - omega_i) dt (rad); moment: the rolling moment on the second body
///  (N m/m, the first receives -moment), updated here.
/// The trial moment - k_r dtheta is held to mu_r max(F_n, 0) R_eff; where it is cut back the
/// contact rolls plastically and `slip` is the energy that costs, |M| (|trial| - |M|) / k_r
/// (the rolling analogue of linear_contact_law's friction term), else +0.
template <class L>
inline void rolling_resistance(const RollingResistanceLaw& law, L r_eff, L normal, L dtheta, L& moment, L& slip) {
    const L kr = rolling_stiffness(law, r_eff);
    const L limit = L(law.friction) * lanes::max(normal, L(0.0)) * r_eff;
    held_moment_spring(kr, limit, dtheta, moment, slip);
}

/// The elastic energy of a rolling spring that holds `moment`, M^2 / (2 k_r) (0 where k_r = 0:
/// such a spring never holds a moment).
inline double rolling_spring_energy(const RollingResistanceLaw& law, double r_eff, double moment) {
    const double kr = rolling_stiffness(law, r_eff);
    return kr > 0.0 ? 0.5 * moment * moment / kr : 0.0;
}

}  // namespace dembond
