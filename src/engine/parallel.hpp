// The one way the engine runs work on several threads: a fixed number of ranges, each
// processed whole by one thread (OpenMP), so that what a range computes never depends on
// how many threads there are. Results are bit-identical for any thread count as long as
// every range writes only its own outputs and every sum across ranges is taken afterwards,
// in range order (see docs/performance.md, "Determinism").
#pragma once

#include <algorithm>
#include <cstddef>

namespace dembond {

/// Sums over disks, pairs and bonds (stresses, dissipated energies) are taken in blocks of
/// this many items: a partial sum per block in item order, then the block sums in block
/// order. Contact pairs belong to the block of their first disk. Ranges of work begin at
/// block boundaries, so the serial reference path and the threaded path add the same numbers
/// in the same order, whatever the number of threads. (Up to one block, as in every small
/// test, this is the plain sequential sum.)
inline constexpr std::size_t kReductionBlock = 1024;

/// Calls f(r) for r = 0 .. ranges-1 on up to `threads` threads and returns when all are done.
template <class F>
void parallel_ranges(int threads, int ranges, F&& f) {
    if (threads <= 1 || ranges <= 1) {
        for (int r = 0; r < ranges; ++r) f(r);
        return;
    }
#pragma omp parallel for schedule(static, 1) num_threads(std::min(threads, ranges))
    for (int r = 0; r < ranges; ++r) f(r);
}

/// Start of range r when `count` items are split into `ranges` near-equal ranges whose
/// boundaries are multiples of `align` (the last range takes the rest).
inline std::size_t range_start(std::size_t count, int ranges, int r, std::size_t align = 1) {
    if (r <= 0) return 0;
    if (r >= ranges) return count;
    const std::size_t blocks = (count + align - 1) / align;
    return std::min(count, blocks * static_cast<std::size_t>(r) / static_cast<std::size_t>(ranges) * align);
}

}  // namespace dembond
