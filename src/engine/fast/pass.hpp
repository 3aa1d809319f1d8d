// One force evaluation's inputs (FastPath::Pass), shared by the phases' files of this folder.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/fast_path.hpp"
#include "engine/kernels.hpp"
#include "engine/simd.hpp"

namespace dembond {

struct FastPath::Pass {
    kernels::ContactSetup contacts;
    std::vector<kernels::MaterialFlags> flags;  // per bond material
    simd::BondLanes bond_lanes;                 // the same, as the AVX-512 bond kernel reads them
    kernels::BondSetup bonds;
    Vec2* force;
    double* moment;
    double* history;        // the pairs' shear springs
    std::uint8_t* broken;   // per bond: broke in this evaluation
    std::int64_t step;
    double time;
    bool energy;
    bool scatter_bonds;     // bonds sorted by first disk: the contact ranges own them
    int bond_ranges;        // ranges of the bond evaluation (the contact ranges when scattered)

    // A new pass but for the per-material arrays, whose storage is kept for set_up to refill
    // (no allocation per evaluation: docs/performance.md).
    void renew() {
        std::vector<kernels::MaterialFlags> kept_flags = std::move(flags);
        simd::BondLanes kept_lanes = std::move(bond_lanes);
        *this = Pass{};
        flags = std::move(kept_flags);
        bond_lanes = std::move(kept_lanes);
    }
};

}  // namespace dembond
