// The fast path's AVX-512 kernels: the touching test and the contact law of 8 pairs, the
// integration of 4 disks and the Trent bond law of 8 bonds. Each law's arithmetic is not
// written here: it is the lane template that the scalar kernels call too (kernels.hpp,
// contact/linear_contact.hpp, bond/trent_secant.hpp), instantiated with the AVX-512 lane types
// of lanes.hpp, so every lane has the scalar bits by construction. What this file adds is the
// loading, gathering and staging of 8 items, from the exact building blocks of avx512.hpp.
// What the kernels cannot do exactly (a short form of Cell that would fall back to its full
// form, a bond whose crack may grow) they leave to the scalar kernels. The forces and sums they
// stage are added in pair or bond order by their drivers (src/engine/fast/*_avx512.hpp).
#pragma once

#include "core/avx512.hpp"

#if DEMBOND_AVX512
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/kernels.hpp"
#include "bond/trent_secant.hpp"
#include "core/lanes.hpp"

namespace dembond::kernels {

using namespace avx512;
using lanes::LaneVec2;
using lanes::Lanes8;
using lanes::Mask8;

// ---- contacts, 8 pairs at a time (AVX-512) -------------------------------------------------
//
// Pass 1 of contact_range and touching_pair for 8 pairs at a time: pass 1's test is written
// here with the same IEEE operations (no fused multiply-adds: -ffp-contract=off), and pass 2
// instantiates touching_pair's lane templates (contact_geometry, contact_rates, linear_contact_law,
// pair_response) with Lanes8, so every lane's result has the scalar loop's bits. Where a
// short form of Cell would fall back to its full form (a zero component, see cell.hpp) the
// group of 8 is redone by the scalar code.
// Only the force and sum accumulation stays scalar, in pair order (fast_path.hpp).

struct ContactStage {
    static constexpr std::size_t kChunk = 256;
    // touching pairs of a chunk, compressed (8 lanes of slack for whole-vector stores)
    alignas(64) std::int32_t k[kChunk + 8], i[kChunk + 8], j[kChunk + 8];
    alignas(64) double bx[kChunk + 8], by[kChunk + 8], d2[kChunk + 8], ri[kChunk + 8], rj[kChunk + 8];
    // their results
    alignas(64) double fx[kChunk], fy[kChunk], mi[kChunk], mj[kChunk], history[kChunk];
    alignas(64) double sxx[kChunk], sxy[kChunk], syx[kChunk], syy[kChunk];
    alignas(64) double dis1[kChunk], fric[kChunk], dis2[kChunk];
};

// plus_gradient(zero_L, r, L, b) for 8 pairs or bonds: r + L b, with L b left out where L = 0
// and no component of r is zero.
inline LaneVec2<Lanes8> plus_gradient8(bool zero_L, const Mat2& L, LaneVec2<Lanes8> r, LaneVec2<Lanes8> b) {
    const Lanes8 gx = r.x + (Lanes8(L.xx) * b.x + Lanes8(L.xy) * b.y);
    const Lanes8 gy = r.y + (Lanes8(L.yx) * b.x + Lanes8(L.yy) * b.y);
    const Mask8 full{zero_L ? static_cast<__mmask8>(zero_lanes(r.x) | zero_lanes(r.y)) : __mmask8(0xFF)};
    return {lanes::select(full, gx, r.x), lanes::select(full, gy, r.y)};
}

// The minimum image of 8 branch vectors in an open or periodic-box cell, with the operations
// of Cell::minimum_image_as<K>. A lane with a zero component is one for which Cell's short
// form would fall back to its full form: apply_lanes() returns the other lanes (a kernel declines
// those), apply() whether there are none (else the caller redoes the group with the scalar
// code).
template <CellKind K>
class CellImage8 {
    static_assert(K == CellKind::open || K == CellKind::periodic_box);

public:
    explicit CellImage8(const Cell& cell)
        : hxx_(_mm512_set1_pd(cell.h().xx)), hyy_(_mm512_set1_pd(cell.h().yy)),
          ixx_(_mm512_set1_pd(cell.h_inverse().xx)), iyy_(_mm512_set1_pd(cell.h_inverse().yy)) {}
    __mmask8 apply_lanes(__m512d& bx, __m512d& by) const {
        if constexpr (K == CellKind::periodic_box) {
            const __m512d half = _mm512_set1_pd(0.5);
            __m512d sx = _mm512_mul_pd(ixx_, bx), sy = _mm512_mul_pd(iyy_, by);
            sx = _mm512_sub_pd(sx, floor8(_mm512_add_pd(sx, half)));
            sy = _mm512_sub_pd(sy, floor8(_mm512_add_pd(sy, half)));
            bx = _mm512_mul_pd(hxx_, sx);
            by = _mm512_mul_pd(hyy_, sy);
            return static_cast<__mmask8>(~(zero_lanes(bx) | zero_lanes(by)));
        }
        return __mmask8(0xFF);
    }
    bool apply(__m512d& bx, __m512d& by) const { return apply_lanes(bx, by) == __mmask8(0xFF); }

private:
    __m512d hxx_, hyy_, ixx_, iyy_;
};

// Pass 1 over the candidate pairs [c0, c1): which touch, their branch vectors; the others
// forget their history. Returns the number of touching pairs written to st.
template <CellKind K>
std::size_t touching_pass_avx512(const ContactSetup& s, std::size_t c0, std::size_t c1, double* __restrict history,
                                 ContactStage& st) {
    const CellImage8<K> image(s.cell);
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    std::size_t m = 0;
    std::size_t k = c0;
    // the scalar pass for pairs [a, b) (tail, and the groups with a zero image component)
    auto scalar = [&](std::size_t a, std::size_t b) {
        for (std::size_t q = a; q < b; ++q) {
            const std::int32_t i = s.pi[q], j = s.pj[q];
            const Vec2 bv = s.cell.minimum_image_as<K>(s.x[j] - s.x[i]);
            const double dist2 = norm2(bv);
            const bool touch = !(dist2 >= (s.r[i] + s.r[j]) * (s.r[i] + s.r[j]));
            if (s.plant_k_l2) s.plant_k_l2[q] = linear_contact_term(s.plant_kn, dist2, s.r[i] + s.r[j]);
            st.k[m] = static_cast<std::int32_t>(q);
            st.i[m] = i;
            st.j[m] = j;
            st.bx[m] = bv.x;
            st.by[m] = bv.y;
            st.d2[m] = dist2;
            st.ri[m] = s.r[i];
            st.rj[m] = s.r[j];
            m += touch ? 1 : 0;
            history[q] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(history[q]) &
                                               (0 - static_cast<std::uint64_t>(touch)));
        }
    };
    for (; k + 8 <= c1; k += 8) {
        const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.pi + k));
        const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.pj + k));
        const FirstDisks8 first(vi, s.n);
        __m512d xi, yi, xj, yj;
        first(s.x, xi, yi);
        const __m512d ri = first(s.r);
        load_positions8(s.x, s.pj + k, xj, yj);
        __m512d bx = _mm512_sub_pd(xj, xi), by = _mm512_sub_pd(yj, yi);
        if (!image.apply(bx, by)) [[unlikely]] {
            scalar(k, k + 8);
            continue;
        }
        const __m512d rj = gather8(vj, s.r);
        const __m512d rsum = _mm512_add_pd(ri, rj);
        const __m512d d2 = _mm512_add_pd(_mm512_mul_pd(bx, bx), _mm512_mul_pd(by, by));
        const __mmask8 touch = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(rsum, rsum), _CMP_NGE_UQ);
        _mm512_storeu_pd(history + k, _mm512_maskz_mov_pd(touch, _mm512_loadu_pd(history + k)));
        if (s.plant_k_l2)
            _mm512_storeu_pd(s.plant_k_l2 + k, linear_contact_term<Lanes8>(s.plant_kn, d2, rsum).v);
        const __m256i kk = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lane);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(st.k + m), _mm256_maskz_compress_epi32(touch, kk));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(st.i + m), _mm256_maskz_compress_epi32(touch, vi));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(st.j + m), _mm256_maskz_compress_epi32(touch, vj));
        _mm512_storeu_pd(st.bx + m, _mm512_maskz_compress_pd(touch, bx));
        _mm512_storeu_pd(st.by + m, _mm512_maskz_compress_pd(touch, by));
        _mm512_storeu_pd(st.d2 + m, _mm512_maskz_compress_pd(touch, d2));
        _mm512_storeu_pd(st.ri + m, _mm512_maskz_compress_pd(touch, ri));
        _mm512_storeu_pd(st.rj + m, _mm512_maskz_compress_pd(touch, rj));
        m += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(touch)));
    }
    scalar(k, c1);
    return m;
}

// Pass 2 for the m staged touching pairs of the linear law (LinearContact::kAvx512Kernel):
// touching_pair's lane templates with Lanes8 give the forces, moments, new histories and
// energy terms; they and the stress products go to st.
template <bool kEnergy>
void touching_law_avx512(const ContactSetup& s, const LinearContact::Pass& law, std::size_t m,
                         const double* __restrict history, ContactStage& st) {
    const double* vs = &s.v[0].x;
    const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
    const Lanes8 dt = s.dt;
    const Lanes8 cn_u = law.fixed ? law.cn : 0.0;
    const Lanes8 cs_u = law.fixed ? law.cs : 0.0;
    const bool per_pair_damping = law.damped && !law.fixed;
    for (std::size_t q0 = 0; q0 < m; q0 += 8) {
        const __mmask8 live = m - q0 >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << (m - q0)) - 1u);
        const __m256i vi = _mm256_maskz_loadu_epi32(live, st.i + q0), vj = _mm256_maskz_loadu_epi32(live, st.j + q0);
        const __m256i vk = _mm256_maskz_loadu_epi32(live, st.k + q0);
        const __m512d bx = _mm512_maskz_loadu_pd(live, st.bx + q0), by = _mm512_maskz_loadu_pd(live, st.by + q0);
        const __m512d d2 = _mm512_maskz_loadu_pd(live, st.d2 + q0);
        const __m512d ri = _mm512_maskz_loadu_pd(live, st.ri + q0), rj = _mm512_maskz_loadu_pd(live, st.rj + q0);
        const __m512d hist = _mm512_mask_i32gather_pd(zero, live, vk, history, 8);
        __m512d vix, viy, vjx, vjy, wi, wj;
        if (live == __mmask8(0xFF)) [[likely]] {
            const FirstDisks8 first(vi, s.n);
            first(s.v, vix, viy);
            wi = first(s.w);
            load_positions8(s.v, st.j + q0, vjx, vjy);
            wj = gather8(vj, s.w);
        } else {
            const __m256i i2 = _mm256_slli_epi32(vi, 1), j2 = _mm256_slli_epi32(vj, 1);
            vix = _mm512_mask_i32gather_pd(zero, live, i2, vs, 8);
            viy = _mm512_mask_i32gather_pd(zero, live, i2, vs + 1, 8);
            vjx = _mm512_mask_i32gather_pd(zero, live, j2, vs, 8);
            vjy = _mm512_mask_i32gather_pd(zero, live, j2, vs + 1, 8);
            wi = _mm512_mask_i32gather_pd(zero, live, vi, s.w, 8);
            wj = _mm512_mask_i32gather_pd(zero, live, vj, s.w, 8);
        }

        PairKinematicsOf<Lanes8> q = contact_geometry<Lanes8>({bx, by}, d2, _mm512_add_pd(ri, rj), ri, rj);
        contact_rates<Lanes8>(q, plus_gradient8(s.zero_L, s.L, {Lanes8(vjx) - vix, Lanes8(vjy) - viy}, {bx, by}), wi, wj);
        Lanes8 cn = cn_u, cs = cs_u;
        if (per_pair_damping)
            LinearContact::dashpots<Lanes8>(law,
                                            Lanes8(_mm512_mask_i32gather_pd(one, live, vi, s.im, 8)) +
                                                Lanes8(_mm512_mask_i32gather_pd(one, live, vj, s.im, 8)),
                                            cn, cs);
        Lanes8 new_hist = hist;
        ContactDissipationOf<Lanes8> energy;
        const ContactForceOf<Lanes8> cf =
            linear_contact_law<kEnergy, Lanes8>(law.law, q.overlap, q.vn, q.vt, cn, cs, dt, new_hist, energy);
        if constexpr (kEnergy) {
            _mm512_mask_storeu_pd(st.dis1 + q0, live, energy.normal_dashpot);
            _mm512_mask_storeu_pd(st.fric + q0, live, energy.friction);
            _mm512_mask_storeu_pd(st.dis2 + q0, live, energy.shear_dashpot);
        }
        const PairResponseOf<Lanes8> r = pair_response(q, cf);
        _mm512_mask_storeu_pd(st.fx + q0, live, r.fj.x);
        _mm512_mask_storeu_pd(st.fy + q0, live, r.fj.y);
        _mm512_mask_storeu_pd(st.mi + q0, live, r.mi);
        _mm512_mask_storeu_pd(st.mj + q0, live, r.mj);
        _mm512_mask_storeu_pd(st.history + q0, live, new_hist);
        // outer(b, -f)
        const __m512d nfx = neg8(r.fj.x), nfy = neg8(r.fj.y);
        _mm512_mask_storeu_pd(st.sxx + q0, live, _mm512_mul_pd(bx, nfx));
        _mm512_mask_storeu_pd(st.sxy + q0, live, _mm512_mul_pd(bx, nfy));
        _mm512_mask_storeu_pd(st.syx + q0, live, _mm512_mul_pd(by, nfx));
        _mm512_mask_storeu_pd(st.syy + q0, live, _mm512_mul_pd(by, nfy));
    }
}

// The integration of the 4 disks [k, k + 4) in a rectangular cell of kind K, without gravity
// or a prescribed disk, in zmm registers holding 4 Vec2 (x, y, x, y, ...): integrate_range's
// operations lane by lane. kDamped: with Cundall's local damping (a.alpha > 0), whose work per
// disk goes to damping_terms[0..3] for the caller to add in disk order, as the scalar loop
// does; else the plain update. Stores nothing and returns false where a short form of Cell
// would fall back to its full form, or a mass is not finite and positive (the scalar loop
// then does these disks).
template <CellKind K, bool kTrack, bool kDamped = false>
inline bool integrate4_avx512(const IntegrateArgs& a, std::size_t k, IntegrateOut& out, __m512d& max_move2,
                              double* damping_terms = nullptr) {
    const __m512i dup = _mm512_setr_epi64(0, 0, 1, 1, 2, 2, 3, 3);
    auto spread = [&](__m256d v4) { return _mm512_maskz_permutexvar_pd(__mmask8(0xFF), dup, _mm512_castpd256_pd512(v4)); };
    // lanes of disks with a zero component
    auto disks_with_zero = [](__mmask8 lanes) {
        const unsigned m = lanes;
        return static_cast<__mmask8>(m | ((m & 0x55u) << 1) | ((m & 0xAAu) >> 1));
    };
    const __m256d im4 = _mm256_loadu_pd(a.im + k);
    const __m256d mass_ok = _mm256_and_pd(_mm256_cmp_pd(im4, _mm256_set1_pd(1e-300), _CMP_GT_OQ),
                                          _mm256_cmp_pd(im4, _mm256_set1_pd(1e300), _CMP_LT_OQ));
    if (_mm256_movemask_pd(mass_ok) != 0xF) return false;
    const Cell& cell = a.cell;
    const __m512d h = _mm512_setr_pd(cell.h().xx, cell.h().yy, cell.h().xx, cell.h().yy, cell.h().xx, cell.h().yy,
                                     cell.h().xx, cell.h().yy);
    const __m512d hi = _mm512_setr_pd(cell.h_inverse().xx, cell.h_inverse().yy, cell.h_inverse().xx,
                                      cell.h_inverse().yy, cell.h_inverse().xx, cell.h_inverse().yy,
                                      cell.h_inverse().xx, cell.h_inverse().yy);
    const __m512d dt = _mm512_set1_pd(a.dt);
    const __m256d dt4 = _mm256_set1_pd(a.dt);
    const __m512d zero = _mm512_setzero_pd();
    __m512d fk = _mm512_add_pd(_mm512_loadu_pd(&a.f[k].x), zero);  // f + g m with g m = +0
    __m256d mom = _mm256_loadu_pd(a.mo + k);
    const __m512d v0 = _mm512_loadu_pd(&a.v[k].x);
    const __m256d w0 = _mm256_loadu_pd(a.w + k);
    // The spins of the 4 disks go through the lane templates in the low half of a Lanes8 (the
    // high half zero, its results unused). The masked forms with an explicit source: GCC 12
    // warns about the undefined one of the plain cast, insert and extract.
    auto wide = [](__m256d four) {
        return Lanes8(_mm512_maskz_insertf64x4(__mmask8(0xFF), _mm512_setzero_pd(), four, 0));
    };
    auto low = [](Lanes8 eight) { return _mm512_mask_extractf64x4_pd(_mm256_setzero_pd(), __mmask8(0xF), eight, 0); };
    [[maybe_unused]] __m512d fd;
    [[maybe_unused]] __m256d md;
    if constexpr (kDamped) {  // local_damping per component and of the spin
        fd = local_damping<Lanes8>(a.alpha, fk, v0);
        md = low(local_damping<Lanes8>(a.alpha, wide(mom), wide(w0)));
        fk = _mm512_add_pd(fk, fd);
        mom = _mm256_add_pd(mom, md);
    }
    const __m512d v = velocity_step<Lanes8>(v0, fk, dt, spread(im4));
    const __m256d w = low(spin_step<Lanes8>(wide(w0), wide(mom), dt, wide(_mm256_loadu_pd(a.ii + k))));
    if constexpr (kDamped) {  // damping_work per disk, from the powers of its components
        const __m512d power = damping_power<Lanes8>(fd, v0, v);
        // the x (even) and y (odd) lanes' powers of the 4 disks, in the low half
        const Lanes8 power_x = _mm512_maskz_permutexvar_pd(__mmask8(0xFF), _mm512_setr_epi64(0, 2, 4, 6, 0, 2, 4, 6), power);
        const Lanes8 power_y = _mm512_maskz_permutexvar_pd(__mmask8(0xFF), _mm512_setr_epi64(1, 3, 5, 7, 1, 3, 5, 7), power);
        const Lanes8 power_spin = damping_spin_power<Lanes8>(wide(md), wide(w0), wide(w));
        _mm256_storeu_pd(damping_terms, low(damping_work<Lanes8>(power_x, power_y, power_spin, dt)));
    }
    const __m512d x = _mm512_loadu_pd(&a.x[k].x);
    // plus_gradient(zero_L, v, L, x): L x = (xx x + xy y, yx x + yy y)
    const Mat2& L = a.L;
    const __m512d l_diag = _mm512_setr_pd(L.xx, L.yy, L.xx, L.yy, L.xx, L.yy, L.xx, L.yy);
    const __m512d l_off = _mm512_setr_pd(L.xy, L.yx, L.xy, L.yx, L.xy, L.yx, L.xy, L.yx);
    const __m512d x_swapped = _mm512_maskz_permute_pd(__mmask8(0xFF), x, 0x55);
    const __m512d with_gradient = _mm512_add_pd(v, _mm512_add_pd(_mm512_mul_pd(l_diag, x), _mm512_mul_pd(l_off, x_swapped)));
    const __mmask8 full = is_zero(L) ? disks_with_zero(zero_lanes(v)) : __mmask8(0xFF);
    __m512d xn = _mm512_add_pd(x, _mm512_mul_pd(_mm512_mask_mov_pd(v, full, with_gradient), dt));
    if constexpr (K == CellKind::periodic_box) {  // wrap_as
        __m512d sw = _mm512_mul_pd(hi, xn);
        sw = _mm512_sub_pd(sw, floor8(sw));
        xn = _mm512_mul_pd(h, sw);
        if (zero_lanes(xn)) return false;
    }
    if constexpr (kTrack) {  // NeighborList::displacement2: the image of x - cartesian(ref)
        const __m512d c = _mm512_mul_pd(h, _mm512_loadu_pd(&a.ref[k].x));
        if (zero_lanes(c)) return false;
        __m512d d = _mm512_sub_pd(xn, c);
        if constexpr (K == CellKind::periodic_box) {
            __m512d sd = _mm512_mul_pd(hi, d);
            sd = _mm512_sub_pd(sd, floor8(_mm512_add_pd(sd, _mm512_set1_pd(0.5))));
            d = _mm512_mul_pd(h, sd);
            if (zero_lanes(d)) return false;
        }
        const __m512d sq = _mm512_mul_pd(d, d);
        const __m512d d2 = _mm512_add_pd(sq, _mm512_maskz_permute_pd(__mmask8(0xFF), sq, 0x55));  // x^2 + y^2 in both lanes
        max_move2 = _mm512_maskz_max_pd(__mmask8(0xFF), d2, max_move2);      // NaN: keeps the old maximum
    }
    out.nonuniform += static_cast<std::size_t>(
        std::popcount(static_cast<unsigned>(_mm256_cmp_pd_mask(im4, _mm256_set1_pd(a.im0), _CMP_NEQ_UQ))));
    _mm512_storeu_pd(&a.v[k].x, v);
    _mm256_storeu_pd(a.w + k, w);
    _mm256_storeu_pd(a.th + k, _mm256_add_pd(_mm256_loadu_pd(a.th + k), _mm256_mul_pd(w, dt4)));
    _mm512_storeu_pd(&a.x[k].x, xn);
    return true;
}

// ---- bonds, 8 at a time (AVX-512) ----------------------------------------------------------
//
// The bonds of evaluate_bond whose crack does not grow in this step, 8 at a time: Trent
// bonds intact (beta <= 0, under either damage law) or cracked with the linear damage law
// (eq. 2), unbreakable, or breakable and below the criterion of eq. 5 as
// update_trent_bond_fast (bond_fast.hpp) decides it: a cracked bond whose settled criterion
// (trent::settle_criterion) is surely below its strength, an intact one that
// trent::intact_holds. Its lane templates (bond_geometry, bond_rates, trent::secant_law, the
// criterion's, bond_dashpots, bond_response) with Lanes8, the dashpots kept where zeta > 0.
// The kernel declines single lanes, not the group: it leaves to evaluate_bond a crack under
// the exact damage law (whose factors come from the memo), a linear bond, a bond with
// beta >= alpha or a NaN in beta or alpha, a crack that grows or breaks, a criterion that hypot
// must decide, a loaded width h <= 0, an intact breakable bond with non-finite stresses or
// 1 + nu <= 0, and a zero component of the periodic cell's short form (which would fall back
// to its full form). Such a lane's bit is clear in the returned mask and it stores nothing;
// the bond loop evaluates it in order. The owner's state updates of the other lanes are
// stored here; their forces and sums go to a stage that the bond loop adds in bond order.

struct BondStage {
    static constexpr std::size_t kChunk = 256;
    alignas(64) double fx[kChunk], fy[kChunk], mi[kChunk], mj[kChunk], dissipated[kChunk];
    alignas(64) double sxx[kChunk], sxy[kChunk], syx[kChunk], syy[kChunk];
    __mmask8 done[kChunk / 8];  // group g: the lanes (bonds 8 g + l) evaluated here
};

// Per bond material, for lane-wise lookups (filled by FastPath from the materials: a linear
// bond material has trent = 0 and the Trent fields unused).
struct BondMaterialLanes {
    std::vector<std::int32_t> trent, breakable;
    std::vector<std::int32_t> linear_damage, ligament, nu_valid;  // damage_law, stress_measure, 1 + nu > 0
    std::vector<double> zeta;
    std::vector<double> shear_divisor, griffith_numerator, griffith_denominator, crack_friction;  // trent::CriterionConstants
};

// The per-material lanes of the bond materials and their flags, by material index, into ml
// (its arrays refilled in place: FastPath::set_up calls this every force evaluation, and
// allocates nothing then: docs/performance.md); bond_material_lanes
// returns a new one (the kernel's test, test_bond_kernel.cpp).
inline void fill_bond_material_lanes(BondMaterialLanes& ml, const std::vector<BondMaterial>& materials,
                                     const std::vector<MaterialFlags>& flags) {
    for (auto* v : {&ml.trent, &ml.breakable, &ml.linear_damage, &ml.ligament, &ml.nu_valid}) v->clear();
    for (auto* v : {&ml.zeta, &ml.shear_divisor, &ml.griffith_numerator, &ml.griffith_denominator, &ml.crack_friction})
        v->clear();
    for (std::size_t q = 0; q < materials.size(); ++q) {
        const MaterialFlags& f = flags[q];
        ml.trent.push_back(f.trent ? 1 : 0);
        ml.breakable.push_back(f.breakable ? 1 : 0);
        ml.zeta.push_back(f.zeta);
        const TrentCement* cement = visit_bond_law(
            materials[q], [](const TrentCement& c) { return &c; },
            [](const LinearBondSprings&) -> const TrentCement* { return nullptr; });
        const trent::CriterionConstants k = cement ? trent::criterion_constants(*cement) : trent::CriterionConstants{};
        ml.linear_damage.push_back(cement && cement->damage_law == DamageLaw::linear ? 1 : 0);
        ml.ligament.push_back(cement && cement->stress_measure == BondStressMeasure::ligament ? 1 : 0);
        ml.nu_valid.push_back(cement && 1.0 + cement->nu > 0.0 ? 1 : 0);
        ml.shear_divisor.push_back(k.shear_divisor);
        ml.griffith_numerator.push_back(k.griffith_numerator);
        ml.griffith_denominator.push_back(k.griffith_denominator);
        ml.crack_friction.push_back(k.crack_friction);
    }
}

inline BondMaterialLanes bond_material_lanes(const std::vector<BondMaterial>& materials,
                                             const std::vector<MaterialFlags>& flags) {
    BondMaterialLanes ml;
    fill_bond_material_lanes(ml, materials, flags);
    return ml;
}

// Returns the lanes it evaluated (bit l: bond k + l); it stores nothing for the others.
template <CellKind K>
__mmask8 bonds8_avx512(const BondSetup& s, const BondMaterialLanes& ml, std::size_t n, std::size_t k, BondStage& st,
                       std::size_t q) {
    static_assert(K == CellKind::open || K == CellKind::periodic_box);
    const __m512d zero = _mm512_setzero_pd();
    const __m256i mat = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.material + k));
    // with one material (the material indices are all 0) its flags need no lookup
    const bool single = ml.trent.size() == 1;
    const auto flag = [&](const std::vector<std::int32_t>& per_material) -> __mmask8 {
        const __m256i v = single ? _mm256_set1_epi32(per_material[0])
                                 : _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), __mmask8(0xFF), mat,
                                                                per_material.data(), 4);
        return _mm256_test_epi32_mask(v, v);
    };
    const auto value = [&](const std::vector<double>& per_material) -> Lanes8 {
        return single ? _mm512_set1_pd(per_material[0])
                      : _mm512_mask_i32gather_pd(zero, __mmask8(0xFF), mat, per_material.data(), 8);
    };
    const __m256i brk_bond = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(s.breakable + k)));
    const Lanes8 beta = _mm512_loadu_pd(s.beta + k), alpha = _mm512_loadu_pd(s.alpha + k);
    const __mmask8 breakable = flag(ml.breakable) & _mm256_test_epi32_mask(brk_bond, brk_bond);
    const Mask8 intact = beta <= Lanes8(zero);
    __mmask8 done = flag(ml.trent) & (intact.bits | flag(ml.linear_damage)) & (beta < alpha).bits;
    if (!done) return done;

    const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.i + k));
    const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.j + k));
    const FirstDisks8 first(vi, n);
    __m512d xi, yi, xj, yj;
    first(s.x, xi, yi);
    load_positions8(s.x, s.j + k, xj, yj);
    __m512d bx = _mm512_sub_pd(xj, xi), by = _mm512_sub_pd(yj, yi);
    done &= CellImage8<K>(s.cell).apply_lanes(bx, by);
    const Lanes8 dt = s.dt;
    const Lanes8 ri = first(s.disk_radius), rj = gather8(vj, s.disk_radius);
    __m512d vix, viy, vjx, vjy;
    first(s.v, vix, viy);
    load_positions8(s.v, s.j + k, vjx, vjy);
    const Lanes8 wi = first(s.w), wj = gather8(vj, s.w);
    const LaneVec2<Lanes8> b{bx, by};
    BondKinematicsOf<Lanes8> bk = bond_geometry<Lanes8>(b, ri, rj, _mm512_loadu_pd(s.rest_length + k));
    bond_rates<Lanes8>(bk, plus_gradient8(s.zero_L, s.L, {Lanes8(vjx) - vix, Lanes8(vjy) - viy}, b), wi, wj,
                       _mm512_loadu_pd(s.shear + k), _mm512_loadu_pd(s.rolling + k), dt);
    const Lanes8 kn = _mm512_loadu_pd(s.kn0 + k), ks = _mm512_loadu_pd(s.ks0 + k);
    // eq. 2's factor on the cracked lanes, 1 (the intact stiffness exactly) on the others
    const Lanes8 factor = trent::linear_damage_at(alpha, beta);
    const trent::SecantForcesOf<Lanes8> sf =
        trent::secant_law<Lanes8>(factor, factor, factor, kn, ks, _mm512_loadu_pd(s.kr0 + k), bk.un, bk.us, bk.theta_r);
    if (breakable) {
        // update_trent_bond_fast's test, per lane: a breakable lane is evaluated here only where
        // update_trent_bond_fast would keep its crack (and the bond holds); the stresses use the
        // secant forces, before the dashpots
        const Lanes8 R = _mm512_loadu_pd(s.radius + k);
        const Lanes8 h = lanes::select(Mask8{flag(ml.ligament)}, trent::loaded_half_width<Lanes8>(true, R, alpha, beta),
                                       trent::loaded_half_width<Lanes8>(false, R, alpha, beta));
        const trent::StressOf<Lanes8> stress = trent::stress_over_width<Lanes8>(h, sf.fn, sf.fs, sf.moment);
        const Lanes8 strength =
            trent::griffith_strength_of<Lanes8>(value(ml.griffith_numerator), value(ml.griffith_denominator), beta * R);
        const Mask8 below =
            trent::settle_criterion<Lanes8>(value(ml.shear_divisor), value(ml.crack_friction), stress, strength).below;
        const Mask8 intact_stays = trent::intact_holds<Lanes8>(stress, Mask8{flag(ml.nu_valid)});
        const Mask8 holds = (h > Lanes8(zero)) & ((intact & intact_stays) | (!intact & below));
        done &= static_cast<__mmask8>(~(breakable & ~holds.bits));
    }
    if (!done) return done;
    _mm512_mask_storeu_pd(s.shear + k, done, bk.us);
    _mm512_mask_storeu_pd(s.rolling + k, done, bk.theta_r);
    _mm512_mask_storeu_pd(s.fn + k, done, sf.fn);
    _mm512_mask_storeu_pd(s.fs + k, done, sf.fs);
    _mm512_mask_storeu_pd(s.moment + k, done, sf.moment);
    Lanes8 fn = sf.fn, fs = sf.fs, dissipated = zero;
    const Lanes8 zeta = value(ml.zeta);
    // evaluate_bond's dashpots, applied to the lanes whose zeta > 0
    if (const Mask8 damped = zeta > Lanes8(zero); damped.bits) {
        Lanes8 fn_damped = fn, fs_damped = fs;
        const Lanes8 work = bond_dashpots<Lanes8>(zeta, effective_mass<Lanes8>(first(s.im), gather8(vj, s.im)), kn, ks,
                                                  bk.vn, bk.vt, dt, fn_damped, fs_damped);
        fn = lanes::select(damped, fn_damped, fn);
        fs = lanes::select(damped, fs_damped, fs);
        dissipated = lanes::select(damped, work, dissipated);
    }
    const BondResponseOf<Lanes8> r = bond_response(bk, fn, fs, sf.moment);
    _mm512_storeu_pd(st.fx + q, r.fj.x);
    _mm512_storeu_pd(st.fy + q, r.fj.y);
    _mm512_storeu_pd(st.mi + q, r.mi);
    _mm512_storeu_pd(st.mj + q, r.mj);
    _mm512_storeu_pd(st.dissipated + q, dissipated);
    const __m512d gx = neg8(r.fj.x), gy = neg8(r.fj.y);  // outer(b, -f)
    _mm512_storeu_pd(st.sxx + q, _mm512_mul_pd(bx, gx));
    _mm512_storeu_pd(st.sxy + q, _mm512_mul_pd(bx, gy));
    _mm512_storeu_pd(st.syx + q, _mm512_mul_pd(by, gx));
    _mm512_storeu_pd(st.syy + q, _mm512_mul_pd(by, gy));
    return done;
}

}  // namespace dembond::kernels

#endif  // DEMBOND_AVX512
