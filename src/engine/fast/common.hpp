// What the fast path's phases share (FastPath, fast_path.hpp; one file per phase in this
// folder): the block of the sums, the split of the disks into ranges, the phases' names.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/parallel.hpp"
#include "dembond/world.hpp"

namespace dembond::fast {

constexpr std::size_t B = kReductionBlock;
// Disks per range below which one range (one thread) does the work.
constexpr std::size_t kMinDisksPerRange = 2 * kReductionBlock;
// Bonds per chunk of a range's bond loop (own_bonds; the AVX-512 kernel's stage).
constexpr std::size_t kBondChunk = 256;

/// The stages of a step through FastPath, in order. integrate() is the first; forces() runs
/// the others. Each has its file here (integration.cpp, ranges.cpp, contacts.cpp, bonds.cpp,
/// reduction.cpp); forces() (fast_path.cpp) names them where it runs them.
enum class Phase {
    integration,     ///< leapfrog, walls, cell deformation, wrap and the displacement test
    partition,       ///< the disk ranges and the pairs and bonds each owns (kept while they stay)
    incoming,        ///< the pairs and bonds reaching into a range from earlier ones, in even shares
    ranges,          ///< each range: its disks cleared, the pairs reaching in, its own, then its bonds
    unsorted_bonds,  ///< bonds not sorted by first disk: evaluated into records, gathered per disk
    reduction,       ///< the sums in block order, releases and breaks in bond order; broken bonds removed
};

/// The phase whose time per range decides the cuts (rebalance): the others are shared out
/// evenly whatever the cut, or serial.
constexpr Phase kBalancedPhase = Phase::ranges;

inline std::size_t blocks_of(std::size_t n) { return (n + B - 1) / B; }

inline int range_count(int threads, std::size_t n) {
    return static_cast<int>(std::clamp<std::size_t>(n / kMinDisksPerRange, 1, static_cast<std::size_t>(threads)));
}

/// The start of share q of `shares` of m items (share t of an even split: [share_start(t),
/// share_start(t + 1))).
inline std::size_t share_start(std::size_t m, int q, int shares) {
    return m * static_cast<std::size_t>(q) / static_cast<std::size_t>(shares);
}

// The disks' state that the integration and the contact kernels read (x, v, omega, 1/m).
template <class Kernel>
void point_at_disks(Kernel& k, DiskArrays& d) {
    k.x = d.position.data();
    k.v = d.velocity.data();
    k.w = d.omega.data();
    k.im = d.inv_mass.data();
}

// Items (pairs or bonds) sorted by first disk i, each with j > i, split by the disk ranges
// that start at disk_first (R + 1 entries, the last the disk count): `first`, the first item
// of each range (R + 1 entries); `incoming`, per range the items of earlier ranges whose
// second disk it holds, in item order (ranges.cpp).
void split_by_ranges(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                     const std::vector<std::size_t>& disk_first, std::vector<std::size_t>& first,
                     std::vector<std::vector<std::int32_t>>& incoming);

}  // namespace dembond::fast
