// Building blocks of the fast path's AVX-512 kernels (src/engine/kernels_avx512.hpp): lane-wise
// operations with exactly the IEEE results of the scalar expressions they replace, and loads
// of 8 disks' data. DEMBOND_AVX512 is 1 where the build targets a processor with AVX-512F, VL
// and DQ (-march=native on one that has them), else 0 and the scalar loops run.
//
// Exactness: +, -, *, /, sqrt and floor are correctly rounded in both forms; the library is
// built with -ffp-contract=off and nothing here fuses a multiply with an add; negation, abs
// and copysign work on the sign bit, as the scalar ones do; comparisons use the ordered or
// unordered predicate that matches the scalar operator, NaN included.
#pragma once

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512DQ__)
#define DEMBOND_AVX512 1
#else
#define DEMBOND_AVX512 0
#endif

#if DEMBOND_AVX512
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "dembond/vec2.hpp"

namespace dembond::avx512 {

// Lanes whose value is a zero of either sign (Cell::has_zero's test).
inline __mmask8 zero_lanes(__m512d v) { return _mm512_cmp_pd_mask(v, _mm512_setzero_pd(), _CMP_EQ_OQ); }

inline __m512d floor8(__m512d v) {
    return _mm512_maskz_roundscale_pd(__mmask8(0xFF), v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
}

// std::copysign(mag, sign): mag's magnitude bits with sign's sign bit.
inline __m512d copysign8(__m512d mag, __m512d sign) {
    const __m512d signbit = _mm512_set1_pd(-0.0);
    return _mm512_or_pd(_mm512_andnot_pd(signbit, mag), _mm512_and_pd(signbit, sign));
}

// Unary minus (flips the sign bit, also of a zero, unlike 0 - v).
inline __m512d neg8(__m512d v) { return _mm512_xor_pd(v, _mm512_set1_pd(-0.0)); }

inline __m512d abs8(__m512d v) { return _mm512_abs_pd(v); }

// The plain forms of these intrinsics start from _mm512_undefined_pd, which GCC 12 reports as
// maybe-uninitialized; the masked forms with every lane set are the same instructions.
inline __m512d gather8(__m256i index, const double* base) {
    return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), __mmask8(0xFF), index, base, 8);
}
inline __m512d sqrt8(__m512d v) { return _mm512_maskz_sqrt_pd(__mmask8(0xFF), v); }

// The x and y components of 8 vectors, apart: x[idx[0..7]] (8 loads of 16 bytes, cheaper
// than 4 gathers here).
inline void load_positions8(const Vec2* x, const std::int32_t* idx, __m512d& px, __m512d& py) {
    auto four = [&](const std::int32_t* q) {
        __m512d a = _mm512_castpd128_pd512(_mm_loadu_pd(&x[q[0]].x));
        a = _mm512_insertf64x2(a, _mm_loadu_pd(&x[q[1]].x), 1);
        a = _mm512_insertf64x2(a, _mm_loadu_pd(&x[q[2]].x), 2);
        return _mm512_insertf64x2(a, _mm_loadu_pd(&x[q[3]].x), 3);
    };
    const __m512d a = four(idx), b = four(idx + 4);
    px = _mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), b);
    py = _mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), b);
}

// The data of the first disks of 8 pairs (or bonds) sorted by first disk: where they lie
// within 8 disks of the first one (nearly always), from a window of 8 disks and a permute,
// else gathered.
class FirstDisks8 {
public:
    FirstDisks8(__m256i vi, std::size_t n) : vi_(vi) {
        i0_ = _mm256_extract_epi32(vi, 0);
        const __m256i di = _mm256_sub_epi32(vi, _mm256_set1_epi32(i0_));
        window_ = static_cast<std::size_t>(i0_) + 8 <= n &&
                  _mm256_cmplt_epu32_mask(di, _mm256_set1_epi32(8)) == __mmask8(0xFF);
        d_ = _mm512_maskz_cvtepu32_epi64(__mmask8(0xFF), di);
        dx_ = _mm512_add_epi64(d_, d_);
        dy_ = _mm512_add_epi64(dx_, _mm512_set1_epi64(1));
    }
    /// a[i] for the 8 first disks i
    __m512d operator()(const double* a) const {
        if (window_) [[likely]] return _mm512_maskz_permutexvar_pd(__mmask8(0xFF), d_, _mm512_loadu_pd(a + i0_));
        return gather8(vi_, a);
    }
    /// a[i].x and a[i].y
    void operator()(const Vec2* a, __m512d& px, __m512d& py) const {
        if (window_) [[likely]] {
            const double* w = &a[i0_].x;
            const __m512d lo = _mm512_loadu_pd(w), hi = _mm512_loadu_pd(w + 8);
            px = _mm512_permutex2var_pd(lo, dx_, hi);
            py = _mm512_permutex2var_pd(lo, dy_, hi);
            return;
        }
        const __m256i i2 = _mm256_slli_epi32(vi_, 1);
        px = gather8(i2, &a[0].x);
        py = gather8(i2, &a[0].x + 1);
    }

private:
    __m256i vi_;
    std::int32_t i0_;
    bool window_;
    __m512i d_, dx_, dy_;
};

}  // namespace dembond::avx512

#endif  // DEMBOND_AVX512
