// See fast_path.hpp. Every expression that produces a number of the state repeats the one
// in simulation.cpp's serial loop operation for operation (the compiler may not contract
// them: the library is built with -ffp-contract=off), so that the results are the same bits.
#include "engine/fast_path.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "bond/bond_fast.hpp"
#include "engine/avx512.hpp"
#include "contact/linear_contact.hpp"
#include "engine/parallel.hpp"
#include "neighbors/neighbor_list.hpp"

namespace dembond {

namespace {

constexpr std::size_t B = kReductionBlock;
// Disks per range below which one range (one thread) does the work.
constexpr std::size_t kMinDisksPerRange = 2 * kReductionBlock;

std::size_t blocks_of(std::size_t n) { return (n + B - 1) / B; }

int range_count(int threads, std::size_t n) {
    return static_cast<int>(std::clamp<std::size_t>(n / kMinDisksPerRange, 1, static_cast<std::size_t>(threads)));
}

double sign_of(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }

// Whether a component is a zero of either sign.
inline bool any_zero(Vec2 v) {
    return std::min(std::bit_cast<std::uint64_t>(v.x) << 1, std::bit_cast<std::uint64_t>(v.y) << 1) == 0;
}

bool is_zero(const Mat2& L) { return L.xx == 0.0 && L.xy == 0.0 && L.yx == 0.0 && L.yy == 0.0; }

// a + L b with L = 0 adds a signed zero to each component of a, which changes only the sign
// of a zero component: where a has none, the product can be left out (b finite).
inline Vec2 plus_gradient(bool zero_L, Vec2 a, const Mat2& L, Vec2 b) {
    if (zero_L && !any_zero(a)) [[likely]] return a;
    return a + L * b;
}

// c ? a : b without a branch (the outcome of a contact's tests is data, not predictable).
inline double select(bool c, double a, double b) {
    const std::uint64_t mask = 0 - static_cast<std::uint64_t>(c);
    return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) | (std::bit_cast<std::uint64_t>(b) & ~mask));
}

// ---- contacts -----------------------------------------------------------------------------

struct ContactSetup {
    LinearContactLaw law;
    double zeta_n = 0.0, zeta_s = 0.0, dt = 0.0;
    Mat2 L;
    bool zero_L = false;
    Cell cell;
    bool damped = false;
    bool uniform = false;  // all masses equal: the same dashpots for every pair
    bool simd = false;     // the AVX-512 kernels where the build and the cell allow them
    double cn = 0.0, cs = 0.0;
    // disks
    const Vec2* x = nullptr;
    const Vec2* v = nullptr;
    const double* w = nullptr;
    const double* r = nullptr;
    const double* im = nullptr;
    const std::int32_t* pi = nullptr;
    const std::int32_t* pj = nullptr;
    std::size_t n = 0;  // disks
};

struct PairForce {
    Vec2 fj;            // force on j
    double mi, mj;      // ai * shear, aj * shear (subtracted from the moments of i and j)
    double history;     // the shear spring after the step
};

// One touching pair, as Simulation::contact_forces evaluates it. With kEnergy it also adds
// the pair's dissipation and friction work to the running sums, in the serial loop's order.
template <bool kEnergy>
inline PairForce touching_pair(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b, double dist2,
                               double rsum, double history, double& dissipated, double& friction) {
    const double dist = std::sqrt(dist2);
    const Vec2 n = b / dist, t = perp(n);
    const double overlap = rsum - dist;
    const double ai = s.r[i] - 0.5 * overlap, aj = s.r[j] - 0.5 * overlap;
    const Vec2 vrel = plus_gradient(s.zero_L, s.v[j] - s.v[i], s.L, b);
    const double vn = dot(vrel, n);
    const double vt = dot(vrel, t) - (s.w[i] * ai + s.w[j] * aj);
    double cn = 0.0, cs = 0.0;
    if (s.damped) {
        if (s.uniform) {
            cn = s.cn;
            cs = s.cs;
        } else {
            const double meff = 1.0 / (s.im[i] + s.im[j]);
            cn = viscous_coefficient(s.zeta_n, meff, s.law.kn);
            cs = viscous_coefficient(s.zeta_s, meff, s.law.ks);
        }
    }
    // evaluate_linear_contact (src/contact/linear_contact.hpp), without its branch
    PairForce p;
    const double normal = s.law.kn * overlap - cn * vn;
    const double limit = s.law.friction * std::max(normal, 0.0);
    const double trial = history - s.law.ks * vt * s.dt;
    const bool sliding = std::abs(trial) > limit;
    p.history = select(sliding, std::copysign(limit, trial), trial);
    const double shear = select(sliding, p.history, trial - cs * vt);
    if constexpr (kEnergy) {
        dissipated += cn * vn * vn * s.dt;
        // the same trial as above; sums gain +0 where the serial loop adds nothing
        const double held = std::abs(p.history);
        const bool slipped = std::abs(trial) > held;
        friction += select(slipped, held * (std::abs(trial) - held) / s.law.ks, 0.0);
        dissipated += select(slipped, 0.0, cs * vt * vt * s.dt);
    }
    p.fj = n * normal + t * shear;
    p.mi = ai * shear;
    p.mj = aj * shear;
    return p;
}

struct RangeSums {
    Mat2 stress;
    double dissipated = 0.0, friction = 0.0;
};

// The accumulation of a range's touching pairs, in pair order: the force and moment of the
// current first disk held in registers, the sums per block of first disks.
struct PairAccumulator {
    PairAccumulator(Vec2* f, double* m, Mat2* bs, double* bd, double* bf)
        : force(f), moment(m), block_stress(bs), block_dissipated(bd), block_friction(bf) {}
    Vec2* __restrict force;
    double* __restrict moment;
    Mat2* block_stress;
    double* block_dissipated;
    double* block_friction;
    std::int32_t current = -1;  // the disk whose force and moment are held in fi, mi
    Vec2 fi;
    double mi = 0.0;
    std::size_t block = 0;
    bool have_block = false;
    RangeSums sums;

    void flush_block() {
        block_stress[block] = sums.stress;
        block_dissipated[block] = sums.dissipated;
        block_friction[block] = sums.friction;
        sums = RangeSums{};
    }
    // before a pair whose first disk is i
    void first_disk(std::int32_t i) {
        if (i == current) return;
        if (current >= 0) {
            force[current] = fi;
            moment[current] = mi;
        }
        current = i;
        fi = force[i];
        mi = moment[i];
        const std::size_t bi = static_cast<std::size_t>(i) / B;
        if (!have_block || bi != block) {
            if (have_block) flush_block();
            block = bi;
            have_block = true;
        }
    }
    void finish() {
        if (current >= 0) {
            force[current] = fi;
            moment[current] = mi;
        }
        if (have_block) flush_block();
    }
};

#if DEMBOND_AVX512
// ---- contacts, 8 pairs at a time (AVX-512) -------------------------------------------------
//
// The same IEEE operations as touching_pair and pass 1 of contact_range, lane by lane, in the
// same order (no fused multiply-adds: -ffp-contract=off, and none are written here), so every
// lane's result has the scalar loop's bits. Where a short form of Cell would fall back to its
// full form (a zero component, see cell.hpp) the group of 8 is redone by the scalar code.
// Only the force and sum accumulation stays scalar, in pair order (fast_path.hpp).

using namespace avx512;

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

// The relative velocity of 8 pairs or bonds along n and t (perp(n)), as touching_pair and
// evaluate_bond compute it: vrel = plus_gradient(zero_L, v_j - v_i, L, b), vn = vrel . n,
// vt = vrel . t - (w_i a_i + w_j a_j) with the lever arms a_i, a_j.
inline void relative_velocity8(bool zero_L, const Mat2& L, __m512d vix, __m512d viy, __m512d vjx, __m512d vjy,
                               __m512d bx, __m512d by, __m512d nx, __m512d ny, __m512d wi, __m512d ai, __m512d wj,
                               __m512d aj, __m512d& vn, __m512d& vt) {
    __m512d rx = _mm512_sub_pd(vjx, vix), ry = _mm512_sub_pd(vjy, viy);
    const __m512d gx = _mm512_add_pd(
        rx, _mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(L.xx), bx), _mm512_mul_pd(_mm512_set1_pd(L.xy), by)));
    const __m512d gy = _mm512_add_pd(
        ry, _mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(L.yx), bx), _mm512_mul_pd(_mm512_set1_pd(L.yy), by)));
    // plus_gradient leaves L b out where L = 0 and no component of v_j - v_i is zero
    const __mmask8 full = zero_L ? static_cast<__mmask8>(zero_lanes(rx) | zero_lanes(ry)) : __mmask8(0xFF);
    rx = _mm512_mask_mov_pd(rx, full, gx);
    ry = _mm512_mask_mov_pd(ry, full, gy);
    const __m512d tx = neg8(ny), ty = nx;  // perp(n) = (-n.y, n.x)
    vn = _mm512_add_pd(_mm512_mul_pd(rx, nx), _mm512_mul_pd(ry, ny));
    vt = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(rx, tx), _mm512_mul_pd(ry, ty)),
                       _mm512_add_pd(_mm512_mul_pd(wi, ai), _mm512_mul_pd(wj, aj)));
}

// Pass 1 over the candidate pairs [c0, c1): which touch, their branch vectors; the others
// forget their history. Returns the number of touching pairs written to st.
template <CellKind K>
std::size_t touching_pass_avx512(const ContactSetup& s, std::size_t c0, std::size_t c1, double* __restrict history,
                                 ContactStage& st) {
    static_assert(K == CellKind::open || K == CellKind::periodic_box);
    const __m512d hxx = _mm512_set1_pd(s.cell.h().xx), hyy = _mm512_set1_pd(s.cell.h().yy);
    const __m512d ixx = _mm512_set1_pd(s.cell.h_inverse().xx), iyy = _mm512_set1_pd(s.cell.h_inverse().yy);
    const __m512d half = _mm512_set1_pd(0.5);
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
        if constexpr (K == CellKind::periodic_box) {
            __m512d sx = _mm512_mul_pd(ixx, bx), sy = _mm512_mul_pd(iyy, by);
            sx = _mm512_sub_pd(sx, floor8(_mm512_add_pd(sx, half)));
            sy = _mm512_sub_pd(sy, floor8(_mm512_add_pd(sy, half)));
            bx = _mm512_mul_pd(hxx, sx);
            by = _mm512_mul_pd(hyy, sy);
            if (zero_lanes(bx) | zero_lanes(by)) [[unlikely]] {
                scalar(k, k + 8);
                continue;
            }
        }
        const __m512d rj = gather8(vj, s.r);
        const __m512d rsum = _mm512_add_pd(ri, rj);
        const __m512d d2 = _mm512_add_pd(_mm512_mul_pd(bx, bx), _mm512_mul_pd(by, by));
        const __mmask8 touch = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(rsum, rsum), _CMP_NGE_UQ);
        _mm512_storeu_pd(history + k, _mm512_maskz_mov_pd(touch, _mm512_loadu_pd(history + k)));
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

// Pass 2's arithmetic for the m staged touching pairs (touching_pair, lane by lane): forces,
// moments, new histories, the stress products and the energy terms, into st.
template <bool kEnergy>
void touching_law_avx512(const ContactSetup& s, std::size_t m, const double* __restrict history, ContactStage& st) {
    const double* vs = &s.v[0].x;
    const __m512d zero = _mm512_setzero_pd(), half = _mm512_set1_pd(0.5);
    const __m512d kn = _mm512_set1_pd(s.law.kn), ks = _mm512_set1_pd(s.law.ks), mu = _mm512_set1_pd(s.law.friction);
    const __m512d dt = _mm512_set1_pd(s.dt);
    const __m512d cn_u = _mm512_set1_pd(s.damped && s.uniform ? s.cn : 0.0);
    const __m512d cs_u = _mm512_set1_pd(s.damped && s.uniform ? s.cs : 0.0);
    const bool per_pair_damping = s.damped && !s.uniform;
    const __m512d two_zn = _mm512_set1_pd(2.0 * s.zeta_n), two_zs = _mm512_set1_pd(2.0 * s.zeta_s);
    const __m512d one = _mm512_set1_pd(1.0);
    for (std::size_t q = 0; q < m; q += 8) {
        const __mmask8 live = m - q >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << (m - q)) - 1u);
        const __m256i vi = _mm256_maskz_loadu_epi32(live, st.i + q), vj = _mm256_maskz_loadu_epi32(live, st.j + q);
        const __m256i vk = _mm256_maskz_loadu_epi32(live, st.k + q);
        const __m512d bx = _mm512_maskz_loadu_pd(live, st.bx + q), by = _mm512_maskz_loadu_pd(live, st.by + q);
        const __m512d d2 = _mm512_maskz_loadu_pd(live, st.d2 + q);
        const __m512d ri = _mm512_maskz_loadu_pd(live, st.ri + q), rj = _mm512_maskz_loadu_pd(live, st.rj + q);
        const __m512d hist = _mm512_mask_i32gather_pd(zero, live, vk, history, 8);
        __m512d vix, viy, vjx, vjy, wi, wj;
        if (live == __mmask8(0xFF)) [[likely]] {
            const FirstDisks8 first(vi, s.n);
            first(s.v, vix, viy);
            wi = first(s.w);
            load_positions8(s.v, st.j + q, vjx, vjy);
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

        const __m512d rsum = _mm512_add_pd(ri, rj);
        const __m512d dist = sqrt8(d2);
        const __m512d nx = _mm512_div_pd(bx, dist), ny = _mm512_div_pd(by, dist);
        const __m512d tx = neg8(ny), ty = nx;  // perp(n) = (-n.y, n.x)
        const __m512d overlap = _mm512_sub_pd(rsum, dist);
        const __m512d half_overlap = _mm512_mul_pd(half, overlap);
        const __m512d ai = _mm512_sub_pd(ri, half_overlap), aj = _mm512_sub_pd(rj, half_overlap);
        __m512d vn, vt;
        relative_velocity8(s.zero_L, s.L, vix, viy, vjx, vjy, bx, by, nx, ny, wi, ai, wj, aj, vn, vt);
        __m512d cn = cn_u, cs = cs_u;
        if (per_pair_damping) {
            const __m512d imi = _mm512_mask_i32gather_pd(one, live, vi, s.im, 8);
            const __m512d imj = _mm512_mask_i32gather_pd(one, live, vj, s.im, 8);
            const __m512d meff = _mm512_div_pd(one, _mm512_add_pd(imi, imj));
            cn = s.zeta_n > 0.0 ? _mm512_mul_pd(two_zn, sqrt8(_mm512_mul_pd(meff, kn))) : zero;
            cs = s.zeta_s > 0.0 ? _mm512_mul_pd(two_zs, sqrt8(_mm512_mul_pd(meff, ks))) : zero;
        }
        const __m512d normal = _mm512_sub_pd(_mm512_mul_pd(kn, overlap), _mm512_mul_pd(cn, vn));
        const __m512d limit = _mm512_mul_pd(mu, _mm512_maskz_max_pd(__mmask8(0xFF), zero, normal));  // std::max(normal, 0.0)
        const __m512d trial = _mm512_sub_pd(hist, _mm512_mul_pd(_mm512_mul_pd(ks, vt), dt));
        const __m512d abs_trial = abs8(trial);
        const __mmask8 sliding = _mm512_cmp_pd_mask(abs_trial, limit, _CMP_GT_OQ);
        const __m512d new_hist = _mm512_mask_mov_pd(trial, sliding, copysign8(limit, trial));
        const __m512d shear = _mm512_mask_mov_pd(_mm512_sub_pd(trial, _mm512_mul_pd(cs, vt)), sliding, new_hist);
        if constexpr (kEnergy) {
            _mm512_mask_storeu_pd(st.dis1 + q, live, _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(cn, vn), vn), dt));
            const __m512d held = abs8(new_hist);
            const __mmask8 slipped = _mm512_cmp_pd_mask(abs_trial, held, _CMP_GT_OQ);
            const __m512d work = _mm512_div_pd(_mm512_mul_pd(held, _mm512_sub_pd(abs_trial, held)), ks);
            _mm512_mask_storeu_pd(st.fric + q, live, _mm512_maskz_mov_pd(slipped, work));
            const __m512d viscous = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(cs, vt), vt), dt);
            _mm512_mask_storeu_pd(st.dis2 + q, live, _mm512_mask_mov_pd(viscous, slipped, zero));
        }
        const __m512d fx = _mm512_add_pd(_mm512_mul_pd(nx, normal), _mm512_mul_pd(tx, shear));
        const __m512d fy = _mm512_add_pd(_mm512_mul_pd(ny, normal), _mm512_mul_pd(ty, shear));
        _mm512_mask_storeu_pd(st.fx + q, live, fx);
        _mm512_mask_storeu_pd(st.fy + q, live, fy);
        _mm512_mask_storeu_pd(st.mi + q, live, _mm512_mul_pd(ai, shear));
        _mm512_mask_storeu_pd(st.mj + q, live, _mm512_mul_pd(aj, shear));
        _mm512_mask_storeu_pd(st.history + q, live, new_hist);
        // outer(b, -f)
        const __m512d nfx = neg8(fx), nfy = neg8(fy);
        _mm512_mask_storeu_pd(st.sxx + q, live, _mm512_mul_pd(bx, nfx));
        _mm512_mask_storeu_pd(st.sxy + q, live, _mm512_mul_pd(bx, nfy));
        _mm512_mask_storeu_pd(st.syx + q, live, _mm512_mul_pd(by, nfx));
        _mm512_mask_storeu_pd(st.syy + q, live, _mm512_mul_pd(by, nfy));
    }
}
#endif  // DEMBOND_AVX512

// The pairs [k0, k1) owned by a range whose disks end at disk_end: forces on both disks (on
// the second only if the range owns it), histories, and the block sums.
template <bool kEnergy, CellKind K>
std::size_t contact_range(const ContactSetup& setup, std::size_t k0, std::size_t k1, std::size_t disk_end,
                          double* __restrict history, Vec2* __restrict force, double* __restrict moment,
                          Mat2* block_stress, double* block_dissipated, double* block_friction) {
    const ContactSetup s = setup;  // a local copy: nothing the loop stores can alias it
    PairAccumulator acc(force, moment, block_stress, block_dissipated, block_friction);
    std::size_t touching = 0;
#if DEMBOND_AVX512
    if constexpr (K != CellKind::general) {
        if (s.simd) {
            ContactStage st;
            for (std::size_t c0 = k0; c0 < k1; c0 += ContactStage::kChunk) {
                const std::size_t c1 = std::min(k1, c0 + ContactStage::kChunk);
                const std::size_t m = touching_pass_avx512<K>(s, c0, c1, history, st);
                touching += m;
                touching_law_avx512<kEnergy>(s, m, history, st);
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
            return touching;
        }
    }
#endif
    constexpr std::size_t kChunk = 256;
    std::int32_t idx[kChunk];
    Vec2 bs[kChunk];
    double d2s[kChunk], rss[kChunk];
    for (std::size_t c0 = k0; c0 < k1; c0 += kChunk) {
        const std::size_t c1 = std::min(k1, c0 + kChunk);
        // pass 1: which pairs touch (no branch per pair); the others forget their history
        std::size_t m = 0;
        for (std::size_t k = c0; k < c1; ++k) {
            const std::int32_t i = s.pi[k], j = s.pj[k];
            const Vec2 b = s.cell.minimum_image_as<K>(s.x[j] - s.x[i]);
            const double rsum = s.r[i] + s.r[j];
            const double dist2 = norm2(b);
            const bool touch = !(dist2 >= rsum * rsum);  // the serial loop's test, NaN included
            idx[m] = static_cast<std::int32_t>(k);
            bs[m] = b;
            d2s[m] = dist2;
            rss[m] = rsum;
            m += touch ? 1 : 0;
            // separated pairs forget their history (+0 exactly, without a branch)
            history[k] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(history[k]) &
                                               (0 - static_cast<std::uint64_t>(touch)));
        }
        touching += m;
        // pass 2: the touching pairs, in pair order
        for (std::size_t q = 0; q < m; ++q) {
            const std::size_t k = static_cast<std::size_t>(idx[q]);
            const std::int32_t i = s.pi[k], j = s.pj[k];
            acc.first_disk(i);
            const PairForce p = touching_pair<kEnergy>(s, i, j, bs[q], d2s[q], rss[q], history[k], acc.sums.dissipated,
                                                       acc.sums.friction);
            history[k] = p.history;
            if (static_cast<std::size_t>(j) < disk_end) {
                force[j] += p.fj;
                moment[j] -= p.mj;
            }
            acc.fi -= p.fj;
            acc.mi -= p.mi;
            acc.sums.stress += outer(bs[q], -p.fj);
        }
    }
    acc.finish();
    return touching;
}

}  // namespace

bool FastPath::simd_available() { return DEMBOND_AVX512 != 0; }

FastPath::FastPath(int threads, bool simd) : threads_(std::max(1, threads)), simd_(simd && simd_available()) {
    if (threads_ > 1) pool_ = std::make_unique<ThreadPool>(threads_);
}

FastPath::~FastPath() = default;

void FastPath::invalidate() {
    prepared_version_ = -1;
    prepared_bonds_ = static_cast<std::size_t>(-1);
    uniform_mass_ = -1;
}

bool FastPath::masses_uniform(const World& world) const {
    const auto& im = world.disks.inv_mass;
    for (double m : im)
        if (m != im[0]) return false;
    return true;
}

// ---- 1. integration -------------------------------------------------------------------------

namespace {

struct IntegrateArgs {
    Vec2* x;
    Vec2* v;
    double* w;
    double* th;
    const Vec2* f;
    const double* mo;
    const double* im;
    const double* ii;
    const std::uint8_t* pre;
    const PrescribedVelocity* pv;
    const Vec2* ref;  // the neighbour list's fractional positions at its build
    double dt, alpha;
    Vec2 g;
    Mat2 L;
    Cell cell;        // the cell after this step's deformation
    bool no_gravity;
    bool simd;        // the AVX-512 kernel for the plain case (rectangular cells)
    double im0;
    double* block_damping;
    double* block_boundary;
};

struct IntegrateOut {
    double max_move2 = 0.0;
    std::size_t nonuniform = 0;  // disks whose mass differs from disk 0's
};

#if DEMBOND_AVX512
// The plain integration (no prescribed disk, local damping or gravity) of the 4 disks
// [k, k + 4) in a rectangular cell of kind K, in zmm registers holding 4 Vec2 (x, y, x, y, ...):
// integrate_range's operations lane by lane. Stores nothing and returns false where a short
// form of Cell would fall back to its full form, or a mass is not finite and positive (the
// scalar loop then does these disks).
template <CellKind K, bool kTrack>
inline bool integrate4_avx512(const IntegrateArgs& a, std::size_t k, IntegrateOut& out, __m512d& max_move2) {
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
    const __m512d fk = _mm512_add_pd(_mm512_loadu_pd(&a.f[k].x), zero);  // f + g m with g m = +0
    const __m512d v = _mm512_add_pd(_mm512_loadu_pd(&a.v[k].x), _mm512_mul_pd(fk, _mm512_mul_pd(dt, spread(im4))));
    const __m256d w = _mm256_add_pd(_mm256_loadu_pd(a.w + k),
                                    _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(a.mo + k), dt4), _mm256_loadu_pd(a.ii + k)));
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
#endif

// Simulation::integrate for the disks [k0, k1), which start at a block boundary. kPlain: no
// prescribed disk, no local damping, no gravity (the common case, without their branches).
template <bool kPlain, CellKind K, bool kTrack>
IntegrateOut integrate_range(const IntegrateArgs& args, std::size_t k0, std::size_t k1) {
    const IntegrateArgs a = args;  // locals: nothing the loop stores can alias them
    Vec2* __restrict x = a.x;
    Vec2* __restrict v = a.v;
    double* __restrict w = a.w;
    double* __restrict th = a.th;
    const Vec2* __restrict f = a.f;
    const double* __restrict mo = a.mo;
    const double* __restrict im = a.im;
    const double* __restrict ii = a.ii;
    const double dt = a.dt, alpha = a.alpha, im0 = a.im0;
    const Mat2 L = a.L;
    const bool zero_L = is_zero(L);
    const Cell cell = a.cell;
    IntegrateOut out;
#if DEMBOND_AVX512
    __m512d simd_max = _mm512_setzero_pd();
    constexpr bool kSimd = kPlain && K != CellKind::general;
    const bool simd = kSimd && a.simd && cell.h().xy == 0.0 && cell.h().yx == 0.0;
#endif
    for (std::size_t b0 = k0; b0 < k1; b0 += B) {
        const std::size_t b1 = std::min(k1, b0 + B);
        double damping = 0.0, boundary = 0.0;
#if DEMBOND_AVX512
        std::size_t group_end = b0;  // disks before it were declined by the kernel
#endif
        for (std::size_t k = b0; k < b1; ++k) {
#if DEMBOND_AVX512
            if constexpr (kSimd) {
                // 4 disks at a time; a group the kernel declines goes through the scalar body
                if (simd && k >= group_end && k + 4 <= b1) {
                    if (integrate4_avx512<K, kTrack>(a, k, out, simd_max)) {
                        k += 3;
                        continue;
                    }
                    group_end = k + 4;
                }
            }
#endif
            out.nonuniform += im[k] != im0;
            Vec2 fk = f[k];
            // f + g m: with g = +0 and a finite positive mass, g m is +0 and needs no division
            if (a.no_gravity && im[k] > 1e-300 && im[k] < 1e300) fk = fk + Vec2{0.0, 0.0};
            else fk = fk + a.g * (1.0 / im[k]);
            double mom = mo[k];
            if constexpr (kPlain) {
                v[k] += fk * (dt * im[k]);
                w[k] += mom * dt * ii[k];
            } else {
                if (a.pre[k]) {
                    const PrescribedVelocity& pv = a.pv[a.pre[k] - 1];
                    v[k] = pv.velocity;
                    w[k] = pv.omega;
                    // the agent holding the velocity supplies -f: its work on the assembly
                    boundary -= (dot(fk, pv.velocity) + mom * pv.omega) * dt;
                } else if (alpha > 0.0) {
                    const Vec2 fd{-alpha * std::abs(fk.x) * sign_of(v[k].x), -alpha * std::abs(fk.y) * sign_of(v[k].y)};
                    const double md = -alpha * std::abs(mom) * sign_of(w[k]);
                    fk += fd;
                    mom += md;
                    const Vec2 v_new = v[k] + fk * (dt * im[k]);
                    const double w_new = w[k] + mom * dt * ii[k];
                    damping -= (dot(fd, (v[k] + v_new) * 0.5) + md * 0.5 * (w[k] + w_new)) * dt;
                    v[k] = v_new;
                    w[k] = w_new;
                } else {
                    v[k] += fk * (dt * im[k]);
                    w[k] += mom * dt * ii[k];
                }
            }
            Vec2 xk = x[k] + plus_gradient(zero_L, v[k], L, x[k]) * dt;
            th[k] += w[k] * dt;
            if constexpr (K != CellKind::open) xk = cell.wrap_as<K>(xk);
            x[k] = xk;
            if constexpr (kTrack)
                out.max_move2 = std::max(out.max_move2, NeighborList::displacement2<K>(cell, xk, a.ref[k]));
        }
        a.block_damping[b0 / B] = damping;
        a.block_boundary[b0 / B] = boundary;
    }
#if DEMBOND_AVX512
    if constexpr (kTrack && kSimd) {
        alignas(64) double lanes[8];
        _mm512_store_pd(lanes, simd_max);
        for (double m : lanes) out.max_move2 = std::max(out.max_move2, m);
    }
#endif
    return out;
}

template <bool kPlain, CellKind K>
IntegrateOut integrate_kind(const IntegrateArgs& a, bool track, std::size_t k0, std::size_t k1) {
    return track ? integrate_range<kPlain, K, true>(a, k0, k1) : integrate_range<kPlain, K, false>(a, k0, k1);
}

// The cell's kind after this step's deformation decides the wrap and the images; an open
// cell is not wrapped (Simulation::integrate wraps only periodic cells).
template <bool kPlain>
IntegrateOut integrate_dispatch(const IntegrateArgs& a, bool track, std::size_t k0, std::size_t k1) {
    switch (a.cell.kind()) {
        case CellKind::open: return integrate_kind<kPlain, CellKind::open>(a, track, k0, k1);
        case CellKind::periodic_box: return integrate_kind<kPlain, CellKind::periodic_box>(a, track, k0, k1);
        default: return integrate_kind<kPlain, CellKind::general>(a, track, k0, k1);
    }
}

}  // namespace

double FastPath::integrate(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                           const NeighborList& neighbors) {
    auto& d = world.disks;
    const std::size_t n = d.size();
    IntegrateArgs a{};
    a.dt = world.dt;
    a.L = world.velocity_gradient;
    a.alpha = controls.local_damping;
    a.g = controls.gravity;
    a.no_gravity = a.g.x == 0.0 && a.g.y == 0.0 && !std::signbit(a.g.x) && !std::signbit(a.g.y);
    const Mat2& L = a.L;
    const bool deform = world.cell.any_periodic() || L.xx != 0.0 || L.xy != 0.0 || L.yx != 0.0 || L.yy != 0.0;
    a.cell = world.cell;
    if (deform) a.cell.deform(L, a.dt);
    const bool track = neighbors.tracks(world);
    const bool plain = controls.prescribed.empty() && !(a.alpha > 0.0) && a.no_gravity;

    const std::size_t nb = blocks_of(n);
    block_a_.assign(nb, 0.0);
    block_b_.assign(nb, 0.0);
    const int ranges = range_count(threads_, n);
    range_max_.assign(static_cast<std::size_t>(ranges), 0.0);
    range_count_.assign(static_cast<std::size_t>(ranges), 0);
    a.x = d.position.data();
    a.v = d.velocity.data();
    a.w = d.omega.data();
    a.th = d.theta.data();
    a.f = d.force.data();
    a.mo = d.moment.data();
    a.im = d.inv_mass.data();
    a.ii = d.inv_inertia.data();
    a.pre = prescribed.data();
    a.pv = controls.prescribed.data();
    a.ref = neighbors.reference_fractional().data();
    a.im0 = n ? d.inv_mass[0] : 0.0;
    a.simd = simd_;
    a.block_damping = block_a_.data();
    a.block_boundary = block_b_.data();

    parallel_ranges(pool_.get(), ranges, [&](int r) {
        const std::size_t k0 = range_start(n, ranges, r, B), k1 = range_start(n, ranges, r + 1, B);
        const IntegrateOut o = plain ? integrate_dispatch<true>(a, track, k0, k1) : integrate_dispatch<false>(a, track, k0, k1);
        range_max_[r] = o.max_move2;
        range_count_[r] = o.nonuniform;
    });

    double damping = 0.0, boundary = 0.0;
    for (std::size_t b = 0; b < nb; ++b) {
        damping += block_a_[b];
        boundary += block_b_[b];
    }
    world.damping_work += damping;
    world.boundary_work += boundary;
    std::size_t nonuniform = 0;
    for (std::size_t c : range_count_) nonuniform += c;
    uniform_mass_ = nonuniform == 0 ? 1 : 0;
    for (auto& wall : world.walls) {
        if (!wall.active) continue;
        // work done by the wall on the disks: minus the disks' force on it, times its motion
        world.boundary_work -= dot(wall.force, wall.velocity) * a.dt;
        wall.point += wall.velocity * a.dt;
    }
    if (deform) {
        world.cell = a.cell;
        const Mat2 sym{L.xx, 0.5 * (L.xy + L.yx), 0.5 * (L.xy + L.yx), L.yy};
        world.strain += sym * a.dt;
    }
    if (!track) return -1.0;
    double max_move2 = 0.0;
    for (double m : range_max_) max_move2 = std::max(max_move2, m);
    return max_move2;
}

// ---- 3. contacts ----------------------------------------------------------------------------

void FastPath::prepare_contacts(const World& world, std::int64_t list_version) {
    const auto& P = world.pairs;
    const std::size_t n = world.disks.size();
    if (prepared_version_ == list_version && prepared_pairs_ == P.size() && prepared_disks_ == n) return;
    const int R = range_count(threads_, n);
    contact_ranges_ = R;
    // disk ranges at block boundaries with about the same number of pairs each, or of disks
    // when the pairs are fewer than the disks (a bonded sample with few contacts: the bonds,
    // which these ranges own too, are then the work)
    disk_first_.assign(static_cast<std::size_t>(R) + 1, n);
    disk_first_[0] = 0;
    for (int r = 1; r < R; ++r) {
        std::size_t start;
        if (P.size() >= n) {
            const std::size_t k = P.size() * static_cast<std::size_t>(r) / static_cast<std::size_t>(R);
            start = static_cast<std::size_t>(P.i[k]) / B * B;
        } else {
            start = range_start(n, R, r, B);
        }
        disk_first_[r] = std::clamp(start, disk_first_[r - 1], n);
    }
    pair_first_.assign(static_cast<std::size_t>(R) + 1, P.size());
    for (int r = 0; r < R; ++r)
        pair_first_[r] = static_cast<std::size_t>(
            std::lower_bound(P.i.begin(), P.i.end(), static_cast<std::int32_t>(disk_first_[r])) - P.i.begin());
    incoming_.assign(static_cast<std::size_t>(R), {});
    if (R > 1) {
        int ri = 0;
        for (std::size_t k = 0; k < P.size(); ++k) {
            while (ri + 1 < R && k >= pair_first_[ri + 1]) ++ri;
            const std::size_t j = static_cast<std::size_t>(P.j[k]);
            if (j < disk_first_[ri + 1]) continue;
            const int rj = static_cast<int>(std::upper_bound(disk_first_.begin(), disk_first_.end(), j) - disk_first_.begin()) - 1;
            incoming_[rj].push_back(static_cast<std::int32_t>(k));
        }
    }
    prepared_version_ = list_version;
    prepared_pairs_ = P.size();
    prepared_disks_ = n;
    ++partition_;
}

// ---- 3. bonds: one bond, as Simulation::bond_forces evaluates it ---------------------------

namespace {

struct MaterialFlags {
    bool trent, breakable;
    double zeta;
};

struct BondSetup {
    const std::int32_t* bi;
    const std::int32_t* bj;
    const std::int32_t* bmat;
    const std::uint8_t* bbrk;
    const double *bR, *balpha, *bdelta, *brest, *bkn, *bks, *bkr;
    double *bbeta, *bshear, *broll, *bfn, *bfs, *bmom;
    const MaterialFlags* mf;
    const BondMaterial* mats;
    const Vec2* x;
    const Vec2* v;
    const double* w;
    const double* rad;
    const double* im;
    Mat2 L;
    bool zero_L;
    Cell cell;
    double dt;
};

struct BondOut {
    Vec2 b, fj;
    double mi = 0.0, mj = 0.0;   // added to the moments of i and j
    double dissipated = 0.0;     // (cn vn^2 + cs vt^2) dt, 0 without damping
    BondUpdate u;
    Vec2 mid;                    // where a broken bond broke
};

// kOwner: the range that owns the bond updates its state; another range that needs its force
// evaluates it from the same inputs without writing anything. Returns false if it broke.
template <bool kOwner>
inline bool evaluate_bond(const BondSetup& s, std::size_t k, BondOut& o) {
    const std::int32_t i = s.bi[k], j = s.bj[k];
    const std::int32_t mat = s.bmat[k];
    const Vec2 b = s.cell.minimum_image(s.x[j] - s.x[i]);
    const double dist = norm(b);
    const Vec2 n = b / dist, t = perp(n);
    // lever arms to the middle of the gap (simulation.cpp)
    const double gap_half = 0.5 * (dist - s.rad[i] - s.rad[j]);
    const double li = s.rad[i] + gap_half, lj = s.rad[j] + gap_half;
    const Vec2 vrel = plus_gradient(s.zero_L, s.v[j] - s.v[i], s.L, b);
    const double vn = dot(vrel, n);
    const double vt = dot(vrel, t) - (s.w[i] * li + s.w[j] * lj);
    const double us = s.bshear[k] + vt * s.dt;
    const double theta_r = s.broll[k] + (s.w[j] - s.w[i]) * s.dt;
    if constexpr (kOwner) {
        s.bshear[k] = us;
        s.broll[k] = theta_r;
    }
    const double un = dist - s.brest[k];
    const double beta = s.bbeta[k];
    const MaterialFlags f = s.mf[mat];
    const bool breakable = f.breakable && s.bbrk[k] != 0;
    BondUpdate& u = o.u;
    if (f.trent && !breakable && beta <= 0.0 && beta < s.balpha[k]) {
        // bond_fast.hpp's secant law with damage factors 1, inline; beta stays
        u = BondUpdate{};
        u.fn = s.bkn[k] * un;
        u.fs = s.bks[k] * us;
        u.moment = s.bkr[k] * theta_r;
        u.beta = beta;
    } else {
        u = update_bond_fast(s.mats[mat], BondInput{s.bR[k], s.balpha[k], s.bdelta[k], s.bkn[k], s.bks[k], s.bkr[k],
                                                    beta, un, us, theta_r, s.dt, breakable});
        if (u.broken) {
            o.mid = s.x[i] + n * li;
            return false;
        }
        if constexpr (kOwner) s.bbeta[k] = u.beta;
    }
    if constexpr (kOwner) {
        s.bfn[k] = u.fn;
        s.bfs[k] = u.fs;
        s.bmom[k] = u.moment;
    }
    double fn = u.fn, fs = u.fs;
    o.dissipated = 0.0;
    if (f.zeta > 0.0) {
        const double meff = 1.0 / (s.im[i] + s.im[j]);
        const double cn = viscous_coefficient(f.zeta, meff, s.bkn[k]);
        const double cs = viscous_coefficient(f.zeta, meff, s.bks[k]);
        fn += cn * vn;
        fs += cs * vt;
        o.dissipated = (cn * vn * vn + cs * vt * vt) * s.dt;
    }
    // force on j: the bond pulls j back along n when stretched, against its shear along t
    o.fj = n * (-fn) + t * (-fs);
    o.mi = li * fs + u.moment;
    o.mj = lj * fs - u.moment;
    o.b = b;
    return true;
}

#if DEMBOND_AVX512
// ---- bonds, 8 at a time (AVX-512) ----------------------------------------------------------
//
// The inline case of evaluate_bond (a Trent bond whose crack cannot grow: not breakable,
// beta <= 0) lane by lane, with the same operations in the same order; any other bond in the
// group of 8, or a zero component where the cell's short form would fall back, leaves the
// whole group to evaluate_bond. The owner's state updates are stored here; the forces and
// sums go to a stage that the bond loop adds in bond order.

struct BondStage {
    static constexpr std::size_t kChunk = 256;
    alignas(64) double fx[kChunk], fy[kChunk], mi[kChunk], mj[kChunk], dissipated[kChunk];
    alignas(64) double sxx[kChunk], sxy[kChunk], syx[kChunk], syy[kChunk];
    bool done[kChunk / 8];  // group g was evaluated here
};

// Per bond material, for lane-wise lookups.
struct BondMaterialLanes {
    std::vector<std::int32_t> trent, breakable;
    std::vector<double> zeta;
};

template <CellKind K>
bool bonds8_avx512(const BondSetup& s, const BondMaterialLanes& ml, std::size_t n, std::size_t k, BondStage& st,
                   std::size_t q) {
    static_assert(K == CellKind::open || K == CellKind::periodic_box);
    const __m512d zero = _mm512_setzero_pd();
    const __m256i mat = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.bmat + k));
    // with one material (the material indices are all 0) its flags need no lookup
    const bool single = ml.trent.size() == 1;
    const __m256i trent = single ? _mm256_set1_epi32(ml.trent[0])
                                 : _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), __mmask8(0xFF), mat,
                                                                ml.trent.data(), 4);
    const __m256i brk_mat = single ? _mm256_set1_epi32(ml.breakable[0])
                                   : _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), __mmask8(0xFF), mat,
                                                                  ml.breakable.data(), 4);
    const __m256i brk_bond = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(s.bbrk + k)));
    const __m512d beta = _mm512_loadu_pd(s.bbeta + k), alpha = _mm512_loadu_pd(s.balpha + k);
    const __mmask8 breakable = _mm256_test_epi32_mask(brk_mat, brk_mat) & _mm256_test_epi32_mask(brk_bond, brk_bond);
    const __mmask8 inline_law = _mm256_test_epi32_mask(trent, trent) & static_cast<__mmask8>(~breakable) &
                                _mm512_cmp_pd_mask(beta, zero, _CMP_LE_OQ) & _mm512_cmp_pd_mask(beta, alpha, _CMP_LT_OQ);
    if (inline_law != __mmask8(0xFF)) return false;

    const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.bi + k));
    const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.bj + k));
    const FirstDisks8 first(vi, n);
    __m512d xi, yi, xj, yj;
    first(s.x, xi, yi);
    load_positions8(s.x, s.bj + k, xj, yj);
    __m512d bx = _mm512_sub_pd(xj, xi), by = _mm512_sub_pd(yj, yi);
    if constexpr (K == CellKind::periodic_box) {
        const __m512d half = _mm512_set1_pd(0.5);
        __m512d sx = _mm512_mul_pd(_mm512_set1_pd(s.cell.h_inverse().xx), bx);
        __m512d sy = _mm512_mul_pd(_mm512_set1_pd(s.cell.h_inverse().yy), by);
        sx = _mm512_sub_pd(sx, floor8(_mm512_add_pd(sx, half)));
        sy = _mm512_sub_pd(sy, floor8(_mm512_add_pd(sy, half)));
        bx = _mm512_mul_pd(_mm512_set1_pd(s.cell.h().xx), sx);
        by = _mm512_mul_pd(_mm512_set1_pd(s.cell.h().yy), sy);
        if (zero_lanes(bx) | zero_lanes(by)) return false;
    }
    const __m512d dt = _mm512_set1_pd(s.dt);
    const __m512d dist = sqrt8(_mm512_add_pd(_mm512_mul_pd(bx, bx), _mm512_mul_pd(by, by)));
    const __m512d nx = _mm512_div_pd(bx, dist), ny = _mm512_div_pd(by, dist);
    const __m512d tx = neg8(ny), ty = nx;
    const __m512d ri = first(s.rad), rj = gather8(vj, s.rad);
    const __m512d gap_half = _mm512_mul_pd(_mm512_set1_pd(0.5), _mm512_sub_pd(_mm512_sub_pd(dist, ri), rj));
    const __m512d li = _mm512_add_pd(ri, gap_half), lj = _mm512_add_pd(rj, gap_half);
    __m512d vix, viy, vjx, vjy;
    first(s.v, vix, viy);
    load_positions8(s.v, s.bj + k, vjx, vjy);
    const __m512d wi = first(s.w), wj = gather8(vj, s.w);
    __m512d vn, vt;
    relative_velocity8(s.zero_L, s.L, vix, viy, vjx, vjy, bx, by, nx, ny, wi, li, wj, lj, vn, vt);
    const __m512d us = _mm512_add_pd(_mm512_loadu_pd(s.bshear + k), _mm512_mul_pd(vt, dt));
    const __m512d theta_r = _mm512_add_pd(_mm512_loadu_pd(s.broll + k), _mm512_mul_pd(_mm512_sub_pd(wj, wi), dt));
    const __m512d kn = _mm512_loadu_pd(s.bkn + k), ks = _mm512_loadu_pd(s.bks + k);
    const __m512d un = _mm512_sub_pd(dist, _mm512_loadu_pd(s.brest + k));
    const __m512d fn0 = _mm512_mul_pd(kn, un), fs0 = _mm512_mul_pd(ks, us);
    const __m512d moment = _mm512_mul_pd(_mm512_loadu_pd(s.bkr + k), theta_r);
    _mm512_storeu_pd(s.bshear + k, us);
    _mm512_storeu_pd(s.broll + k, theta_r);
    _mm512_storeu_pd(s.bfn + k, fn0);
    _mm512_storeu_pd(s.bfs + k, fs0);
    _mm512_storeu_pd(s.bmom + k, moment);
    __m512d fn = fn0, fs = fs0, dissipated = zero;
    const __m512d zeta =
        single ? _mm512_set1_pd(ml.zeta[0]) : _mm512_mask_i32gather_pd(zero, __mmask8(0xFF), mat, ml.zeta.data(), 8);
    if (const __mmask8 damped = _mm512_cmp_pd_mask(zeta, zero, _CMP_GT_OQ)) {
        const __m512d one = _mm512_set1_pd(1.0);
        const __m512d meff = _mm512_div_pd(one, _mm512_add_pd(first(s.im), gather8(vj, s.im)));
        const __m512d two_zeta = _mm512_mul_pd(_mm512_set1_pd(2.0), zeta);
        const __m512d cn = _mm512_mul_pd(two_zeta, sqrt8(_mm512_mul_pd(meff, kn)));
        const __m512d cs = _mm512_mul_pd(two_zeta, sqrt8(_mm512_mul_pd(meff, ks)));
        fn = _mm512_mask_add_pd(fn, damped, fn, _mm512_mul_pd(cn, vn));
        fs = _mm512_mask_add_pd(fs, damped, fs, _mm512_mul_pd(cs, vt));
        const __m512d work = _mm512_mul_pd(
            _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(cn, vn), vn), _mm512_mul_pd(_mm512_mul_pd(cs, vt), vt)), dt);
        dissipated = _mm512_maskz_mov_pd(damped, work);
    }
    const __m512d nfn = neg8(fn), nfs = neg8(fs);
    const __m512d fx = _mm512_add_pd(_mm512_mul_pd(nx, nfn), _mm512_mul_pd(tx, nfs));
    const __m512d fy = _mm512_add_pd(_mm512_mul_pd(ny, nfn), _mm512_mul_pd(ty, nfs));
    _mm512_storeu_pd(st.fx + q, fx);
    _mm512_storeu_pd(st.fy + q, fy);
    _mm512_storeu_pd(st.mi + q, _mm512_add_pd(_mm512_mul_pd(li, fs), moment));
    _mm512_storeu_pd(st.mj + q, _mm512_sub_pd(_mm512_mul_pd(lj, fs), moment));
    _mm512_storeu_pd(st.dissipated + q, dissipated);
    const __m512d gx = neg8(fx), gy = neg8(fy);  // outer(b, -f)
    _mm512_storeu_pd(st.sxx + q, _mm512_mul_pd(bx, gx));
    _mm512_storeu_pd(st.sxy + q, _mm512_mul_pd(bx, gy));
    _mm512_storeu_pd(st.syx + q, _mm512_mul_pd(by, gx));
    _mm512_storeu_pd(st.syy + q, _mm512_mul_pd(by, gy));
    return true;
}
#endif  // DEMBOND_AVX512

// The bond sums' blocks (simulation.cpp): a new partial sum where the first disk's block
// changes or the bond index reaches a multiple of kReductionBlock.
struct BondPartials {
    std::vector<FastPath::BondPartial>* out = nullptr;
    FastPath::BondPartial current;
    std::size_t disk_block = static_cast<std::size_t>(-1);
    bool open = false;
    void at(std::size_t k, std::int32_t i) {
        const std::size_t db = static_cast<std::size_t>(i) / B;
        if (!open || k % B == 0 || db != disk_block) {
            if (open) out->push_back(current);
            current = FastPath::BondPartial{};
            disk_block = db;
            open = true;
        }
    }
    void finish() {
        if (open) out->push_back(current);
        open = false;
    }
};

// The disk whose force and moment a range's bond loop holds in registers: the bonds are
// sorted by first disk i and have j > i, so no other bond of the range touches them meanwhile.
struct HeldDisk {
    std::int32_t disk = -1;
    Vec2 f;
    double m = 0.0;
};

#if DEMBOND_AVX512
// The staged bonds [c0, c1) (every group evaluated by bonds8_avx512), added in bond order:
// the force on j (if the range owns it), the held first disk, the sums in their blocks.
void add_staged_bonds(const std::int32_t* __restrict bi, const std::int32_t* __restrict bj, std::size_t c0,
                      std::size_t c1, const BondStage& st, std::size_t disk_end, Vec2* __restrict force,
                      double* __restrict moment, HeldDisk& held, BondPartials& partials) {
    HeldDisk h = held;
    FastPath::BondPartial sum = partials.current;
    for (std::size_t k = c0; k < c1; ++k) {
        const std::size_t q = k - c0;
        const std::int32_t i = bi[k], j = bj[k];
        if (!partials.open || k % B == 0 || static_cast<std::size_t>(i) / B != partials.disk_block) {
            partials.current = sum;
            partials.at(k, i);
            sum = partials.current;
        }
        if (i != h.disk) {
            if (h.disk >= 0) {
                force[h.disk] = h.f;
                moment[h.disk] = h.m;
            }
            h.disk = i;
            h.f = force[i];
            h.m = moment[i];
        }
        sum.dissipated += st.dissipated[q];
        sum.stress += Mat2{st.sxx[q], st.sxy[q], st.syx[q], st.syy[q]};
        const Vec2 fj{st.fx[q], st.fy[q]};
        if (static_cast<std::size_t>(j) < disk_end) {
            force[j] += fj;
            moment[j] += st.mj[q];
        }
        h.f -= fj;
        h.m += st.mi[q];
    }
    partials.current = sum;
    held = h;
}
#endif

}  // namespace

// ---- 3. contacts and bonds ------------------------------------------------------------------

void FastPath::prepare_bonds(const World& world) {
    const auto& bd = world.bonds;
    const std::size_t n = world.disks.size();
    if (prepared_bonds_ == bd.size() && prepared_bond_disks_ == n && prepared_bond_partition_ == partition_) return;
    // sorted by first disk with i < j (bond_close_pairs and the lattices make them so): the
    // ranges of the contacts own them too; else a gather by disk
    bonds_sorted_ = true;
    for (std::size_t k = 0; k < bd.size() && bonds_sorted_; ++k)
        bonds_sorted_ = bd.i[k] < bd.j[k] && (k == 0 || bd.i[k - 1] <= bd.i[k]);
    const int R = contact_ranges_;
    bond_first_.assign(static_cast<std::size_t>(R) + 1, bd.size());
    bond_incoming_.assign(static_cast<std::size_t>(R), {});
    bond_offset_.clear();
    bond_entry_.clear();
    if (bonds_sorted_) {
        for (int r = 0; r < R; ++r)
            bond_first_[r] = static_cast<std::size_t>(
                std::lower_bound(bd.i.begin(), bd.i.end(), static_cast<std::int32_t>(disk_first_[r])) - bd.i.begin());
        if (R > 1) {
            int ri = 0;
            for (std::size_t k = 0; k < bd.size(); ++k) {
                while (ri + 1 < R && k >= bond_first_[ri + 1]) ++ri;
                const std::size_t j = static_cast<std::size_t>(bd.j[k]);
                if (j < disk_first_[ri + 1]) continue;
                const int rj =
                    static_cast<int>(std::upper_bound(disk_first_.begin(), disk_first_.end(), j) - disk_first_.begin()) - 1;
                bond_incoming_[rj].push_back(static_cast<std::int32_t>(k));
            }
        }
    } else {
        bond_offset_.assign(n + 1, 0);
        for (std::size_t k = 0; k < bd.size(); ++k) {
            ++bond_offset_[static_cast<std::size_t>(bd.i[k]) + 1];
            ++bond_offset_[static_cast<std::size_t>(bd.j[k]) + 1];
        }
        for (std::size_t q = 0; q < n; ++q) bond_offset_[q + 1] += bond_offset_[q];
        bond_entry_.resize(2 * bd.size());
        std::vector<std::int32_t> fill(bond_offset_.begin(), bond_offset_.end() - 1);
        for (std::size_t k = 0; k < bd.size(); ++k) {
            bond_entry_[fill[bd.i[k]]++] = static_cast<std::int32_t>(2 * k);
            bond_entry_[fill[bd.j[k]]++] = static_cast<std::int32_t>(2 * k + 1);
        }
        bond_force_.resize(bd.size());
    }
    prepared_bonds_ = bd.size();
    prepared_bond_disks_ = n;
    prepared_bond_partition_ = partition_;
}

void FastPath::forces(World& world, const Controls& controls, StressSums& stress, std::size_t& touching,
                      std::vector<std::uint8_t>& broken, std::int64_t list_version) {
    auto& d = world.disks;
    auto& P = world.pairs;
    auto& bd = world.bonds;
    const std::size_t n = d.size();
    const std::size_t nbonds = bd.size();
    prepare_contacts(world, list_version);
    if (nbonds > 0) prepare_bonds(world);
    broken.assign(nbonds, 0);

    // contacts
    const auto& mat = world.disk_material;
    ContactSetup s;
    s.law = LinearContactLaw{mat.kn, mat.ks, mat.friction};
    s.zeta_n = controls.viscous_damping.value_or(mat.damping_ratio);
    s.zeta_s = controls.viscous_damping.value_or(mat.shear_damping_ratio);
    s.dt = world.dt;
    s.L = world.velocity_gradient;
    s.zero_L = is_zero(s.L);
    s.cell = world.cell;
    s.damped = s.zeta_n > 0.0 || s.zeta_s > 0.0;
    s.simd = simd_;
    s.n = n;
    if (s.damped && n > 0) {
        if (uniform_mass_ < 0) uniform_mass_ = masses_uniform(world) ? 1 : 0;
        s.uniform = uniform_mass_ == 1;
        if (s.uniform) {
            const double meff = 1.0 / (d.inv_mass[0] + d.inv_mass[0]);
            s.cn = viscous_coefficient(s.zeta_n, meff, s.law.kn);
            s.cs = viscous_coefficient(s.zeta_s, meff, s.law.ks);
        }
    }
    uniform_mass_ = -1;  // the next step's integration checks again
    s.x = d.position.data();
    s.v = d.velocity.data();
    s.w = d.omega.data();
    s.r = d.radius.data();
    s.im = d.inv_mass.data();
    s.pi = P.i.data();
    s.pj = P.j.data();
    Vec2* force = d.force.data();
    double* moment = d.moment.data();
    double* history = P.shear_force.data();
    const int R = contact_ranges_;
    const std::size_t nb = blocks_of(n);
    block_stress_.assign(nb, Mat2{});
    block_a_.assign(nb, 0.0);
    block_b_.assign(nb, 0.0);
    range_count_.assign(static_cast<std::size_t>(R), 0);

    // bonds
    const auto& materials = world.bond_materials;
    std::vector<MaterialFlags> flags(materials.size());
    for (std::size_t q = 0; q < materials.size(); ++q)
        flags[q] = {materials[q].model == BondModel::trent, materials[q].breakable,
                    controls.viscous_damping.value_or(materials[q].damping_ratio)};
#if DEMBOND_AVX512
    BondMaterialLanes bond_lanes;
    for (const MaterialFlags& f : flags) {
        bond_lanes.trent.push_back(f.trent ? 1 : 0);
        bond_lanes.breakable.push_back(f.breakable ? 1 : 0);
        bond_lanes.zeta.push_back(f.zeta);
    }
#endif
    constexpr std::size_t kBondChunk = 256;
    BondSetup bs{bd.i.data(), bd.j.data(), bd.material.data(), bd.breakable.data(), bd.radius.data(),
                 bd.alpha.data(), bd.delta.data(), bd.rest_length.data(), bd.kn0.data(), bd.ks0.data(),
                 bd.kr0.data(), bd.beta.data(), bd.shear.data(), bd.rolling.data(), bd.fn.data(),
                 bd.fs.data(), bd.moment.data(), flags.data(), materials.data(), s.x, s.v, s.w, s.r, s.im,
                 s.L, s.zero_L, s.cell, s.dt};
    const bool scatter_bonds = nbonds > 0 && bonds_sorted_;
    const int RB = nbonds == 0 ? 0 : scatter_bonds ? R : range_count(threads_, std::max(nbonds, n));
    range_partials_.resize(static_cast<std::size_t>(std::max(RB, 1)));
    range_released_.resize(static_cast<std::size_t>(std::max(RB, 1)));
    range_breaks_.resize(static_cast<std::size_t>(std::max(RB, 1)));
    range_incoming_.resize(static_cast<std::size_t>(R));
    range_broken_.assign(static_cast<std::size_t>(std::max(RB, 1)), 0);
    const std::int64_t step = world.step;
    const double time = world.time;
    std::uint8_t* gone = broken.data();

    // The bonds a range owns, in order, scattered to its disks (kScatter) or into the records
    // that the disks gather (else); the sums in their blocks, releases and breaks in order.
    auto own_bonds = [&](int r, std::size_t k0, std::size_t k1, std::size_t disk_end, bool scatter) {
        BondSetup b = bs;
        BondPartials partials;
        partials.out = &range_partials_[r];
        partials.out->clear();
        auto& released = range_released_[r];
        auto& breaks = range_breaks_[r];
        released.clear();
        breaks.clear();
        std::size_t nbroken = 0;
        BondOut o;
        HeldDisk held;
        auto apply = [&](std::size_t k, std::int32_t i, std::int32_t j, Vec2 fj, double mi, double mj) {
            if (scatter) {
                if (i != held.disk) {
                    if (held.disk >= 0) {
                        force[held.disk] = held.f;
                        moment[held.disk] = held.m;
                    }
                    held = HeldDisk{i, force[i], moment[i]};
                }
                if (static_cast<std::size_t>(j) < disk_end) {
                    force[j] += fj;
                    moment[j] += mj;
                }
                held.f -= fj;
                held.m += mi;
            } else {
                bond_force_[k] = BondForce{fj, mi, mj};
            }
        };
#if DEMBOND_AVX512
        BondStage st;
        const CellKind kind = b.cell.kind();
        const bool simd = simd_ && kind != CellKind::general;
#endif
        for (std::size_t c0 = k0; c0 < k1; c0 += kBondChunk) {
            const std::size_t c1 = std::min(k1, c0 + kBondChunk);
#if DEMBOND_AVX512
            const std::size_t groups = simd ? (c1 - c0) / 8 : 0;
            bool all_done = groups * 8 == c1 - c0;
            for (std::size_t g = 0; g < groups; ++g) {
                st.done[g] = kind == CellKind::open
                                 ? bonds8_avx512<CellKind::open>(b, bond_lanes, n, c0 + 8 * g, st, 8 * g)
                                 : bonds8_avx512<CellKind::periodic_box>(b, bond_lanes, n, c0 + 8 * g, st, 8 * g);
                all_done = all_done && st.done[g];
            }
            if (all_done && groups > 0 && scatter) {
                add_staged_bonds(b.bi, b.bj, c0, c1, st, disk_end, force, moment, held, partials);
                continue;
            }
#endif
            for (std::size_t k = c0; k < c1; ++k) {
                const std::int32_t i = b.bi[k], j = b.bj[k];
                partials.at(k, i);
#if DEMBOND_AVX512
                if (const std::size_t q = k - c0; q / 8 < groups && st.done[q / 8]) {
                    partials.current.dissipated += st.dissipated[q];
                    partials.current.stress += Mat2{st.sxx[q], st.sxy[q], st.syx[q], st.syy[q]};
                    apply(k, i, j, Vec2{st.fx[q], st.fy[q]}, st.mi[q], st.mj[q]);
                    continue;
                }
#endif
                const bool intact = evaluate_bond<true>(b, k, o);
                if (o.u.released != 0.0 || o.u.surface != 0.0) released.push_back({o.u.released, o.u.surface});
                if (!intact) {
                    gone[k] = 1;
                    ++nbroken;
                    breaks.push_back(BreakRecord{step + 1, time + b.dt, i, j, b.cell.wrap(o.mid), o.u.mode});
                    continue;
                }
                partials.current.dissipated += o.dissipated;
                partials.current.stress += outer(o.b, -o.fj);
                apply(k, i, j, o.fj, o.mi, o.mj);
            }
        }
        if (held.disk >= 0) {
            force[held.disk] = held.f;
            moment[held.disk] = held.m;
        }
        partials.finish();
        range_broken_[r] = nbroken;
    };

    // Phase A: each range clears its disks and adds the pairs reaching in from earlier
    // ranges (they come first in its disks' serial order), from the histories before the
    // step; and evaluates the bonds reaching in, to add them after its contacts.
    parallel_ranges(pool_.get(), R, [&](int r) {
        const std::size_t a = disk_first_[r], e = disk_first_[r + 1];
        std::fill(force + a, force + e, Vec2{});
        std::fill(moment + a, moment + e, 0.0);
        double unused_d = 0.0, unused_f = 0.0;
        for (const std::int32_t kk : incoming_[r]) {
            const std::size_t k = static_cast<std::size_t>(kk);
            const std::int32_t i = s.pi[k], j = s.pj[k];
            const Vec2 b = s.cell.minimum_image(s.x[j] - s.x[i]);
            const double rsum = s.r[i] + s.r[j];
            const double dist2 = norm2(b);
            if (dist2 >= rsum * rsum) continue;
            const PairForce p = touching_pair<false>(s, i, j, b, dist2, rsum, history[k], unused_d, unused_f);
            force[j] += p.fj;
            moment[j] -= p.mj;
        }
        auto& in = range_incoming_[r];
        in.clear();
        if (scatter_bonds) {
            BondOut o;
            for (const std::int32_t kk : bond_incoming_[r]) {
                const bool intact = evaluate_bond<false>(bs, static_cast<std::size_t>(kk), o);
                in.push_back(IncomingBond{intact ? o.fj : Vec2{}, intact ? o.mj : 0.0, bs.bj[kk], intact});
            }
        }
    });
    // Phase B: each range's own pairs in order, then the bonds reaching in, then its own bonds.
    const bool energy = s.dt > 0.0;
    parallel_ranges(pool_.get(), R, [&](int r) {
        const std::size_t k0 = pair_first_[r], k1 = pair_first_[r + 1], e = disk_first_[r + 1];
        auto run = [&]<bool kEnergy, CellKind K>() {
            return contact_range<kEnergy, K>(s, k0, k1, e, history, force, moment, block_stress_.data(),
                                             block_a_.data(), block_b_.data());
        };
        std::size_t count;
        switch (s.cell.kind()) {
            case CellKind::open:
                count = energy ? run.operator()<true, CellKind::open>() : run.operator()<false, CellKind::open>();
                break;
            case CellKind::periodic_box:
                count = energy ? run.operator()<true, CellKind::periodic_box>()
                               : run.operator()<false, CellKind::periodic_box>();
                break;
            default:
                count = energy ? run.operator()<true, CellKind::general>() : run.operator()<false, CellKind::general>();
        }
        range_count_[r] = count;
        if (scatter_bonds) {
            for (const IncomingBond& in : range_incoming_[r]) {
                if (!in.intact) continue;
                force[in.j] += in.fj;
                moment[in.j] += in.mj;
            }
            own_bonds(r, bond_first_[r], bond_first_[r + 1], e, true);
        }
    });
    // Bonds in any order: evaluated by bond ranges into records, gathered per disk in bond order.
    if (nbonds > 0 && !scatter_bonds) {
        parallel_ranges(pool_.get(), RB, [&](int r) {
            own_bonds(r, range_start(nbonds, RB, r, B), range_start(nbonds, RB, r + 1, B), 0, false);
        });
        const int Rd = range_count(threads_, n);
        parallel_ranges(pool_.get(), Rd, [&](int r) {
            const std::size_t a = range_start(n, Rd, r), e = range_start(n, Rd, r + 1);
            for (std::size_t q = a; q < e; ++q) {
                const std::int32_t o0 = bond_offset_[q], o1 = bond_offset_[q + 1];
                if (o0 == o1) continue;
                Vec2 f = force[q];
                double m = moment[q];
                for (std::int32_t o = o0; o < o1; ++o) {
                    const std::int32_t entry = bond_entry_[o];
                    const std::size_t k = static_cast<std::size_t>(entry >> 1);
                    if (gone[k]) continue;
                    const BondForce& bf = bond_force_[k];
                    if (entry & 1) {
                        f += bf.f;
                        m += bf.mj;
                    } else {
                        f -= bf.f;
                        m += bf.mi;
                    }
                }
                force[q] = f;
                moment[q] = m;
            }
        });
    }

    // the sums, in block order
    Mat2 sum;
    double dissipated = 0.0, friction = 0.0;
    for (std::size_t b = 0; b < nb; ++b) {
        sum += block_stress_[b];
        dissipated += block_a_[b];
        friction += block_b_[b];
    }
    std::size_t count = 0;
    for (std::size_t c : range_count_) count += c;
    stress.contact = sum;
    touching = count;
    world.damping_work += dissipated;
    world.friction_work += friction;
    Mat2 bond_sum;
    double bond_dissipated = 0.0;
    std::size_t nbroken = 0;
    for (int r = 0; r < RB; ++r) {
        for (const BondPartial& p : range_partials_[r]) {
            bond_sum += p.stress;
            bond_dissipated += p.dissipated;
        }
        for (const Released& e : range_released_[r]) {
            world.fracture_work += e.fracture;
            world.surface_work += e.surface;
        }
        world.breaks.insert(world.breaks.end(), range_breaks_[r].begin(), range_breaks_[r].end());
        nbroken += range_broken_[r];
    }
    stress.bond = bond_sum;
    world.damping_work += bond_dissipated;
    if (nbroken > 0) {
        world.bonds_broken += static_cast<std::int64_t>(nbroken);
        bd.erase_flagged(broken);
    }
}

}  // namespace dembond
