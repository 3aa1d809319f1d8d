// The optimised, threaded implementation of the step's heavy stages (integration, contacts,
// bonds). It computes exactly what the plain serial loops of reference_path.cpp compute, to the
// bit, for any number of threads (docs/design.md, principle 7; tests/regression/test_determinism.cpp):
//
//  - every disk receives its force contributions in the serial order: contacts in increasing
//    pair index, then bonds in increasing bond index;
//  - sums over many items (stresses, dissipated energies) are taken per block of
//    kReductionBlock items and then over the blocks in order, as the serial loops do;
//  - the rare sums (fracture and surface work, breaks) are replayed serially in bond order.
//
// How (docs/performance.md):
//  - contacts: the disks are split into ranges at block boundaries; a range owns its disks'
//    forces and the pairs whose first disk it holds. A pair whose second disk lies in a later
//    range is evaluated twice from the same inputs: first, before any history is updated, for
//    its force on the second disk only (these are shared out evenly among the threads, and the
//    later range adds their results first, in pair order), then by its owner; so no force is
//    ever written by two threads and none waits for another within a phase;
//  - bonds: sorted by first disk, owned by the same ranges and treated as the pairs; else
//    evaluated in parallel into per-bond force records, then each disk gathers its bonds'
//    records in bond order;
//  - integration, the periodic wrap and the neighbour list's displacement test are one pass.
//
// The phases of a step (fast::Phase) have a file each in fast/: integration.cpp, ranges.cpp
// (the partition), contacts.cpp, bonds.cpp, reduction.cpp, and fast_path.cpp runs them; the
// AVX-512 kernels are in fast/*_avx512.hpp, chosen in engine/simd.hpp.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dembond/controls.hpp"
#include "dembond/measure.hpp"
#include "dembond/world.hpp"
#include "engine/fast/records.hpp"
#include "engine/step_path.hpp"

namespace dembond {

namespace fast {
enum class Phase;  // fast/common.hpp
struct DeclinedBonds;
}  // namespace fast

class FastPath final : public StepPath {
public:
    /// `simd`: use the AVX-512 kernels where this build has them (available()).
    explicit FastPath(int threads, bool simd = true);
    /// Whether this build has the AVX-512 kernels (compiled for a processor with AVX-512F,
    /// VL and DQ).
    static bool simd_available();
    ~FastPath() override;
    /// The threads (null with one), shared with the neighbour list.
    ThreadPool* pool() override { return pool_.get(); }

    /// Stages 1 and 2 (StepPath::integrate): integrate_disks, then the neighbour update from
    /// its displacement test.
    void integrate(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                   NeighborList& neighbors) override;
    /// Stages 1 and 2 up to the neighbour update: leapfrog, walls, cell deformation, wrap.
    /// Returns the largest squared displacement since the neighbour list's build (for
    /// NeighborList::update_with), or -1 if the list does not track these disks.
    double integrate_disks(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                           const NeighborList& neighbors);
    /// Stage 3's contacts and bonds (StepPath::forces; ReferencePath::contact_forces, then
    /// bond_forces): clears the forces, adds the contacts' and the bonds', grows cracks,
    /// removes broken bonds.
    ForceSums forces(World& world, const Controls& controls, const ForcePass& pass, std::vector<std::uint8_t>& broken,
                     std::int64_t list_version) override;

    void invalidate() override;

    /// The disk ranges' first disks (first[0] = 0, first[R] = the disk count, the cuts between
    /// on multiples of kReductionBlock) moved so that the ranges would take about equal times,
    /// given each range's measured seconds; `first` itself where that would not make the
    /// slowest range at least 3 % faster.
    static std::vector<std::size_t> balanced_cuts(const std::vector<std::size_t>& first,
                                                  const std::vector<double>& seconds);
    /// The disk ranges of the next force evaluation, as balanced_cuts gives them (one more
    /// entry than the ranges this path uses for the sample; rebalance may move them again
    /// later). No result depends on them: for the tests that check so.
    void cut_ranges(std::vector<std::size_t> first);

private:
    struct Pass;  // one force evaluation's inputs (fast/pass.hpp)
    // Phase::partition (fast/ranges.cpp)
    void prepare_contacts(const World& world, std::int64_t list_version);
    void rebalance(const World& world);
    void use_cuts(const World& world, const std::vector<std::size_t>& cut);
    void prepare_bonds(const World& world);
    void drop_from_bond_split(const std::vector<std::size_t>& gone, std::size_t bonds_before);
    bool masses_uniform(const World& world) const;
    // the phases of forces(), in order (fast/fast_path.cpp runs them)
    void set_up(Pass& p, World& world, const Controls& controls, const ForcePass& pass,
                std::vector<std::uint8_t>& broken);
    template <class Body>
    void in_ranges(fast::Phase phase, int ranges, Body&& body);
    void incoming(const Pass& p, int t, int shares);
    void incoming_pairs(const Pass& p, int t, int shares);  // fast/contacts.cpp
    void incoming_bonds(const Pass& p, int t, int shares);  // fast/bonds.cpp
    void add_incoming_pairs(const Pass& p, int r);
    void own_contacts(const Pass& p, int r);
    void add_incoming_bonds(const Pass& p, int r);
    void own_bonds(const Pass& p, int r, std::size_t k0, std::size_t k1, std::size_t disk_end, bool scatter);
    void gather_bonds(const Pass& p, std::size_t a, std::size_t e);
    ForceSums reduce(const Pass& p, World& world, const std::vector<std::uint8_t>& broken);  // fast/reduction.cpp

    int threads_;
    bool simd_;
    std::unique_ptr<ThreadPool> pool_;
    std::unique_ptr<Pass> pass_;  // the last evaluation's, renewed by the next (Pass::renew)
    // contacts: disk ranges, their pairs, the pairs reaching into each range from before it
    int contact_ranges_ = 1;
    std::vector<std::size_t> disk_first_, pair_first_;
    std::vector<std::vector<std::int32_t>> incoming_;
    std::int64_t prepared_version_ = -1;
    std::size_t prepared_pairs_ = 0, prepared_disks_ = 0;
    // per-block partial sums: the integration's energies, the contacts' stress and energies
    std::vector<double> block_damping_, block_boundary_;
    std::vector<Mat2> block_stress_;
    std::vector<double> block_dissipated_, block_friction_;
    // per-range results: the integration's disks of another mass and largest displacement,
    // the contacts' touching pairs
    std::vector<std::size_t> range_nonuniform_;
    std::vector<double> range_max_;
    std::vector<std::size_t> range_touching_;
    // mass uniformity seen by the last integration (-1: not known)
    int uniform_mass_ = -1;
    std::uint64_t partition_ = 0;  // bumped whenever the ranges change
    // load balance (rebalance): each range's seconds in fast::kBalancedPhase since the last look,
    // the evaluations since then, and whether disk_first_ comes from such times (then kept
    // when the neighbour list is rebuilt, while the disks stay the same)
    std::vector<double> range_seconds_;
    int timed_evaluations_ = 0;
    bool balanced_ = false;
    std::vector<std::size_t> requested_cuts_;  // cut_ranges' cuts, for the next evaluation

    // bonds sorted by first disk: the contact ranges own them, with the bonds reaching into
    // each range from before it; else per disk its bonds (2 k + side) in increasing k and
    // per bond its force record
    bool bonds_sorted_ = false;
    std::vector<std::size_t> bond_first_;
    std::vector<std::vector<std::int32_t>> bond_incoming_;
    std::vector<std::int32_t> bond_offset_, bond_entry_;
    std::vector<fast::BondForce> bond_force_;
    std::size_t prepared_bonds_ = static_cast<std::size_t>(-1), prepared_bond_disks_ = 0;
    std::uint64_t prepared_bond_partition_ = 0;
    std::vector<std::vector<fast::BondPartial>> range_partials_;
    std::vector<std::vector<fast::Released>> range_released_;
    std::vector<std::vector<BreakRecord>> range_breaks_;
    std::vector<std::vector<fast::IncomingBond>> range_incoming_;       // per range, bond_incoming_'s evaluated
    std::vector<std::vector<fast::IncomingPair>> range_incoming_pairs_;  // per range, incoming_'s evaluated
    std::vector<std::size_t> range_broken_;
    std::vector<fast::DeclinedBonds> range_declined_;  // per bond range: the bonds of a chunk the kernel declined (own_bonds)
};

}  // namespace dembond
