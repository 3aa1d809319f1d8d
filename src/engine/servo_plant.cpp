// The servos' plant (servo_plant.hpp): the terms per item and their sums per block on the
// step's threads, the block sums in block order on one.
#include "engine/servo_plant.hpp"

#include <algorithm>
#include <cmath>

#include "bond/bond_law.hpp"
#include "bond/damage_memo.hpp"
#include "bond/trent_secant.hpp"
#include "contact/hertz_mindlin.hpp"
#include "engine/kernels.hpp"
#include "engine/kernels_avx512.hpp"
#include "core/parallel.hpp"

namespace dembond {

namespace {

constexpr std::size_t B = kReductionBlock;

// The normal stiffness of a touching Hertz contact, dF/d(overlap), at its present overlap
// (a linear contact's term is kernels::linear_contact_term). dist2: the squared centre distance.
double hertz_contact_stiffness(const DiskMaterial& m, double ri, double rj, double dist2) {
    return hertz_normal_stiffness(hertz_mindlin_law(m), effective_radius(ri, rj), ri + rj - std::sqrt(dist2));
}

// Moves the pair terms of one block that add something (k l^2 not +-0, or with the components
// a normal that is not finite: 0 times it is NaN, as for touching disks with the same centre)
// to the block's front, in item order, with their spring and normal, and returns how many
// there are. The others add +-0 to every sum, which leaves the block's sums as they are
// (below), so this changes no bit; but the sums are chains of additions, one adder latency
// per item, and about half the pairs of a neighbour list do not touch: a small sample's plant
// was a tenth of its step.
std::size_t keep_touching_terms(double* __restrict k_l2, double* __restrict spring, double* __restrict nx,
                                double* __restrict ny, std::size_t n) {
    std::size_t kept = 0, q = 0;
#if DEMBOND_AVX512
    // 8 at a time: every entry a store can reach (kept <= q) is loaded before it. Compressed in
    // a register and stored under a mask of the kept count (a compressing store to memory is
    // slow on AMD's Zen cores).
    const auto put = [](double* to, __mmask8 keep, __mmask8 first, __m512d v) {
        _mm512_mask_storeu_pd(to, first, _mm512_maskz_compress_pd(keep, v));
    };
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
#endif
    for (; q < n; ++q) {
        const double term = k_l2[q];
        bool keep = term != 0.0;  // NaN is kept, as above
        k_l2[kept] = term;
        if (spring) {
            const double x = nx[q], y = ny[q];
            keep = keep || !std::isfinite(x) || !std::isfinite(y);
            spring[kept] = spring[q];
            nx[kept] = x;
            ny[kept] = y;
        }
        kept += keep;
    }
    return kept;
}

}  // namespace

#if DEMBOND_AVX512
// The terms of pairs [lo, hi) of a linear contact law in an open or periodic-box cell, 8 at a
// time: the scalar loop's image, test and products lane by lane (k l^2 = kn d^2, the normal
// b / |b|). A group whose image needs Cell's full form goes to `scalar`. Returns the first
// pair left over (fewer than 8).
template <CellKind K, class Scalar>
std::size_t linear_pair_terms8(const World& world, std::size_t lo, std::size_t hi, double* __restrict k_l2,
                               double* __restrict spring_k_l2, double* __restrict nx, double* __restrict ny,
                               Scalar&& scalar) {
    using namespace avx512;
    const kernels::CellImage8<K> image(world.cell);
    const Vec2* x = world.disks.position.data();
    const double* radius = world.disks.radius.data();
    const std::int32_t* pi = world.pairs.i.data();
    const std::int32_t* pj = world.pairs.j.data();
    const __m512d kn = _mm512_set1_pd(world.disk_material.kn);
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
#endif

double* ServoPlant::pair_terms(const World& world) {
    k_l2_.resize(world.pairs.size() + world.bonds.size());
    return k_l2_.data();
}

PlantStiffness ServoPlant::measure(const World& world, bool components, double V, DamageFactorMemo* memo,
                                   ThreadPool* pool, bool pair_terms_given) {
    const auto& d = world.disks;
    const auto& pr = world.pairs;
    const auto& bd = world.bonds;
    const std::size_t n_pairs = pr.size(), n_items = n_pairs + bd.size();
    k_l2_.resize(n_items);
    if (components)
        for (auto* v : {&spring_k_l2_, &normal_x_, &normal_y_}) v->resize(n_items);
    if (memo) memo->resize(bd.size());  // entry k is written by the range holding bond k only

    // Each term depends on its item only, so any split into ranges gives the same terms. The
    // arrays are read and written through local pointers: with the scratch written through the
    // members, the compiler reloaded every array's address at every item (a store to a double
    // may alias them), which made this pass slower than the serial loop it replaces.
    const Cell cell = world.cell;
    const DiskMaterial& disk_material = world.disk_material;
    const Vec2* __restrict x = d.position.data();
    const double* __restrict radius = d.radius.data();
    double* __restrict k_l2_out = k_l2_.data();
    double* __restrict spring_out = components ? spring_k_l2_.data() : nullptr;
    double* __restrict nx_out = components ? normal_x_.data() : nullptr;
    double* __restrict ny_out = components ? normal_y_.data() : nullptr;
    auto scalar_pairs = [&](std::size_t lo, std::size_t hi) {
        const std::int32_t* __restrict pi = pr.i.data();
        const std::int32_t* __restrict pj = pr.j.data();
        for (std::size_t k = lo; k < hi; ++k) {
            const Vec2 b = cell.minimum_image(x[pj[k]] - x[pi[k]]);
            const double ri = radius[pi[k]], rj = radius[pj[k]];
            const double rs = ri + rj;
            double k_l2 = 0.0;
            Vec2 n{};
            if (norm2(b) < rs * rs) {
                k_l2 = disk_material.contact_model == ContactModel::linear
                           ? kernels::linear_contact_term(disk_material.kn, norm2(b), rs)
                           : hertz_contact_stiffness(disk_material, ri, rj, norm2(b)) * norm2(b);
                if (spring_out) n = b / norm(b);
            }
            k_l2_out[k] = k_l2;
            if (!spring_out) continue;
            spring_out[k] = k_l2;
            nx_out[k] = n.x;
            ny_out[k] = n.y;
        }
    };
    auto pairs = [&](std::size_t lo, std::size_t hi) {
#if DEMBOND_AVX512
        if (disk_material.contact_model == ContactModel::linear) {
            if (cell.kind() == CellKind::periodic_box)
                lo = linear_pair_terms8<CellKind::periodic_box>(world, lo, hi, k_l2_out, spring_out, nx_out, ny_out,
                                                               scalar_pairs);
            else if (cell.kind() == CellKind::open)
                lo = linear_pair_terms8<CellKind::open>(world, lo, hi, k_l2_out, spring_out, nx_out, ny_out,
                                                        scalar_pairs);
        }
#endif
        scalar_pairs(lo, hi);
    };
    auto scalar_bonds = [&](std::size_t lo, std::size_t hi) {
        const std::int32_t* __restrict bi = bd.i.data();
        const std::int32_t* __restrict bj = bd.j.data();
        const std::int32_t* __restrict material = bd.material.data();
        const double *__restrict alpha = bd.alpha.data(), *__restrict beta = bd.beta.data(),
                     *__restrict delta = bd.delta.data(), *__restrict kn0 = bd.kn0.data(),
                     *__restrict rest = bd.rest_length.data();
        for (std::size_t k = lo; k < hi; ++k) {
            const BondMaterial& m = world.bond_materials[material[k]];
            const double factor = present_stiffness_factors(m, alpha[k], beta[k], delta[k], memo, k).normal;
            const double k_l2 = kn0[k] * factor * rest[k] * rest[k];
            k_l2_out[n_pairs + k] = k_l2;
            if (!spring_out) continue;
            const Vec2 b = cell.minimum_image(x[bj[k]] - x[bi[k]]);
            const bool has_normal = norm2(b) > 0.0;
            const Vec2 n = has_normal ? b / norm(b) : Vec2{};
            spring_out[n_pairs + k] = has_normal ? k_l2 : 0.0;
            nx_out[n_pairs + k] = n.x;
            ny_out[n_pairs + k] = n.y;
        }
    };
#if DEMBOND_AVX512
    linear_trent_.resize(world.bond_materials.size());
    for (std::size_t q = 0; q < world.bond_materials.size(); ++q)
        linear_trent_[q] = visit_bond_law(
            world.bond_materials[q], [](const TrentCement& c) { return c.damage_law == DamageLaw::linear; },
            [](const LinearBondSprings&) { return false; });
#endif
    auto bonds = [&](std::size_t lo, std::size_t hi) {
#if DEMBOND_AVX512
        if (cell.kind() == CellKind::periodic_box)
            lo = linear_bond_terms8<CellKind::periodic_box>(world, linear_trent_, lo, hi, k_l2_out + n_pairs,
                                                           spring_out ? spring_out + n_pairs : nullptr,
                                                           nx_out ? nx_out + n_pairs : nullptr,
                                                           ny_out ? ny_out + n_pairs : nullptr, scalar_bonds);
        else if (cell.kind() == CellKind::open)
            lo = linear_bond_terms8<CellKind::open>(world, linear_trent_, lo, hi, k_l2_out + n_pairs,
                                                    spring_out ? spring_out + n_pairs : nullptr,
                                                    nx_out ? nx_out + n_pairs : nullptr,
                                                    ny_out ? ny_out + n_pairs : nullptr, scalar_bonds);
#endif
        scalar_bonds(lo, hi);
    };
    // Each range computes its items' terms and then their partial sums per block of
    // kReductionBlock items by item number (the pairs' blocks, then the bonds'), in item order;
    // the block sums are added in block order below (the plant's rule in parallel.hpp), so the
    // sums are the same bits for any thread count, and the ranges add them side by side.
    const std::size_t n_bonds = bd.size(), pair_blocks = (n_pairs + B - 1) / B, bond_blocks = (n_bonds + B - 1) / B;
    block_sums_.assign(pair_blocks + bond_blocks, PlantStiffness{});
    // Each block's sums are chains of additions, whose time is the adder's latency per item:
    // G blocks are added side by side, item q of each in turn (their chains independent, each
    // still in item order), and the components' five sums with K's in one loop.
    const auto add_term = [&]<bool kComponents>(PlantStiffness& s, std::size_t k) {
        s.K += k_l2_out[k];
        if constexpr (kComponents) {
            const double k_l2 = spring_out[k];
            const double xx = nx_out[k] * nx_out[k], yy = ny_out[k] * ny_out[k], xy = nx_out[k] * ny_out[k];
            s.c_xxxx += k_l2 * xx * xx;
            s.c_yyyy += k_l2 * yy * yy;
            s.c_xxyy += k_l2 * xx * yy;
            s.c_xxxy += k_l2 * xx * xy;
            s.c_yyxy += k_l2 * yy * xy;
        }
    };
    // G blocks from b0 side by side, block b holding block_items_[b] terms from its start
    const auto add_group = [&]<std::size_t G, bool kComponents>(std::size_t item0, std::size_t b0,
                                                                const std::size_t* items, PlantStiffness* block) {
        std::size_t common = items[b0 / B];
        for (std::size_t g = 1; g < G; ++g) common = std::min(common, items[b0 / B + g]);
        PlantStiffness s[G];
        for (std::size_t q = 0; q < common; ++q)
            for (std::size_t g = 0; g < G; ++g) add_term.template operator()<kComponents>(s[g], item0 + b0 + g * B + q);
        for (std::size_t g = 0; g < G; ++g)
            for (std::size_t q = common; q < items[b0 / B + g]; ++q)
                add_term.template operator()<kComponents>(s[g], item0 + b0 + g * B + q);
        for (std::size_t g = 0; g < G; ++g) block[(b0 + g * B) / B] = s[g];
    };
    // the blocks of [lo, hi) (lo on a block boundary) in groups of 8, 4, 2 and 1 (a sample of a
    // few blocks gains as much as a large one)
    const auto add_blocks_of = [&]<bool kComponents>(std::size_t item0, std::size_t lo, std::size_t hi,
                                                     const std::size_t* items, PlantStiffness* block) {
        for (std::size_t b0 = lo; b0 < hi;) {
            const std::size_t left = (hi - b0 + B - 1) / B;
            // (with the components 2 at a time: 6 sums a block, 12 chains fill the adders)
            const std::size_t G = kComponents ? (left >= 2 ? 2 : 1) : left >= 8 ? 8 : left >= 4 ? 4 : left >= 2 ? 2 : 1;
            if constexpr (!kComponents) {
                if (G == 8) add_group.template operator()<8, false>(item0, b0, items, block);
                if (G == 4) add_group.template operator()<4, false>(item0, b0, items, block);
            }
            if (G == 2) add_group.template operator()<2, kComponents>(item0, b0, items, block);
            if (G == 1) add_group.template operator()<1, kComponents>(item0, b0, items, block);
            b0 = std::min(hi, b0 + G * B);
        }
    };
    const auto add_blocks = [&](std::size_t item0, std::size_t lo, std::size_t hi, const std::size_t* items,
                                PlantStiffness* block) {
        if (components) add_blocks_of.template operator()<true>(item0, lo, hi, items, block);
        else add_blocks_of.template operator()<false>(item0, lo, hi, items, block);
    };
    // the terms each block sums: a pair block's touching ones (keep_touching_terms), all of a bond block's
    block_items_.resize(pair_blocks + bond_blocks);
    std::size_t* const pair_items = block_items_.data();
    std::size_t* const bond_items = block_items_.data() + pair_blocks;
    const int ranges = pool ? pool->threads() : 1;
    parallel_ranges(pool, ranges, [&](int r) {
        const std::size_t p0 = range_start(n_pairs, ranges, r, B), p1 = range_start(n_pairs, ranges, r + 1, B);
        const std::size_t q0 = range_start(n_bonds, ranges, r, B), q1 = range_start(n_bonds, ranges, r + 1, B);
        if (!pair_terms_given || components) pairs(p0, p1);
        for (std::size_t b0 = p0; b0 < p1; b0 += B)
            pair_items[b0 / B] = keep_touching_terms(k_l2_out + b0, spring_out ? spring_out + b0 : nullptr,
                                                     nx_out ? nx_out + b0 : nullptr, ny_out ? ny_out + b0 : nullptr,
                                                     std::min(p1, b0 + B) - b0);
        add_blocks(0, p0, p1, pair_items, block_sums_.data());
        bonds(q0, q1);
        for (std::size_t b0 = q0; b0 < q1; b0 += B) bond_items[b0 / B] = std::min(q1, b0 + B) - b0;
        add_blocks(n_pairs, q0, q1, bond_items, block_sums_.data() + pair_blocks);
    });

    // A sum that starts at +0 is never -0 (rounding to nearest, x + (-x) is +0), so adding a
    // +-0 term (a pair not touching; a term without a normal adds +-0 products) leaves it as it
    // is: the block sums that skip such pairs (keep_touching_terms) have the bits of a loop over
    // every item.
    PlantStiffness c;
    for (const PlantStiffness& s : block_sums_) {
        c.K += s.K;
        c.c_xxxx += s.c_xxxx;
        c.c_yyyy += s.c_yyyy;
        c.c_xxyy += s.c_xxyy;
        c.c_xxxy += s.c_xxxy;
        c.c_yyxy += s.c_yyxy;
    }
    c.K /= V;
    for (double* v : {&c.c_xxxx, &c.c_yyyy, &c.c_xxyy, &c.c_xxxy, &c.c_yyxy}) *v /= V;
    return c;
}

}  // namespace dembond
