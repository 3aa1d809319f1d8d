// The integration's AVX-512 kernel over a range (integration.cpp): groups of 4 disks through
// kernels::integrate4_avx512 where the cell is rectangular, in the plain case (no prescribed
// disk, no local damping, no gravity) or with local damping and no gravity; a group the
// kernel declines, or with a prescribed disk, goes through the scalar body. Included through
// engine/simd.hpp only, where the build has AVX-512.
#pragma once

#include <algorithm>
#include <cstddef>

#include "engine/kernels_avx512.hpp"

namespace dembond::simd {

template <bool kPlain, CellKind K, bool kTrack>
class IntegrateGroups {
public:
    explicit IntegrateGroups(const kernels::IntegrateArgs& a) {
        const bool rectangular = kSimd && a.simd && a.cell.h().xy == 0.0 && a.cell.h().yx == 0.0;
        simd_ = kPlain && rectangular;
        simd_damped_ = !kPlain && rectangular && a.alpha > 0.0 && a.no_gravity;
    }
    /// Before the disks of the block starting at b0.
    void start_block(std::size_t b0) { group_end_ = b0; }
    /// Whether the disks [k, k + 4) (within the block ending at b1) were integrated here, their
    /// damping work taken from `damping` in disk order.
    bool take(const kernels::IntegrateArgs& a, std::size_t k, std::size_t b1, kernels::IntegrateOut& out,
              double& damping) {
        if constexpr (kSimd) {
            if (simd_ && k >= group_end_ && k + 4 <= b1) {
                if (kernels::integrate4_avx512<K, kTrack>(a, k, out, max_)) return true;
                group_end_ = k + 4;
            }
            if (simd_damped_ && k >= group_end_ && k + 4 <= b1) {
                double work[4];
                const bool free = !a.pre || (a.pre[k] | a.pre[k + 1] | a.pre[k + 2] | a.pre[k + 3]) == 0;
                if (free && kernels::integrate4_avx512<K, kTrack, true>(a, k, out, max_, work)) {
                    for (double term : work) damping -= term;  // in disk order, as the scalar body
                    return true;
                }
                group_end_ = k + 4;
            }
        }
        return false;
    }
    /// The groups' largest displacement into out.
    void finish(kernels::IntegrateOut& out) const {
        if constexpr (kTrack && kSimd) {
            alignas(64) double lanes[8];
            _mm512_store_pd(lanes, max_);
            for (double m : lanes) out.max_move2 = std::max(out.max_move2, m);
        }
    }

private:
    static constexpr bool kSimd = K != CellKind::general;
    __m512d max_ = _mm512_setzero_pd();
    bool simd_ = false, simd_damped_ = false;
    std::size_t group_end_ = 0;  // disks before it were declined by the kernel
};

}  // namespace dembond::simd
