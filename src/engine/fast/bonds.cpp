// The bonds' phases (fast_path.hpp): in Phase::incoming the bonds reaching into a range
// evaluated for their force on the second disk; in Phase::ranges, where the bonds are sorted
// by first disk, each range's own bonds in bond order after its contacts; in
// Phase::unsorted_bonds the bonds evaluated by bond ranges into records that each disk gathers
// in bond order. One bond is ReferencePath::bond_forces's (kernels::evaluate_bond); the AVX-512
// kernel takes chunks where it can (simd::own_bond_chunk).
#include <algorithm>
#include <cstdint>

#include "engine/fast/bonds.hpp"
#include "engine/fast/common.hpp"
#include "engine/fast/pass.hpp"
#include "engine/fast_path.hpp"
#include "engine/kernels.hpp"
#include "engine/simd.hpp"

namespace dembond {

using namespace kernels;

// Phase::incoming, the bonds (sorted by first disk): share t of `shares` of the bonds reaching
// into each range from earlier ones, from the state before the step (their owners update their
// cracks in Phase::ranges), evaluated for their force on j into range_incoming_ (see
// incoming()).
void FastPath::incoming_bonds(const Pass& p, int t, int shares) {
    BondOut o;
    for (int r = 1; r < contact_ranges_; ++r) {
        const std::vector<std::int32_t>& bonds = bond_incoming_[r];
        std::vector<fast::IncomingBond>& in = range_incoming_[r];
        const std::size_t q0 = fast::share_start(bonds.size(), t, shares), q1 = fast::share_start(bonds.size(), t + 1, shares);
        for (std::size_t q = q0; q < q1; ++q) {
            const std::int32_t kk = bonds[q];
            const bool intact = evaluate_bond<false>(p.bonds, static_cast<std::size_t>(kk), o);
            in[q] = fast::IncomingBond{intact ? o.fj : Vec2{}, intact ? o.mj : 0.0, p.bonds.j[kk], intact};
        }
    }
}

// Phase::ranges, after the contacts: the bonds reaching into range r from earlier ranges,
// evaluated in Phase::incoming (after its contacts, before its own bonds: the serial order of
// its disks' contributions).
void FastPath::add_incoming_bonds(const Pass& p, int r) {
    for (const fast::IncomingBond& in : range_incoming_[r]) {
        if (!in.intact) continue;
        p.force[in.j] += in.fj;
        p.moment[in.j] += in.mj;
    }
}

// Phase::ranges, last (`scatter`: the range owns the disks below disk_end), or
// Phase::unsorted_bonds (into the records that gather_bonds reads): the bonds [k0, k1) of
// range r, in order; the sums in their blocks, the releases and the breaks in order.
void FastPath::own_bonds(const Pass& p, int r, std::size_t k0, std::size_t k1, std::size_t disk_end, bool scatter) {
    range_partials_[r].clear();
    range_released_[r].clear();
    range_breaks_[r].clear();
    fast::BondRange range{p.bonds, p.force, p.moment, p.broken, p.step, p.time, disk_end, scatter,
                          bond_force_.data(), range_released_[r], range_breaks_[r], {}, {}, {}, 0};
    range.partials.out = &range_partials_[r];
    const bool simd = simd_ && simd::kAvailable;
    for (std::size_t c0 = k0; c0 < k1; c0 += fast::kBondChunk) {
        const std::size_t c1 = std::min(k1, c0 + fast::kBondChunk);
        if (simd && simd::own_bond_chunk(range, p.bond_lanes, p.contacts.n, range_declined_[r], c0, c1)) continue;
        for (std::size_t k = c0; k < c1; ++k) range.evaluate(k, nullptr, nullptr);
    }
    range.finish();
    range_broken_[r] = range.nbroken;
}

// Phase::unsorted_bonds, then: the disks [a, e) gather their bonds' records in bond order.
void FastPath::gather_bonds(const Pass& p, std::size_t a, std::size_t e) {
    for (std::size_t q = a; q < e; ++q) {
        const std::int32_t o0 = bond_offset_[q], o1 = bond_offset_[q + 1];
        if (o0 == o1) continue;
        Vec2 f = p.force[q];
        double m = p.moment[q];
        for (std::int32_t o = o0; o < o1; ++o) {
            const std::int32_t entry = bond_entry_[o];
            const std::size_t k = static_cast<std::size_t>(entry >> 1);
            if (p.broken[k]) continue;
            const fast::BondForce& bf = bond_force_[k];
            if (entry & 1) {
                f += bf.f;
                m += bf.mj;
            } else {
                f -= bf.f;
                m += bf.mi;
            }
        }
        p.force[q] = f;
        p.moment[q] = m;
    }
}

}  // namespace dembond
