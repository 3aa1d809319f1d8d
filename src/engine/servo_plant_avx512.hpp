// The servos' plant's AVX-512 kernels (servo_plant.cpp): the compaction of a block's terms to
// the ones that add something, and the terms of linear contacts and of Trent bonds under the
// linear damage law, 8 items at a time, with the scalar loop's bits lane by lane. Included
// through engine/simd.hpp only, where the build has AVX-512.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "bond/trent_secant.hpp"
#include "contact/contact_laws.hpp"
#include "dembond/world.hpp"
#include "engine/kernels_avx512.hpp"

namespace dembond::simd {

/// keep_touching_terms (servo_plant.cpp) for the items [0, n) 8 at a time: every entry a store
/// can reach (kept <= q) is loaded before it. Compressed in a register and stored under a mask
/// of the kept count (a compressing store to memory is slow on AMD's Zen cores). Adds the
/// terms kept to `kept`; returns the first item left to the scalar loop.
inline std::size_t keep_touching_terms(double* __restrict k_l2, double* __restrict spring, double* __restrict nx,
                                       double* __restrict ny, std::size_t n, std::size_t& kept) {
    const auto put = [](double* to, __mmask8 keep, __mmask8 first, __m512d v) {
        _mm512_mask_storeu_pd(to, first, _mm512_maskz_compress_pd(keep, v));
    };
    std::size_t q = 0;
    for (; q < n; q += 8) {
        const __mmask8 in = n - q >= 8 ? __mmask8(0xFF) : __mmask8((1u << (n - q)) - 1);
        const __m512d term = _mm512_maskz_loadu_pd(in, k_l2 + q);
        __mmask8 keep = _mm512_mask_cmp_pd_mask(in, term, _mm512_setzero_pd(), _CMP_NEQ_UQ);
        __m512d sq = _mm512_setzero_pd(), xq = sq, yq = sq;
        if (spring) {
            sq = _mm512_maskz_loadu_pd(in, spring + q);
            xq = _mm512_maskz_loadu_pd(in, nx + q);
            yq = _mm512_maskz_loadu_pd(in, ny + q);
            constexpr int kNotFinite = 0x01 | 0x08 | 0x10 | 0x80;  // quiet NaN, +inf, -inf, signalling NaN
            keep |= _mm512_mask_fpclass_pd_mask(in, xq, kNotFinite) | _mm512_mask_fpclass_pd_mask(in, yq, kNotFinite);
        }
        const unsigned count = static_cast<unsigned>(__builtin_popcount(keep));
        const __mmask8 first = static_cast<__mmask8>((1u << count) - 1);
        put(k_l2 + kept, keep, first, term);
        if (spring) {
            put(spring + kept, keep, first, sq);
            put(nx + kept, keep, first, xq);
            put(ny + kept, keep, first, yq);
        }
        kept += count;
    }
    return q;
}

// The terms of pairs [lo, hi) of a contact law of constant normal stiffness kn (the linear law's)
// in an open or periodic-box cell, 8 at a time: the scalar loop's image, test and products lane
// by lane (k l^2 = kn d^2, the normal
// b / |b|). A group whose image needs Cell's full form goes to `scalar`. Returns the first
// pair left over (fewer than 8).
template <CellKind K, class Scalar>
std::size_t linear_pair_terms8(const World& world, double stiffness, std::size_t lo, std::size_t hi, double* __restrict k_l2,
                               double* __restrict spring_k_l2, double* __restrict nx, double* __restrict ny,
                               Scalar&& scalar) {
    using namespace avx512;
    const kernels::CellImage8<K> image(world.cell);
    const Vec2* x = world.disks.position.data();
    const double* radius = world.disks.radius.data();
    const std::int32_t* pi = world.pairs.i.data();
    const std::int32_t* pj = world.pairs.j.data();
    const __m512d kn = _mm512_set1_pd(stiffness);
    std::size_t k = lo;
    for (; k + 8 <= hi; k += 8) {
        const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pi + k));
        const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pj + k));
        const FirstDisks8 first(vi, world.disks.size());
        __m512d xi, yi, xj, yj;
        first(x, xi, yi);
        load_positions8(x, pj + k, xj, yj);
        __m512d bx = _mm512_sub_pd(xj, xi), by = _mm512_sub_pd(yj, yi);
        if (!image.apply(bx, by)) [[unlikely]] {
            scalar(k, k + 8);
            continue;
        }
        const __m512d rs = _mm512_add_pd(first(radius), gather8(vj, radius));
        const __m512d d2 = _mm512_add_pd(_mm512_mul_pd(bx, bx), _mm512_mul_pd(by, by));
        const __mmask8 touch = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);
        const __m512d term = kernels::linear_contact_term<lanes::Lanes8>(kn, d2, rs).v;
        _mm512_storeu_pd(k_l2 + k, term);
        if (spring_k_l2) {
            const __m512d norm = sqrt8(d2);
            _mm512_storeu_pd(spring_k_l2 + k, term);
            _mm512_storeu_pd(nx + k, _mm512_maskz_div_pd(touch, bx, norm));
            _mm512_storeu_pd(ny + k, _mm512_maskz_div_pd(touch, by, norm));
        }
    }
    return k;
}

// The terms of bonds [lo, hi) 8 at a time where all 8 are Trent bonds under the linear damage
// law (`linear`, per material): the scalar loop's factor (linear_damage_at: damage_factors'
// value) and products lane by lane, and for the components their normals. Other groups, and
// those whose image needs Cell's full form, go to `scalar`. Returns the first bond left over.
template <CellKind K, class Scalar>
std::size_t linear_bond_terms8(const World& world, const std::vector<std::uint8_t>& linear, std::size_t lo,
                               std::size_t hi, double* __restrict k_l2, double* __restrict spring_k_l2,
                               double* __restrict nx, double* __restrict ny, Scalar&& scalar) {
    using namespace avx512;
    using lanes::Lanes8;
    const kernels::CellImage8<K> image(world.cell);
    const auto& bd = world.bonds;
    const Vec2* x = world.disks.position.data();
    std::size_t k = lo;
    for (; k + 8 <= hi; k += 8) {
        bool all_linear = true;
        for (std::size_t l = 0; l < 8; ++l) all_linear = all_linear && linear[static_cast<std::size_t>(bd.material[k + l])];
        if (!all_linear) {
            scalar(k, k + 8);
            continue;
        }
        const Lanes8 factor = trent::linear_damage_at<Lanes8>(_mm512_loadu_pd(bd.alpha.data() + k),
                                                              _mm512_loadu_pd(bd.beta.data() + k));
        const Lanes8 rest = _mm512_loadu_pd(bd.rest_length.data() + k);
        const Lanes8 term = Lanes8(_mm512_loadu_pd(bd.kn0.data() + k)) * factor * rest * rest;
        if (!spring_k_l2) {
            _mm512_storeu_pd(k_l2 + k, term);
            continue;
        }
        __m512d xi, yi, xj, yj;
        load_positions8(x, bd.i.data() + k, xi, yi);
        load_positions8(x, bd.j.data() + k, xj, yj);
        __m512d bx = _mm512_sub_pd(xj, xi), by = _mm512_sub_pd(yj, yi);
        if (!image.apply(bx, by)) [[unlikely]] {
            scalar(k, k + 8);
            continue;
        }
        _mm512_storeu_pd(k_l2 + k, term);
        const __m512d d2 = _mm512_add_pd(_mm512_mul_pd(bx, bx), _mm512_mul_pd(by, by));
        const __mmask8 has_normal = _mm512_cmp_pd_mask(d2, _mm512_setzero_pd(), _CMP_GT_OQ);
        const __m512d norm = sqrt8(d2);
        _mm512_storeu_pd(spring_k_l2 + k, _mm512_maskz_mov_pd(has_normal, term));
        _mm512_storeu_pd(nx + k, _mm512_maskz_div_pd(has_normal, bx, norm));
        _mm512_storeu_pd(ny + k, _mm512_maskz_div_pd(has_normal, by, norm));
    }
    return k;
}

/// The pairs [lo, hi) through linear_pair_terms8 where the law's normal stiffness is a constant
/// (constant_normal_stiffness) and the cell open or a periodic box: returns the first pair left
/// to the scalar loop `scalar`.
template <class Scalar>
std::size_t plant_pair_terms(const World& world, std::size_t lo, std::size_t hi, double* k_l2, double* spring_k_l2,
                             double* nx, double* ny, Scalar&& scalar) {
    const std::optional<double> k = constant_normal_stiffness(world.disk_material);
    if (!k) return lo;
    if (world.cell.kind() == CellKind::periodic_box)
        return linear_pair_terms8<CellKind::periodic_box>(world, *k, lo, hi, k_l2, spring_k_l2, nx, ny, scalar);
    if (world.cell.kind() == CellKind::open)
        return linear_pair_terms8<CellKind::open>(world, *k, lo, hi, k_l2, spring_k_l2, nx, ny, scalar);
    return lo;
}

/// The bonds [lo, hi) through linear_bond_terms8 where the cell is open or a periodic box (the
/// arrays from bond 0): returns the first bond left to the scalar loop `scalar`.
template <class Scalar>
std::size_t plant_bond_terms(const World& world, const std::vector<std::uint8_t>& linear, std::size_t lo,
                             std::size_t hi, double* k_l2, double* spring_k_l2, double* nx, double* ny,
                             Scalar&& scalar) {
    if (world.cell.kind() == CellKind::periodic_box)
        return linear_bond_terms8<CellKind::periodic_box>(world, linear, lo, hi, k_l2, spring_k_l2, nx, ny, scalar);
    if (world.cell.kind() == CellKind::open)
        return linear_bond_terms8<CellKind::open>(world, linear, lo, hi, k_l2, spring_k_l2, nx, ny, scalar);
    return lo;
}

}  // namespace dembond::simd
