// Phase::reduction (FastPath::reduce): the contacts' block sums in block order, the bonds'
// partial sums, releases and breaks in bond order, as the serial loops of reference_path.cpp
// add them; then the broken bonds' cement faces made and the bonds removed.
#include "engine/cement_faces.hpp"
#include "engine/fast/common.hpp"
#include "engine/fast/pass.hpp"
#include "engine/fast_path.hpp"

namespace dembond {

// the sums in block order, the releases and breaks in bond order; broken bonds removed.
ForceSums FastPath::reduce(const Pass& p, World& world, const std::vector<std::uint8_t>& broken) {
    ForceSums out;
    Mat2 sum;
    double dissipated = 0.0, friction = 0.0;
    for (std::size_t b = 0; b < block_stress_.size(); ++b) {
        sum += block_stress_[b];
        dissipated += block_dissipated_[b];
        friction += block_friction_[b];
    }
    std::size_t count = 0;
    for (std::size_t c : range_touching_) count += c;
    out.stress.contact = sum;
    out.touching = count;
    world.damping_work += dissipated;
    world.friction_work += friction;
    Mat2 bond_sum;
    double bond_dissipated = 0.0;
    std::size_t nbroken = 0;
    for (int r = 0; r < p.bond_ranges; ++r) {
        for (const fast::BondPartial& partial : range_partials_[r]) {
            bond_sum += partial.stress;
            bond_dissipated += partial.dissipated;
        }
        for (const fast::Released& e : range_released_[r]) {
            world.fracture_work += e.fracture;
            world.surface_work += e.surface;
        }
        world.breaks.insert(world.breaks.end(), range_breaks_[r].begin(), range_breaks_[r].end());
        nbroken += range_broken_[r];
    }
    out.stress.bond = bond_sum;
    world.damping_work += bond_dissipated;
    if (nbroken > 0) {
        world.bonds_broken += static_cast<std::int64_t>(nbroken);
        make_cement_faces(world, broken);  // from the bonds' data, before they go
        // the arrays moved side by side on the threads (a serial gap of the step otherwise)
        const std::vector<std::size_t> gone = world.bonds.flagged(broken);
        const int shares = threads_;
        parallel_ranges(pool_.get(), shares, [&](int r) { world.bonds.erase_share(gone, r, shares); });
        drop_from_bond_split(gone, world.bonds.size() + gone.size());
    }
    return out;
}

}  // namespace dembond
