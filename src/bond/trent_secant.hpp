// The secant law of the Trent bond (docs/model.md §9, eqs. 3-4) for any lane type
// (src/engine/lanes.hpp): the damaged stiffness times the total elastic displacements, with
// the intact normal stiffness in compression (the crack faces close). The one definition that
// trent::advance (trent_fracture.cpp), the engine's shortcut (bond_fast.hpp), the fast path's
// scalar bond loop (L = double) and its AVX-512 bond kernel (L = Lanes8) call.
#pragma once

#include "dembond/trent_bond.hpp"
#include "engine/lanes.hpp"

namespace dembond::trent {

template <class L>
struct SecantForcesOf {
    L fn = L(0.0), fs = L(0.0), moment = L(0.0);
};
using SecantForces = SecantForcesOf<double>;

/// The forces of bonds with damage factors f (the same for every lane), intact stiffnesses
/// kn, ks, kr and end-of-step displacements un, us, theta_r (see Displacements).
template <class L>
inline SecantForcesOf<L> secant_law(const DamageFactors& f, L kn, L ks, L kr, L un, L us, L theta_r) {
    return {lanes::choose(un >= L(0.0), L(f.normal) * kn, kn) * un, L(f.shear) * ks * us, L(f.bending) * kr * theta_r};
}

inline SecantForces secant_forces(const DamageFactors& f, const Stiffness& intact, const Displacements& u) {
    return secant_law<double>(f, intact.kn, intact.ks, intact.kr, u.un, u.us, u.theta_r);
}

}  // namespace dembond::trent
