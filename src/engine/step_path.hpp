// The seam between the step (simulation.cpp) and the code that runs its heavy stages over
// every disk, pair and bond. Two implementations give the same bits (docs/design.md, principle
// 7; tests/regression/test_determinism.cpp):
//
//  - ReferencePath (reference_path.cpp): the plain serial loops, the definition;
//  - FastPath (fast_path.hpp, fast/): the threaded, vectorised path.
//
// A Simulation picks one when it is built (SimulationOptions::reference) and never asks again.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dembond/controls.hpp"
#include "dembond/measure.hpp"
#include "dembond/world.hpp"

namespace dembond {

class DamageFactorMemo;
class NeighborList;
class ThreadPool;
struct SimulationOptions;

/// What one force evaluation is asked to do.
struct ForcePass {
    /// The displacement increments are dt v (the springs' history, crack growth, the time of a
    /// break): the step's dt, or 0 for the forces of the present configuration only.
    double dt = 0.0;
    /// Count the energy dissipated by dashpots and by friction (a step; not a refresh).
    bool energy = false;
    /// The exact damage law's factors per bond, kept between steps (null: computed each time).
    DamageFactorMemo* damage_memo = nullptr;
    /// Where a path may write each pair's term of the servo plant's K (linear_contact_term in
    /// engine/kernels.hpp, pair k at entry k) as it tests the pairs, so that the plant need
    /// not find the pairs' distances again; it says so in ForceSums::plant_pair_terms. Null:
    /// not asked for.
    double* plant_pair_terms = nullptr;
};

/// What a force evaluation reports besides the forces on the disks.
struct ForceSums {
    StressSums stress;           ///< eq. 6's sums, contacts and bonds
    std::size_t touching = 0;    ///< pairs in contact
    bool plant_pair_terms = false;  ///< every pair's term was written to ForcePass::plant_pair_terms
};

class StepPath {
public:
    virtual ~StepPath() = default;

    /// Stages 1 and 2: leapfrog (with damping, prescribed disks, gravity), walls moved, the
    /// cell deformed, positions wrapped, the neighbour list updated.
    virtual void integrate(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                           NeighborList& neighbors) = 0;

    /// Stage 3's contacts and bonds: clears the forces and moments, adds the contacts' and
    /// the bonds', grows cracks, records and removes broken bonds (`broken`: scratch flags).
    virtual ForceSums forces(World& world, const Controls& controls, const ForcePass& pass,
                             std::vector<std::uint8_t>& broken, std::int64_t list_version) = 0;

    /// Forget what was derived from the pair list and the bonds (after they were edited).
    virtual void invalidate() {}

    /// The threads the neighbour list may share (null: one thread).
    virtual ThreadPool* pool() { return nullptr; }
};

/// The path `options` asks for.
std::unique_ptr<StepPath> make_step_path(const SimulationOptions& options);

}  // namespace dembond
