// What the fast path's phases hand each other per item (FastPath, fast_path.hpp): the forces of
// the pairs and bonds reaching into a range, the bonds' force records for the gather by disk,
// the bonds' partial sums and released energies. The phases and their order: phase.hpp.
#pragma once

#include <cstdint>

#include "dembond/vec2.hpp"

namespace dembond::fast {

/// A bond block's partial sums (the bond sums' blocks of reference_path.cpp).
struct BondPartial {
    Mat2 stress;
    double dissipated = 0.0;
};

/// A bond's force on j and the moments it adds to i and to j, for gather_bonds.
struct BondForce {
    Vec2 f;         ///< force on j
    double mi, mj;  ///< moments added to i and to j
};

/// A bond reaching into a range: its force and moment on j, if intact.
struct IncomingBond {
    Vec2 fj;
    double mj;
    std::int32_t j;
    bool intact;
};

/// A pair reaching into a range: its force and moment on j, if it touches.
struct IncomingPair {
    Vec2 fj;
    double mj;
    bool touching;
};

/// A bond's released fracture and surface work, replayed in bond order.
struct Released {
    double fracture, surface;
};

}  // namespace dembond::fast
