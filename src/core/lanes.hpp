// The lane types over which each contact, bond and integration law is written once
// (docs/adding-a-law.md, "Vector kernels"): a law is a function template over a lane type L,
// instantiated with L = double by the scalar loops (the reference path's and the fast path's)
// and with L = Lanes8 (8 doubles in an AVX-512 register) by the vector kernels, which load,
// stage and store around it (kernels_avx512.hpp).
//
// Every operation here gives each lane the bits that the scalar expression gives one double,
// so that one template yields the scalar bits on both: +, -, *, / and sqrt are correctly
// rounded in both forms, and nothing fuses a multiply with an add (the library is built with
// -ffp-contract=off, and none is written here); negation, abs and copysign work on the sign
// bit as the scalar ones do; each comparison uses the ordered predicate of its C++ operator
// (unordered for !=), so a NaN lane compares as a NaN double does; select(c, a, b) is c ? a : b
// for every lane; max and min are std::max and std::min, argument order, NaN and signed zeros
// included. A law therefore writes a data-dependent choice as select(c, a, b), which computes
// both sides: where a side could trap or be costly in scalar code, the law keeps the branch in
// its scalar caller instead (see bond_dashpots in kernels.hpp).
//
// Building blocks for generic code: lanes::select, choose, sqrt, abs, copysign, max, min,
// sign, and the arithmetic and comparison operators; a double converts to any lane type (every
// lane equal).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "core/avx512.hpp"

namespace dembond::lanes {

// ---- the scalar lane: double, with bool as its mask ---------------------------------------

/// c ? a : b without a branch (the outcome of a contact's tests is data, not predictable).
inline double select(bool c, double a, double b) {
    const std::uint64_t mask = 0 - static_cast<std::uint64_t>(c);
    return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) | (std::bit_cast<std::uint64_t>(b) & ~mask));
}
/// c ? a : b where the test is predictable (the same way for most items, step after step): the
/// scalar form may branch; the vector forms are select.
inline double choose(bool c, double a, double b) { return c ? a : b; }
inline double sqrt(double v) { return std::sqrt(v); }
inline double abs(double v) { return std::abs(v); }
inline double copysign(double mag, double sign) { return std::copysign(mag, sign); }
inline double max(double a, double b) { return std::max(a, b); }
inline double min(double a, double b) { return std::min(a, b); }
/// The sign of v as a factor: +1, -1, or 0 for +-0 and NaN.
inline double sign(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }
/// Whether every lane's mask is set (a loop over lanes ends when all are done).
inline bool all(bool c) { return c; }


#if DEMBOND_AVX512

// ---- 8 doubles in a zmm register, an __mmask8 as their mask -------------------------------

struct Mask8 {
    __mmask8 bits;
    friend Mask8 operator&(Mask8 a, Mask8 b) { return {static_cast<__mmask8>(a.bits & b.bits)}; }
    friend Mask8 operator|(Mask8 a, Mask8 b) { return {static_cast<__mmask8>(a.bits | b.bits)}; }
    friend Mask8 operator!(Mask8 a) { return {static_cast<__mmask8>(~a.bits)}; }
};

struct Lanes8 {
    __m512d v;
    Lanes8() : v(_mm512_setzero_pd()) {}
    Lanes8(__m512d r) : v(r) {}                   // NOLINT: a register is a lane value
    Lanes8(double s) : v(_mm512_set1_pd(s)) {}    // NOLINT: a constant of the law, in every lane
    operator __m512d() const { return v; }        // NOLINT: back to the intrinsics of the kernels

    friend Lanes8 operator+(Lanes8 a, Lanes8 b) { return _mm512_add_pd(a.v, b.v); }
    friend Lanes8 operator-(Lanes8 a, Lanes8 b) { return _mm512_sub_pd(a.v, b.v); }
    friend Lanes8 operator*(Lanes8 a, Lanes8 b) { return _mm512_mul_pd(a.v, b.v); }
    friend Lanes8 operator/(Lanes8 a, Lanes8 b) { return _mm512_div_pd(a.v, b.v); }
    friend Lanes8 operator-(Lanes8 a) { return avx512::neg8(a.v); }
    Lanes8& operator+=(Lanes8 b) { return *this = *this + b; }
    Lanes8& operator-=(Lanes8 b) { return *this = *this - b; }

    friend Mask8 operator<(Lanes8 a, Lanes8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ)}; }
    friend Mask8 operator<=(Lanes8 a, Lanes8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ)}; }
    friend Mask8 operator>(Lanes8 a, Lanes8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)}; }
    friend Mask8 operator>=(Lanes8 a, Lanes8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ)}; }
    friend Mask8 operator==(Lanes8 a, Lanes8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_EQ_OQ)}; }
    friend Mask8 operator!=(Lanes8 a, Lanes8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_NEQ_UQ)}; }
};

inline Lanes8 select(Mask8 c, Lanes8 a, Lanes8 b) { return _mm512_mask_mov_pd(b.v, c.bits, a.v); }
inline bool all(Mask8 c) { return c.bits == __mmask8(0xFF); }
inline Lanes8 choose(Mask8 c, Lanes8 a, Lanes8 b) { return select(c, a, b); }
inline Lanes8 sqrt(Lanes8 v) { return avx512::sqrt8(v.v); }
inline Lanes8 abs(Lanes8 v) { return avx512::abs8(v.v); }
inline Lanes8 copysign(Lanes8 mag, Lanes8 sign) { return avx512::copysign8(mag.v, sign.v); }
// std::max(a, b) is (a < b) ? b : a, and vmaxpd(x, y) is (x > y) ? x : y: so vmaxpd(b, a), which
// also keeps a where either is NaN and where both are zeros; likewise std::min(a, b) is
// (b < a) ? b : a = vminpd(b, a). (The masked forms: see gather8 in avx512.hpp.)
inline Lanes8 max(Lanes8 a, Lanes8 b) { return _mm512_maskz_max_pd(__mmask8(0xFF), b.v, a.v); }
inline Lanes8 min(Lanes8 a, Lanes8 b) { return _mm512_maskz_min_pd(__mmask8(0xFF), b.v, a.v); }
inline Lanes8 sign(Lanes8 v) {
    const Lanes8 zero;
    return select(v < zero, Lanes8(-1.0), select(v > zero, Lanes8(1.0), zero));
}

#endif  // DEMBOND_AVX512

// ---- hypot ------------------------------------------------------------------------------------
//
// sqrt(a^2 + b^2) without undue overflow or underflow, within an ulp: the square root of the
// sum of squares corrected by its rounding error, as in C. F. Borges, "An improved algorithm
// for hypot(a, b)" (2019), in the form without a fused multiply-add, with the magnitudes GNU
// libc (2.35 and later) takes that road for: the larger at most 2^511, the smaller at least
// 2^-459 and above 2^-54 of the larger. Those are std::hypot's bits operation for operation (the libc on x86-64 is built
// without fused multiply-adds), inline and for lanes: the library call was the largest single
// cost of a growing crack's root search (docs/performance.md). Elsewhere (a zero, a smaller one
// below 2^-54 of the larger, magnitudes outside that range, infinities and NaN) it gives what
// std::hypot gives there. tests/unit/engine/test_lanes.cpp compares the two.

/// The corrected root for ax >= ay > 0 in the range above (ax, ay: the larger and smaller magnitude).
template <class L>
inline L corrected_root(L ax, L ay) {
    const L two(2.0);
    const L h = sqrt(ax * ax + ay * ay);
    // the rounding error of h^2 against ax^2 + ay^2, in one of two forms (which one depends on
    // how close ay is to ax), then one Newton correction of the root
    const auto near = h <= two * ay;
    const L delta_near = h - ay, delta_far = h - ax;
    const L t1 = choose(near, ax * (two * delta_near - ax), two * delta_far * (ax - two * ay));
    const L t2 = choose(near, (delta_near - two * (ax - ay)) * delta_near,
                        (L(4.0) * delta_far - ay) * ay + delta_far * delta_far);
    return h - (t1 + t2) / (two * h);
}

inline double hypot(double a, double b) {
    const double x = std::abs(a), y = std::abs(b);
    const double ax = x < y ? y : x, ay = x < y ? x : y;
    if (!(ax <= 0x1p511) || !(ay >= 0x1p-459)) return std::hypot(a, b);  // scaled ranges, zeros, inf, NaN
    if (ay <= 0x1p-54 * ax) return ax + ay;  // ay^2 is below half an ulp of ax^2
    return corrected_root(ax, ay);
}

#if DEMBOND_AVX512
inline Lanes8 hypot(Lanes8 a, Lanes8 b) {
    const Lanes8 x = abs(a), y = abs(b);
    const Mask8 swap = x < y;
    const Lanes8 ax = select(swap, y, x), ay = select(swap, x, y);
    const Mask8 own = (ax <= Lanes8(0x1p511)) & (ay >= Lanes8(0x1p-459));
    Lanes8 r = select(ay <= Lanes8(0x1p-54) * ax, ax + ay, corrected_root(ax, ay));
    if (own.bits != 0xFF) [[unlikely]] {  // the library for the lanes outside the range
        alignas(64) double ra[8], aa[8], ba[8];
        _mm512_store_pd(ra, r.v);
        _mm512_store_pd(aa, a.v);
        _mm512_store_pd(ba, b.v);
        for (int l = 0; l < 8; ++l)
            if (!((own.bits >> l) & 1u)) ra[l] = std::hypot(aa[l], ba[l]);
        r = _mm512_load_pd(ra);
    }
    return r;
}
#endif

/// A two-dimensional vector of lanes (Vec2 for L = double): the geometry of 8 pairs at once.
template <class L>
struct LaneVec2 {
    L x, y;
    friend LaneVec2 operator+(LaneVec2 a, LaneVec2 b) { return {a.x + b.x, a.y + b.y}; }
    friend LaneVec2 operator-(LaneVec2 a, LaneVec2 b) { return {a.x - b.x, a.y - b.y}; }
    friend LaneVec2 operator*(LaneVec2 a, L s) { return {a.x * s, a.y * s}; }
    friend LaneVec2 operator/(LaneVec2 a, L s) { return {a.x / s, a.y / s}; }
    friend L dot(LaneVec2 a, LaneVec2 b) { return a.x * b.x + a.y * b.y; }  // as dembond::dot
    friend LaneVec2 perp(LaneVec2 a) { return {-a.y, a.x}; }               // as dembond::perp
};

}  // namespace dembond::lanes
