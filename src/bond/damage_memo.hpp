// The damage factors of each bond's present crack, kept between steps for damage_law = "exact".
//
// Why: the exact law (eq. 1 evaluated with the crack, over the intact value; docs/model.md §7)
// is four fibre integrals, each with a logarithm or an arctangent, and the engine needs it for
// every bond at every step twice (the secant law of eqs. 3-4 and the servo's plant). A bond's
// crack changes only in the steps it grows, so recomputing it every time made a sheared
// 2000-disk sample 7x slower per step than the linear law (docs/performance.md).
//
// Exactness: an entry is used only for the very arguments it was computed from (alpha, beta and
// delta compared bit for bit), so a stale one (a crack that grew, a bond renumbered after a
// break, a bond added by stage bonding) is recomputed, never read: the memo returns
// trent::damage_factors' bits, and a path that uses it gives the reference path's bits.
//
// Threads: entry k is written only by the range that owns bond k (FastPath), or by the
// servo's plant (ServoPlant, whose ranges hold each bond once); a range that evaluates a bond
// it does not own passes no memo.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "dembond/trent_bond.hpp"

namespace dembond {

class DamageFactorMemo {
public:
    /// Room for bonds [0, n); entries of new bonds start invalid.
    void resize(std::size_t n) { entries_.resize(n); }

    /// trent::damage_factors(law, alpha, beta, delta) for bond k: the linear law and the
    /// intact or broken ends directly (they are a division at most), the exact law through
    /// the bond's entry.
    trent::DamageFactors factors(std::size_t k, DamageLaw law, double alpha, double beta, double delta) {
        if (law != DamageLaw::exact || !(beta > 0.0) || !(beta < alpha) || k >= entries_.size())
            return trent::damage_factors(law, alpha, beta, delta);
        Entry& e = entries_[k];
        if (!(e.alpha == alpha && e.beta == beta && e.delta == delta)) {
            e.factors = trent::damage_factors(law, alpha, beta, delta);
            e.alpha = alpha;
            e.beta = beta;
            e.delta = delta;
        }
        return e.factors;
    }

private:
    struct Entry {
        // NaN never compares equal: a new entry matches no arguments
        double alpha = std::numeric_limits<double>::quiet_NaN();
        double beta = std::numeric_limits<double>::quiet_NaN();
        double delta = std::numeric_limits<double>::quiet_NaN();
        trent::DamageFactors factors;
    };
    std::vector<Entry> entries_;
};

}  // namespace dembond
