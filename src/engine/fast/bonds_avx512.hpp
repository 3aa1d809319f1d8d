// The bonds' AVX-512 kernel over a chunk of a range's bonds (bonds.cpp, own_bonds): groups of 8
// through kernels::bonds8_avx512 into a stage, whose results are added in bond order; the
// bonds the kernel declined (mostly cracks that grow) go through the range's scalar
// evaluation in their place, their laws run together first (BondBatch). Included through
// engine/simd.hpp only, where the build has AVX-512.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>

#include "engine/fast/bonds.hpp"
#include "engine/kernels_avx512.hpp"

namespace dembond::simd {

/// Per bond material, as the bond kernel reads them (FastPath::set_up fills them).
using BondLanes = kernels::BondMaterialLanes;

inline void fill_bond_lanes(BondLanes& lanes, const std::vector<BondMaterial>& materials,
                            const std::vector<kernels::MaterialFlags>& flags) {
    kernels::fill_bond_material_lanes(lanes, materials, flags);
}

// The staged bonds [c0, c1) (each evaluated by bonds8_avx512 into st, whose first entry is
// bond `staged_from`), added in bond order: the force on j (if the range owns it), the held
// first disk, the sums in their blocks.
inline void add_staged_bonds(const std::int32_t* __restrict bi, const std::int32_t* __restrict bj, std::size_t c0,
                             std::size_t c1, const kernels::BondStage& st, std::size_t staged_from,
                             std::size_t disk_end, Vec2* __restrict force, double* __restrict moment,
                             fast::HeldDisk& held, fast::BondPartials& partials) {
    fast::HeldDisk h = held;
    fast::BondPartial sum = partials.current;
    for (std::size_t k = c0; k < c1; ++k) {
        const std::size_t q = k - staged_from;
        const std::int32_t i = bi[k], j = bj[k];
        if (!partials.open || k % fast::B == 0 || static_cast<std::size_t>(i) / fast::B != partials.disk_block) {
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

// The bonds of a chunk of `count` bonds that the kernel declined (all past its `groups`
// groups), as bits: word w holds groups 8w .. 8w + 7, each group's lanes the complement of its
// mask (so that the loops skip 64 bonds at a time: docs/performance.md).
inline void declined_bits(const kernels::BondStage& st, std::size_t groups, std::size_t count, std::uint64_t* bits) {
    for (std::size_t w = 0; w < fast::kBondChunk / 64; ++w) {
        std::uint64_t done = 0;
        for (std::size_t g = 8 * w; g < std::min(groups, 8 * w + 8); ++g)
            done |= std::uint64_t{st.done[g]} << (8 * (g - 8 * w));
        const std::size_t lo = 64 * w;
        const std::uint64_t in_chunk = count <= lo ? 0 : count - lo >= 64 ? ~std::uint64_t{0}
                                                                           : (std::uint64_t{1} << (count - lo)) - 1;
        bits[w] = ~done & in_chunk;
    }
}

/// The bonds [c0, c1) (at most kBondChunk) of a range's loop, in an open or periodic-box cell
/// (n: the disk count); false, and nothing done, in a general cell.
inline bool own_bond_chunk(fast::BondRange& range, const BondLanes& lanes, std::size_t n,
                           fast::DeclinedBonds& declined, std::size_t c0, std::size_t c1) {
    const kernels::BondSetup& b = range.b;
    const CellKind kind = b.cell.kind();
    if (kind == CellKind::general) return false;
    kernels::BondStage st;
    const std::size_t groups = (c1 - c0) / 8;
    bool all_done = groups * 8 == c1 - c0;
    for (std::size_t g = 0; g < groups; ++g) {
        st.done[g] = kind == CellKind::open
                         ? kernels::bonds8_avx512<CellKind::open>(b, lanes, n, c0 + 8 * g, st, 8 * g)
                         : kernels::bonds8_avx512<CellKind::periodic_box>(b, lanes, n, c0 + 8 * g, st, 8 * g);
        all_done = all_done && st.done[g] == __mmask8(0xFF);
    }
    const auto add_staged = [&](std::size_t from, std::size_t to) {
        add_staged_bonds(b.i, b.j, from, to, st, c0, range.disk_end, range.force, range.moment, range.held,
                         range.partials);
    };
    if (all_done && groups > 0 && range.scatter) {
        add_staged(c0, c1);
        return true;
    }
    std::uint64_t declined_bit[fast::kBondChunk / 64];
    declined_bits(st, groups, c1 - c0, declined_bit);
    const auto for_each_declined = [&](auto&& f) {
        for (std::size_t w = 0; w < fast::kBondChunk / 64; ++w)
            for (std::uint64_t bits = declined_bit[w]; bits != 0; bits &= bits - 1)
                f(c0 + 64 * w + static_cast<std::size_t>(std::countr_zero(bits)));
    };
    // The bonds the kernel declined (mostly cracks that grow): their laws run first, together,
    // so that their trials and the arrest roots of the cracks that stop inside the step are
    // found 8 at a time (BondBatch); each update is the one evaluate_bond would compute.
    BondBatch& batch = declined.batch;
    batch.clear();
    declined.steps.clear();
    for_each_declined([&](std::size_t k) {
        const kernels::BondStepInput step = kernels::bond_step_input(b, k);
        if (step.plain) return;
        batch.in.push_back(step.in);
        batch.material.push_back(b.material[k]);
        batch.bond.push_back(k);
        declined.steps.push_back(step);
    });
    if (!batch.in.empty()) batch.run(b.materials, b.damage_memo);
    std::size_t next_batched = 0;
    // a declined bond k through the range's evaluation, with its step and update if batched
    const auto evaluate_declined = [&](std::size_t k) {
        const kernels::BondStepInput* given_step = nullptr;
        const BondUpdate* given = nullptr;
        if (next_batched < batch.bond.size() && batch.bond[next_batched] == k) {
            given_step = &declined.steps[next_batched];
            given = &batch.out[next_batched++];
        }
        range.evaluate(k, given_step, given);
    };
    if (range.scatter) {
        // the runs of staged bonds between the declined ones as add_staged_bonds adds them
        std::size_t next = c0;
        for_each_declined([&](std::size_t k) {
            add_staged(next, k);
            evaluate_declined(k);
            next = k + 1;
        });
        add_staged(next, c1);
        return true;
    }
    for (std::size_t k = c0; k < c1; ++k) {
        const std::size_t q = k - c0;
        if (declined_bit[q / 64] >> (q % 64) & 1u) {
            evaluate_declined(k);
            continue;
        }
        range.partials.at(k, b.i[k]);
        range.partials.current.dissipated += st.dissipated[q];
        range.partials.current.stress += Mat2{st.sxx[q], st.sxy[q], st.syx[q], st.syy[q]};
        range.apply(k, b.i[k], b.j[k], Vec2{st.fx[q], st.fy[q]}, st.mi[q], st.mj[q]);
    }
    return true;
}

}  // namespace dembond::simd
