// The long-wavelength speed of a longitudinal (P) wave through a bonded assembly, estimated
// from its springs under the affine assumption (docs/waves.md): every spring follows a
// uniform strain, so the modulus along the unit vector d is
//
//     C_dd = (1/A) sum over springs of l^2 [ kn (n.d)^4 + ks (n.d)^2 (t.d)^2 ]
//
// (l the centre distance, n its direction, t = perp(n)), and the density is M/A, so the
// area cancels:  c^2 = C_dd / rho = sum l^2 [kn (n.d)^4 + ks (n.d)^2 (t.d)^2] / sum m.
// On a triangular lattice of spacing a with central springs k (ks = 0) this is the exact
// c_L^2 = 9 k a^2 / (8 m); with shear springs ks, c_L^2 = (9 k + 3 ks) a^2 / (8 m)
// (tests/validation/test_wave_speed.cpp). A disordered network relaxes non-affinely, so
// there the estimate is an upper bound.
#pragma once

#include <cstddef>

#include "dembond/world.hpp"

namespace dembond {

struct WaveSpeedEstimate {
    double speed = 0.0;                ///< m/s: the bonds alone (a tensile front opens the contacts)
    double speed_with_contacts = 0.0;  ///< m/s: the bonds plus the contacts touching now (compression)
    std::size_t bonds = 0, contacts = 0, disks = 0;
    double mass = 0.0;                 ///< kg/m, all disks
    double mean_kn = 0.0;              ///< N/m^2, bonds' normal stiffness in tension, with their damage
    double mean_ks = 0.0;              ///< N/m^2
    double mean_length = 0.0;          ///< m, bonds' centre distance
    double coordination = 0.0;         ///< bonds per disk, 2 bonds / disks
};

/// The affine estimate along the unit vector `direction` (normalised here), with each bond's
/// present stiffness: the intact kn0, ks0 times the damage factors of its crack (trent), or the
/// constant springs (linear bond). Contacts count if the disks overlap now.
WaveSpeedEstimate affine_wave_speed(const World& world, Vec2 direction);

}  // namespace dembond
