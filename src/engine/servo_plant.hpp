// The servos' plant: the affine stiffness of the assembly that a cell servo drives
// (include/dembond/servo.hpp; docs/model.md §11). Under a velocity gradient L the average
// stress changes as ds_ij/dt = C_ijkl L_kl with
//
//     C_ijkl = sum over the touching contacts and the bonds of k l^2 n_i n_j n_k n_l / V
//
// (k the normal spring: the contact's, or the bond's present, damaged one; l the centre
// distance, n the unit normal), and under an isotropic rate e, d(s11 + s22)/dt = K e with
// K = sum of k l^2 / V: the plant of the pressure servo. A component servo reads the diagonal
// term of its component and the cross terms that feed the prescribed rates forward.
//
// Why a class: the terms of the sums are independent, so they are computed per item on the
// step's threads into scratch arrays kept between steps, and added as every sum of the step
// is (parallel.hpp): per block of kReductionBlock items in item order (the pairs' blocks, then
// the bonds'), on the threads, then the block sums in block order on one: the same bits for
// any thread count. Computed inline, the pass over every pair and bond was the largest serial
// part of a servo-controlled step; added in item order on one thread, the sums were still
// about a tenth of a two-thread step (docs/performance.md). A pair block's sums skip the
// pairs not touching (their terms are +-0), and where only K is needed the fast path's force
// pass, which finds the pairs' distances anyway, writes the pairs' terms (pair_terms).
#pragma once

#include <cstdint>
#include <vector>

#include "dembond/vec2.hpp"
#include "dembond/world.hpp"

namespace dembond {

class DamageFactorMemo;
class ThreadPool;

/// The plant's sums over the measurement volume V (Pa).
struct PlantStiffness {
    double K = 0.0;  ///< sum of k l^2 / V (the pressure servo, and the shear servo's plant)
    double c_xxxx = 0.0, c_yyyy = 0.0, c_xxyy = 0.0, c_xxxy = 0.0, c_yyxy = 0.0;  ///< components of C
};

class ServoPlant {
public:
    /// The plant of the present configuration. `components`: also the components of C (a
    /// servo on s11 or s22); else only K. `memo`: the exact damage law's factors (or null);
    /// `pool`: the step's threads (or null). V: the measurement volume (m^2 per unit thickness).
    /// `pair_terms_given`: the pairs' terms of K are already in pair_terms (a force pass at
    /// the present positions wrote them; only without the components and for linear contacts).
    PlantStiffness measure(const World& world, bool components, double V, DamageFactorMemo* memo, ThreadPool* pool,
                           bool pair_terms_given = false);
    /// Where a force pass may write the pairs' terms of K for the next measure (pair k at entry
    /// k, kernels::linear_contact_term), sized for the world's pairs and bonds.
    double* pair_terms(const World& world);

private:
    // per item (the pairs, then the bonds): k l^2 for K (0 for a pair not touching), and for
    // the components k l^2 again with the unit normal (0 and (0, 0) where a term is absent)
    std::vector<double> k_l2_, spring_k_l2_, normal_x_, normal_y_;
    std::vector<PlantStiffness> block_sums_;  // the sums of each block of items, before the division by V
    std::vector<std::size_t> block_items_;    // the terms each block adds (a pair block's touching ones first)
    std::vector<std::uint8_t> linear_trent_;  // per bond material: a Trent cement under the linear damage law
};

}  // namespace dembond
