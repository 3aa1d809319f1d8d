// The contacts' AVX-512 kernel over a range's pairs (contacts.cpp, contact_range): the law with
// a kernel (Law::kAvx512Kernel: the linear law) in an open or periodic-box cell without rolling
// resistance (the kernel has none yet), 8 pairs at a time through kernels::touching_pass_avx512
// and touching_law_avx512, their results added in pair order. Included through engine/simd.hpp only, where the build has
// AVX-512.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "engine/fast/contacts.hpp"
#include "engine/kernels_avx512.hpp"

namespace dembond::simd {

/// Whether the kernel took the pairs [k0, k1) of a range whose disks end at disk_end (then
/// `touching` holds their touching count and acc is finished); else nothing is changed.
template <bool kEnergy, CellKind K, class Law>
bool contact_range(const kernels::ContactSetup& s, std::size_t k0, std::size_t k1, std::size_t disk_end,
                   double* __restrict history, Vec2* __restrict force, double* __restrict moment,
                   fast::PairAccumulator& acc, std::size_t& touching) {
    if constexpr (K != CellKind::general && Law::kAvx512Kernel) {
        if (!s.simd || s.rolling.on()) return false;
        kernels::ContactStage st;
        for (std::size_t c0 = k0; c0 < k1; c0 += kernels::ContactStage::kChunk) {
            const std::size_t c1 = std::min(k1, c0 + kernels::ContactStage::kChunk);
            const std::size_t m = kernels::touching_pass_avx512<K>(s, c0, c1, history, st);
            touching += m;
            kernels::touching_law_avx512<kEnergy>(s, s.pass<Law>(), m, history, st);
            for (std::size_t q = 0; q < m; ++q) {
                const std::int32_t i = st.i[q], j = st.j[q];
                acc.first_disk(i);
                if constexpr (kEnergy) {
                    acc.sums.dissipated += st.dis1[q];
                    acc.sums.friction += st.fric[q];
                    acc.sums.dissipated += st.dis2[q];
                }
                history[st.k[q]] = st.history[q];
                const Vec2 fj{st.fx[q], st.fy[q]};
                if (static_cast<std::size_t>(j) < disk_end) {
                    force[j] += fj;
                    moment[j] -= st.mj[q];
                }
                acc.fi -= fj;
                acc.mi -= st.mi[q];
                acc.sums.stress += Mat2{st.sxx[q], st.sxy[q], st.syx[q], st.syy[q]};
            }
        }
        acc.finish();
        return true;
    }
    return false;
}

}  // namespace dembond::simd
