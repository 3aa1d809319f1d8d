// The servos' plant (servo_plant.hpp): the terms per item and their sums per block on the
// step's threads, the block sums in block order on one.
#include "engine/servo_plant.hpp"

#include <algorithm>
#include <cmath>

#include "bond/bond_law.hpp"
#include "bond/damage_memo.hpp"
#include "bond/trent_secant.hpp"
#include "contact/contact_laws.hpp"
#include "core/parallel.hpp"
#include "engine/kernels.hpp"
#include "engine/simd.hpp"

namespace dembond {

namespace {

constexpr std::size_t B = kReductionBlock;

// Moves the pair terms of one block that add something (k l^2 not +-0, or with the components
// a normal that is not finite: 0 times it is NaN, as for touching disks with the same centre)
// to the block's front, in item order, with their spring and normal, and returns how many
// there are. The others add +-0 to every sum, which leaves the block's sums as they are
// (plant_of), so this changes no bit; but the sums are chains of additions, one adder latency
// per item, and about half the pairs of a neighbour list do not touch (docs/performance.md).
std::size_t keep_touching_terms(double* __restrict k_l2, double* __restrict spring, double* __restrict nx,
                                double* __restrict ny, std::size_t n) {
    std::size_t kept = 0;
    std::size_t q = simd::keep_touching_terms(k_l2, spring, nx, ny, n, kept);  // 8 at a time, where it can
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

// The per-item scratch arrays of a measure (the pairs, then the bonds, or a part of them from
// some item on): k l^2, and with the components (else null) k l^2 again and the unit normal.
// Each function below reads them into local restrict pointers, so that a store to a double
// cannot be taken to alias the arrays' addresses (docs/performance.md).
struct Terms {
    double* k_l2;
    double* spring;
    double* nx;
    double* ny;
    // the arrays from item `first` on
    Terms from(std::size_t first) const {
        return {k_l2 + first, spring ? spring + first : nullptr, nx ? nx + first : nullptr, ny ? ny + first : nullptr};
    }
};

// The terms of the pairs [lo, hi) of the law Law, one at a time: k l^2 with k the contact's
// normal stiffness dF/d(overlap) at its present overlap.
template <class Law>
void scalar_pair_terms(const World& world, Terms t, std::size_t lo, std::size_t hi) {
    const Cell cell = world.cell;
    const typename Law::Pass law = Law::pass(world.disk_material, {});
    const Vec2* __restrict x = world.disks.position.data();
    const double* __restrict radius = world.disks.radius.data();
    double* __restrict k_l2_out = t.k_l2;
    double* __restrict spring_out = t.spring;
    double* __restrict nx_out = t.nx;
    double* __restrict ny_out = t.ny;
    const std::int32_t* __restrict pi = world.pairs.i.data();
    const std::int32_t* __restrict pj = world.pairs.j.data();
    for (std::size_t k = lo; k < hi; ++k) {
        const Vec2 b = cell.minimum_image(x[pj[k]] - x[pi[k]]);
        const double ri = radius[pi[k]], rj = radius[pj[k]];
        const double rs = ri + rj;
        double k_l2 = 0.0;
        Vec2 n{};
        if (norm2(b) < rs * rs) {
            k_l2 = Law::normal_stiffness(law, effective_radius(ri, rj), rs - std::sqrt(norm2(b))) * norm2(b);
            if (spring_out) n = b / norm(b);
        }
        k_l2_out[k] = k_l2;
        if (!spring_out) continue;
        spring_out[k] = k_l2;
        nx_out[k] = n.x;
        ny_out[k] = n.y;
    }
}

// The terms of the pairs [lo, hi): the AVX-512 kernel's where it can, the rest one at a time.
void terms_of_pairs(const World& world, Terms t, std::size_t lo, std::size_t hi) {
    visit_contact_law(world.disk_material.contact_model, [&]<class Law>() {
        const auto scalar = [&](std::size_t a, std::size_t e) { scalar_pair_terms<Law>(world, t, a, e); };
        lo = simd::plant_pair_terms(world, lo, hi, t.k_l2, t.spring, t.nx, t.ny, scalar);
        scalar_pair_terms<Law>(world, t, lo, hi);
    });
}

// The terms of the bonds [lo, hi) (t: the arrays from the first bond's item), one at a time.
void scalar_bond_terms(const World& world, DamageFactorMemo* memo, Terms t, std::size_t lo, std::size_t hi) {
    const BondArrays& bd = world.bonds;
    const Cell cell = world.cell;
    const Vec2* __restrict x = world.disks.position.data();
    double* __restrict k_l2_out = t.k_l2;
    double* __restrict spring_out = t.spring;
    double* __restrict nx_out = t.nx;
    double* __restrict ny_out = t.ny;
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
        k_l2_out[k] = k_l2;
        if (!spring_out) continue;
        const Vec2 b = cell.minimum_image(x[bj[k]] - x[bi[k]]);
        const bool has_normal = norm2(b) > 0.0;
        const Vec2 n = has_normal ? b / norm(b) : Vec2{};
        spring_out[k] = has_normal ? k_l2 : 0.0;
        nx_out[k] = n.x;
        ny_out[k] = n.y;
    }
}

// The terms of the bonds [lo, hi) (t as above): the AVX-512 kernel's where all of a group of 8
// are Trent bonds under the linear damage law (`linear_trent`, per material), the rest one at a
// time.
void terms_of_bonds(const World& world, const std::vector<std::uint8_t>& linear_trent, DamageFactorMemo* memo, Terms t,
                std::size_t lo, std::size_t hi) {
    const auto scalar = [&](std::size_t a, std::size_t e) { scalar_bond_terms(world, memo, t, a, e); };
    lo = simd::plant_bond_terms(world, linear_trent, lo, hi, t.k_l2, t.spring, t.nx, t.ny, scalar);
    scalar_bond_terms(world, memo, t, lo, hi);
}

// Each block's sums are chains of additions, whose time is the adder's latency per item: G
// blocks are added side by side, item q of each in turn (their chains independent, each still
// in item order), and the components' five sums with K's in one loop.
template <bool kComponents>
[[gnu::always_inline]] inline void add_term(PlantStiffness& s, const Terms& t, std::size_t k) {
    s.K += t.k_l2[k];
    if constexpr (kComponents) {
        const double k_l2 = t.spring[k];
        const double xx = t.nx[k] * t.nx[k], yy = t.ny[k] * t.ny[k], xy = t.nx[k] * t.ny[k];
        s.c_xxxx += k_l2 * xx * xx;
        s.c_yyyy += k_l2 * yy * yy;
        s.c_xxyy += k_l2 * xx * yy;
        s.c_xxxy += k_l2 * xx * xy;
        s.c_yyxy += k_l2 * yy * xy;
    }
}

// G blocks from b0 side by side (items from item0 + b0), block b holding items[b] terms from
// its start
template <std::size_t G, bool kComponents>
void add_group(Terms t, std::size_t item0, std::size_t b0, const std::size_t* items, PlantStiffness* block) {
    std::size_t common = items[b0 / B];
    for (std::size_t g = 1; g < G; ++g) common = std::min(common, items[b0 / B + g]);
    PlantStiffness s[G];
    for (std::size_t q = 0; q < common; ++q)
        for (std::size_t g = 0; g < G; ++g) add_term<kComponents>(s[g], t, item0 + b0 + g * B + q);
    for (std::size_t g = 0; g < G; ++g)
        for (std::size_t q = common; q < items[b0 / B + g]; ++q) add_term<kComponents>(s[g], t, item0 + b0 + g * B + q);
    for (std::size_t g = 0; g < G; ++g) block[(b0 + g * B) / B] = s[g];
}

// the blocks of [lo, hi) (lo on a block boundary) in groups of 8, 4, 2 and 1 (a sample of a
// few blocks gains as much as a large one)
template <bool kComponents>
void add_blocks_of(Terms t, std::size_t item0, std::size_t lo, std::size_t hi, const std::size_t* items,
                   PlantStiffness* block) {
    for (std::size_t b0 = lo; b0 < hi;) {
        const std::size_t left = (hi - b0 + B - 1) / B;
        // (with the components 2 at a time: 6 sums a block, 12 chains fill the adders)
        const std::size_t G = kComponents ? (left >= 2 ? 2 : 1) : left >= 8 ? 8 : left >= 4 ? 4 : left >= 2 ? 2 : 1;
        if constexpr (!kComponents) {
            if (G == 8) add_group<8, false>(t, item0, b0, items, block);
            if (G == 4) add_group<4, false>(t, item0, b0, items, block);
        }
        if (G == 2) add_group<2, kComponents>(t, item0, b0, items, block);
        if (G == 1) add_group<1, kComponents>(t, item0, b0, items, block);
        b0 = std::min(hi, b0 + G * B);
    }
}

void add_blocks(Terms t, std::size_t item0, std::size_t lo, std::size_t hi, const std::size_t* items,
                PlantStiffness* block) {
    if (t.spring) add_blocks_of<true>(t, item0, lo, hi, items, block);
    else add_blocks_of<false>(t, item0, lo, hi, items, block);
}

// The block sums in block order, over V. A sum that starts at +0 is never -0 (rounding to
// nearest, x + (-x) is +0), so adding a +-0 term (a pair not touching; a term without a normal
// adds +-0 products) leaves it as it is: the block sums that skip such pairs
// (keep_touching_terms) have the bits of a loop over every item.
PlantStiffness plant_of(const std::vector<PlantStiffness>& block_sums, double V) {
    PlantStiffness c;
    for (const PlantStiffness& s : block_sums) {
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

}  // namespace

double* ServoPlant::pair_terms(const World& world) {
    k_l2_.resize(world.pairs.size() + world.bonds.size());
    return k_l2_.data();
}

PlantStiffness ServoPlant::measure(const World& world, bool components, double V, DamageFactorMemo* memo,
                                   ThreadPool* pool, bool pair_terms_given) {
    const std::size_t n_pairs = world.pairs.size(), n_bonds = world.bonds.size(), n_items = n_pairs + n_bonds;
    k_l2_.resize(n_items);
    if (components)
        for (auto* v : {&spring_k_l2_, &normal_x_, &normal_y_}) v->resize(n_items);
    if (memo) memo->resize(n_bonds);  // entry k is written by the range holding bond k only
    if constexpr (simd::kAvailable) {
        linear_trent_.resize(world.bond_materials.size());
        for (std::size_t q = 0; q < world.bond_materials.size(); ++q)
            linear_trent_[q] = visit_bond_law(
                world.bond_materials[q], [](const TrentCement& c) { return c.damage_law == DamageLaw::linear; },
                [](const LinearBondSprings&) { return false; });
    }
    const Terms t{k_l2_.data(), components ? spring_k_l2_.data() : nullptr, components ? normal_x_.data() : nullptr,
                  components ? normal_y_.data() : nullptr};
    // Each term depends on its item only, so any split into ranges gives the same terms. Each
    // range computes its items' terms and then their partial sums per block of
    // kReductionBlock items by item number (the pairs' blocks, then the bonds'), in item order;
    // the block sums are added in block order (plant_of; the plant's rule in parallel.hpp), so
    // the sums are the same bits for any thread count, and the ranges add them side by side.
    const std::size_t pair_blocks = (n_pairs + B - 1) / B, bond_blocks = (n_bonds + B - 1) / B;
    block_sums_.assign(pair_blocks + bond_blocks, PlantStiffness{});
    // the terms each block sums: a pair block's touching ones (keep_touching_terms), all of a bond block's
    block_items_.resize(pair_blocks + bond_blocks);
    std::size_t* const pair_items = block_items_.data();
    std::size_t* const bond_items = block_items_.data() + pair_blocks;
    const int ranges = pool ? pool->threads() : 1;
    parallel_ranges(pool, ranges, [&](int r) {
        const std::size_t p0 = range_start(n_pairs, ranges, r, B), p1 = range_start(n_pairs, ranges, r + 1, B);
        const std::size_t q0 = range_start(n_bonds, ranges, r, B), q1 = range_start(n_bonds, ranges, r + 1, B);
        if (!pair_terms_given || components) terms_of_pairs(world, t, p0, p1);
        for (std::size_t b0 = p0; b0 < p1; b0 += B) {
            const Terms block = t.from(b0);
            pair_items[b0 / B] = keep_touching_terms(block.k_l2, block.spring, block.nx, block.ny, std::min(p1, b0 + B) - b0);
        }
        add_blocks(t, 0, p0, p1, pair_items, block_sums_.data());
        terms_of_bonds(world, linear_trent_, memo, t.from(n_pairs), q0, q1);
        for (std::size_t b0 = q0; b0 < q1; b0 += B) bond_items[b0 / B] = std::min(q1, b0 + B) - b0;
        add_blocks(t, n_pairs, q0, q1, bond_items, block_sums_.data() + pair_blocks);
    });
    return plant_of(block_sums_, V);
}

}  // namespace dembond
