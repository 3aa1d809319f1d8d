// The contacts' phases (Phase::incoming and Phase::ranges, fast_path.hpp): the pairs reaching
// into a range evaluated for their force on the second disk, then each range's own pairs in
// pair order, with the histories and the block sums. The per-pair arithmetic is kernels.hpp's;
// the AVX-512 kernel takes a range where it can (simd::contact_range).
#include <algorithm>
#include <bit>
#include <cstdint>

#include "contact/contact_laws.hpp"
#include "engine/fast/common.hpp"
#include "engine/fast/contacts.hpp"
#include "engine/fast/pass.hpp"
#include "engine/fast_path.hpp"
#include "engine/kernels.hpp"
#include "engine/simd.hpp"

namespace dembond {

namespace {

using namespace kernels;

// The pairs [k0, k1) owned by a range whose disks end at disk_end: forces on both disks (on
// the second only if the range owns it), histories, and the block sums, for the law Law. The
// AVX-512 kernel takes the range where the law has one (Law::kAvx512Kernel); the other laws
// take the scalar loop (docs/adding-a-law.md).
template <bool kEnergy, CellKind K, class Law>
std::size_t contact_range(const ContactSetup& setup, std::size_t k0, std::size_t k1, std::size_t disk_end,
                          double* __restrict history, Vec2* __restrict force, double* __restrict moment,
                          Mat2* block_stress, double* block_dissipated, double* block_friction) {
    const ContactSetup s = setup;  // a local copy: nothing the loop stores can alias it
    fast::PairAccumulator acc(force, moment, block_stress, block_dissipated, block_friction);
    std::size_t touching = 0;
    if (simd::contact_range<kEnergy, K, Law>(s, k0, k1, disk_end, history, force, moment, acc, touching))
        return touching;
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
            if (s.plant_k_l2) s.plant_k_l2[k] = linear_contact_term(s.plant_kn, dist2, rsum);
            idx[m] = static_cast<std::int32_t>(k);
            bs[m] = b;
            d2s[m] = dist2;
            rss[m] = rsum;
            m += touch ? 1 : 0;
            // separated pairs forget their history (+0 exactly, without a branch)
            history[k] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(history[k]) &
                                               (0 - static_cast<std::uint64_t>(touch)));
            if (s.rolling.on())
                s.rolling_moment[k] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(s.rolling_moment[k]) &
                                                            (0 - static_cast<std::uint64_t>(touch)));
        }
        touching += m;
        // pass 2: the touching pairs, in pair order
        for (std::size_t q = 0; q < m; ++q) {
            const std::size_t k = static_cast<std::size_t>(idx[q]);
            const std::int32_t i = s.pi[k], j = s.pj[k];
            acc.first_disk(i);
            const PairForce p = touching_pair<Law, kEnergy>(s, i, j, bs[q], d2s[q], rss[q], history[k],
                                                            s.rolling.on() ? s.rolling_moment[k] : 0.0,
                                                            acc.sums.dissipated, acc.sums.friction);
            history[k] = p.history;
            if (s.rolling.on()) s.rolling_moment[k] = p.rolling;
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

// Phase::incoming, the pairs: share t of `shares` of the pairs reaching into each range from
// earlier ones, from the state before the step (their owners update their histories in
// Phase::ranges), evaluated for their force on j into range_incoming_pairs_ (see incoming()).
void FastPath::incoming_pairs(const Pass& p, int t, int shares) {
    const ContactSetup& s = p.contacts;
    double unused_dissipated = 0.0, unused_friction = 0.0;
    for (int r = 1; r < contact_ranges_; ++r) {
        const std::vector<std::int32_t>& pairs = incoming_[r];
        std::vector<fast::IncomingPair>& out = range_incoming_pairs_[r];
        const std::size_t q0 = fast::share_start(pairs.size(), t, shares), q1 = fast::share_start(pairs.size(), t + 1, shares);
        for (std::size_t q = q0; q < q1; ++q) {
            const std::size_t k = static_cast<std::size_t>(pairs[q]);
            const std::int32_t i = s.pi[k], j = s.pj[k];
            const Vec2 b = s.cell.minimum_image(s.x[j] - s.x[i]);
            const double rsum = s.r[i] + s.r[j];
            const double dist2 = norm2(b);
            if (dist2 >= rsum * rsum) {
                out[q].touching = false;
                continue;
            }
            const PairForce f = touching_pair_of<false>(s, i, j, b, dist2, rsum, p.history[k],
                                                        s.rolling.on() ? s.rolling_moment[k] : 0.0, unused_dissipated,
                                                        unused_friction);
            out[q] = fast::IncomingPair{f.fj, f.mj, true};
        }
    }
}

// Phase::ranges, first: range r clears its disks and adds the pairs reaching in, which come
// first in its disks' serial order.
void FastPath::add_incoming_pairs(const Pass& p, int r) {
    const std::size_t a = disk_first_[r], e = disk_first_[r + 1];
    std::fill(p.force + a, p.force + e, Vec2{});
    std::fill(p.moment + a, p.moment + e, 0.0);
    const std::vector<std::int32_t>& pairs = incoming_[r];
    const std::vector<fast::IncomingPair>& in = range_incoming_pairs_[r];
    for (std::size_t q = 0; q < pairs.size(); ++q) {
        if (!in[q].touching) continue;
        const std::int32_t j = p.contacts.pj[static_cast<std::size_t>(pairs[q])];
        p.force[j] += in[q].fj;
        p.moment[j] -= in[q].mj;
    }
}

// Phase::ranges, then: range r's own pairs in order (forces on both disks where it owns them,
// the histories, the block sums).
void FastPath::own_contacts(const Pass& p, int r) {
    const ContactSetup& s = p.contacts;
    const std::size_t k0 = pair_first_[r], k1 = pair_first_[r + 1], e = disk_first_[r + 1];
    auto law = [&]<bool kEnergy, CellKind K>() {
        return visit_contact_law(s.model, [&]<class Law>() {
            return contact_range<kEnergy, K, Law>(s, k0, k1, e, p.history, p.force, p.moment, block_stress_.data(),
                                                  block_dissipated_.data(), block_friction_.data());
        });
    };
    std::size_t count;
    switch (s.cell.kind()) {
        case CellKind::open:
            count = p.energy ? law.operator()<true, CellKind::open>() : law.operator()<false, CellKind::open>();
            break;
        case CellKind::periodic_box:
            count = p.energy ? law.operator()<true, CellKind::periodic_box>()
                             : law.operator()<false, CellKind::periodic_box>();
            break;
        default:
            count = p.energy ? law.operator()<true, CellKind::general>() : law.operator()<false, CellKind::general>();
    }
    range_touching_[r] = count;
}

}  // namespace dembond
