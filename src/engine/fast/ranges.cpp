// Phase::partition: the disks' split into ranges at block boundaries (prepare_contacts), moved
// to equal measured times (balanced_cuts, rebalance) or to cuts asked for (cut_ranges), and the
// pairs and bonds each range owns (split_by_ranges, prepare_bonds, drop_from_bond_split). No
// result depends on the ranges (docs/design.md, principle 7).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/fast/common.hpp"
#include "engine/fast_path.hpp"

namespace dembond {

using fast::B;

namespace fast {

void split_by_ranges(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                     const std::vector<std::size_t>& disk_first, std::vector<std::size_t>& first,
                     std::vector<std::vector<std::int32_t>>& incoming) {
    const int R = static_cast<int>(disk_first.size()) - 1;
    first.assign(static_cast<std::size_t>(R) + 1, i.size());
    for (int r = 0; r < R; ++r)
        first[r] = static_cast<std::size_t>(
            std::lower_bound(i.begin(), i.end(), static_cast<std::int32_t>(disk_first[r])) - i.begin());
    incoming.assign(static_cast<std::size_t>(R), {});
    if (R < 2) return;
    int ri = 0;
    for (std::size_t k = 0; k < i.size(); ++k) {
        while (ri + 1 < R && k >= first[ri + 1]) ++ri;
        const std::size_t jk = static_cast<std::size_t>(j[k]);
        if (jk < disk_first[ri + 1]) continue;
        const int rj = static_cast<int>(std::upper_bound(disk_first.begin(), disk_first.end(), jk) - disk_first.begin()) - 1;
        incoming[rj].push_back(static_cast<std::int32_t>(k));
    }
}

}  // namespace fast

void FastPath::prepare_contacts(const World& world, std::int64_t list_version) {
    const auto& P = world.pairs;
    const std::size_t n = world.disks.size();
    if (prepared_version_ == list_version && prepared_pairs_ == P.size() && prepared_disks_ == n) return;
    const int R = fast::range_count(threads_, n);
    if (balanced_ && (prepared_disks_ != n || contact_ranges_ != R)) balanced_ = false;
    contact_ranges_ = R;
    // disk ranges at block boundaries with about the same number of pairs each, or of disks
    // when the pairs are fewer than the disks (a bonded sample with few contacts: the bonds,
    // which these ranges own too, are then the work); or the ones rebalance found, whose times
    // so far stay valid (a list rebuilt more often than rebalance looks must not starve it)
    if (!balanced_) {
        range_seconds_.assign(static_cast<std::size_t>(R), 0.0);
        timed_evaluations_ = 0;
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
    }
    fast::split_by_ranges(P.i, P.j, disk_first_, pair_first_, incoming_);
    prepared_version_ = list_version;
    prepared_pairs_ = P.size();
    prepared_disks_ = n;
    ++partition_;
}

// The disk ranges that take about the same share of the time measured in kBalancedPhase:
// each range's time is taken as spread evenly over its disks, and the disks are cut again at
// equal shares, at the nearest block boundaries. The new cuts are kept where that model says the
// slowest range gets at least 3 % faster (the times of a shared machine are noisy, and a block
// is a coarse step on a small sample).
std::vector<std::size_t> FastPath::balanced_cuts(const std::vector<std::size_t>& first, const std::vector<double>& seconds) {
    const int R = static_cast<int>(seconds.size());
    double total = 0.0, slowest = 0.0;
    for (const double t : seconds) {
        total += t;
        slowest = std::max(slowest, t);
    }
    if (R < 2 || !(total > 0.0)) return first;
    const auto disks = [&](int r) { return static_cast<double>(first[r + 1] - first[r]); };
    // the modelled time of the disks [a, e)
    const auto time_of = [&](std::size_t a, std::size_t e) {
        double t = 0.0;
        for (int r = 0; r < R; ++r) {
            const std::size_t lo = std::max(a, first[r]), hi = std::min(e, first[r + 1]);
            if (hi > lo) t += seconds[r] * static_cast<double>(hi - lo) / disks(r);
        }
        return t;
    };
    std::vector<std::size_t> cut = first;
    int r = 0;
    double before = 0.0;  // the time of the ranges before r
    for (int c = 1; c < R; ++c) {
        const double target = total * c / R;
        while (r < R - 1 && before + seconds[r] < target) before += seconds[r++];
        const double share = seconds[r] > 0.0 ? std::clamp((target - before) / seconds[r], 0.0, 1.0) : 0.0;
        const double even = static_cast<double>(first[r]) + share * disks(r);
        const std::size_t block = static_cast<std::size_t>(std::llround(even / static_cast<double>(B)));
        cut[c] = std::clamp(block * B, cut[c - 1], first[R]);
    }
    double modelled = 0.0;
    for (int c = 0; c < R; ++c) modelled = std::max(modelled, time_of(cut[c], cut[c + 1]));
    return modelled < 0.97 * slowest ? cut : first;
}

// Every kBalanceEvery evaluations, the disk ranges move to balanced_cuts of the times measured
// since the last look. The work of a range is its pairs and bonds, and on a cemented sample
// mostly its growing cracks, which gather where the sample fails: counts of pairs or bonds do
// not see them. No result depends on the ranges (principle 7). Cuts asked for by cut_ranges
// replace them for the next evaluation.
void FastPath::rebalance(const World& world) {
    if (!requested_cuts_.empty()) {  // cut_ranges' cuts instead, checked
        const std::vector<std::size_t> cut = std::move(requested_cuts_);
        requested_cuts_.clear();
        const std::size_t n = world.disks.size();
        bool valid = cut.size() == static_cast<std::size_t>(contact_ranges_) + 1 && cut.front() == 0 && cut.back() == n;
        for (std::size_t c = 1; valid && c < cut.size(); ++c)
            valid = cut[c] >= cut[c - 1] && (cut[c] % B == 0 || cut[c] == n);
        if (!valid)
            throw std::invalid_argument("FastPath::cut_ranges: one cut more than the ranges, from 0 to the disk count, "
                                        "increasing, on multiples of kReductionBlock");
        use_cuts(world, cut);
        return;
    }
    constexpr int kBalanceEvery = 32;
    if (contact_ranges_ < 2 || ++timed_evaluations_ < kBalanceEvery) return;
    timed_evaluations_ = 0;
    const std::vector<std::size_t> cut = balanced_cuts(disk_first_, range_seconds_);
    std::fill(range_seconds_.begin(), range_seconds_.end(), 0.0);
    if (cut != disk_first_) use_cuts(world, cut);
}

void FastPath::use_cuts(const World& world, const std::vector<std::size_t>& cut) {
    disk_first_ = cut;
    fast::split_by_ranges(world.pairs.i, world.pairs.j, disk_first_, pair_first_, incoming_);
    ++partition_;
    balanced_ = true;
}

void FastPath::cut_ranges(std::vector<std::size_t> first) { requested_cuts_ = std::move(first); }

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
        fast::split_by_ranges(bd.i, bd.j, disk_first_, bond_first_, bond_incoming_);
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

// The bonds `gone` (increasing) were removed and the others kept their order, so they stay
// sorted by first disk and each range keeps its bonds: the split moves down by the bonds
// removed before each index, instead of prepare_bonds checking the order and splitting every
// bond again on one thread (on a sample that fails, nearly every step removes bonds).
void FastPath::drop_from_bond_split(const std::vector<std::size_t>& gone, std::size_t bonds_before) {
    if (!bonds_sorted_ || prepared_bonds_ != bonds_before) return;  // not this split's bonds: prepare_bonds makes it
    const auto removed_before = [&](std::size_t k) {
        return static_cast<std::size_t>(std::lower_bound(gone.begin(), gone.end(), k) - gone.begin());
    };
    for (std::size_t& first : bond_first_) first -= removed_before(first);
    for (std::vector<std::int32_t>& incoming : bond_incoming_) {
        std::size_t kept = 0, g = 0;
        for (const std::int32_t k : incoming) {
            const auto bond = static_cast<std::size_t>(k);
            while (g < gone.size() && gone[g] < bond) ++g;
            if (g < gone.size() && gone[g] == bond) continue;
            incoming[kept++] = static_cast<std::int32_t>(bond - g);
        }
        incoming.resize(kept);
    }
    prepared_bonds_ -= gone.size();
}

}  // namespace dembond
