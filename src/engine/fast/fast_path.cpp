// See fast_path.hpp. This file sets a force evaluation up and runs its phases (fast/common.hpp,
// Phase) in order; each phase is in its own file of this folder, the per-item arithmetic in
// kernels.hpp (and the AVX-512 kernels, chosen in engine/simd.hpp, 8 items at a time).
#include "engine/fast_path.hpp"

#include <algorithm>
#include <chrono>

#include "core/parallel.hpp"
#include "engine/fast/bonds.hpp"
#include "engine/fast/common.hpp"
#include "engine/fast/pass.hpp"
#include "engine/kernels.hpp"
#include "engine/simd.hpp"

namespace dembond {

using namespace kernels;
using fast::B;
using fast::Phase;

bool FastPath::simd_available() { return simd::kAvailable; }

void FastPath::invalidate() {
    prepared_version_ = -1;
    balanced_ = false;
    prepared_bonds_ = static_cast<std::size_t>(-1);
    uniform_mass_ = -1;
}

bool FastPath::masses_uniform(const World& world) const {
    const auto& im = world.disks.inv_mass;
    for (double m : im)
        if (m != im[0]) return false;
    return true;
}

// (here, where Pass is complete: the destructor of pass_ needs it)
FastPath::FastPath(int threads, bool simd) : threads_(std::max(1, threads)), simd_(simd && simd_available()) {
    if (threads_ > 1) pool_ = std::make_unique<ThreadPool>(threads_);
}

FastPath::~FastPath() = default;

void FastPath::set_up(Pass& p, World& world, const Controls& controls, const ForcePass& pass,
                      std::vector<std::uint8_t>& broken) {
    auto& d = world.disks;
    auto& P = world.pairs;
    auto& bd = world.bonds;
    const std::size_t n = d.size();
    const std::size_t nbonds = bd.size();
    broken.assign(nbonds, 0);

    const auto& mat = world.disk_material;
    ContactSetup& s = p.contacts;
    s.model = mat.contact_model;
    s.rolling = rolling_resistance_law(mat);
    s.rolling_moment = P.rolling_moment.data();
    s.dt = pass.dt;
    s.L = world.velocity_gradient;
    s.zero_L = is_zero(s.L);
    s.cell = world.cell;
    s.simd = simd_;
    s.n = n;
    // where all masses are equal, a law may make the pairs' dashpots once (LinearContact::Pass)
    std::optional<double> uniform_im_sum;
    if (n > 0) {
        if (uniform_mass_ < 0) uniform_mass_ = masses_uniform(world) ? 1 : 0;
        if (uniform_mass_ == 1) uniform_im_sum = d.inv_mass[0] + d.inv_mass[0];
    }
    uniform_mass_ = -1;  // the next step's integration checks again
    visit_contact_law(s.model, [&]<class Law>() {
        s.pass<Law>() = Law::pass(mat, controls.viscous_damping, uniform_im_sum);
    });
    fast::point_at_disks(s, d);
    s.r = d.radius.data();
    s.pi = P.i.data();
    s.pj = P.j.data();
    // the force pass hands the servo plant its pair terms where they are k d^2 (a constant k)
    const std::optional<double> plant_kn = constant_normal_stiffness(mat);
    s.plant_k_l2 = plant_kn ? pass.plant_pair_terms : nullptr;
    s.plant_kn = plant_kn.value_or(0.0);

    const auto& materials = world.bond_materials;
    p.flags.resize(materials.size());
    for (std::size_t q = 0; q < materials.size(); ++q)
        p.flags[q] = {visit_bond_law(materials[q], [](const TrentCement&) { return true; },
                                     [](const LinearBondSprings&) { return false; }),
                      materials[q].breakable,
                      controls.viscous_damping.value_or(materials[q].damping_ratio)};
    simd::fill_bond_lanes(p.bond_lanes, materials, p.flags);
    p.bonds = BondSetup{bd.i.data(), bd.j.data(), bd.material.data(), bd.breakable.data(), bd.radius.data(),
                        bd.alpha.data(), bd.delta.data(), bd.rest_length.data(), bd.kn0.data(), bd.ks0.data(),
                        bd.kr0.data(), bd.beta.data(), bd.shear.data(), bd.rolling.data(), bd.fn.data(),
                        bd.fs.data(), bd.moment.data(), p.flags.data(), materials.data(), s.x, s.v, s.w, s.r, s.im,
                        s.L, s.zero_L, s.cell, s.dt, pass.damage_memo};
    if (pass.damage_memo) pass.damage_memo->resize(nbonds);
    p.force = d.force.data();
    p.moment = d.moment.data();
    p.history = P.shear_force.data();
    p.broken = broken.data();
    p.step = world.step;
    p.time = world.time;
    p.energy = pass.energy;
    p.scatter_bonds = nbonds > 0 && bonds_sorted_;
    p.bond_ranges = nbonds == 0 ? 0 : p.scatter_bonds ? contact_ranges_ : fast::range_count(threads_, std::max(nbonds, n));

    const std::size_t nb = fast::blocks_of(n);
    block_stress_.assign(nb, Mat2{});
    block_dissipated_.assign(nb, 0.0);
    block_friction_.assign(nb, 0.0);
    range_touching_.assign(static_cast<std::size_t>(contact_ranges_), 0);
    const std::size_t rb = static_cast<std::size_t>(std::max(p.bond_ranges, 1));
    range_partials_.resize(rb);
    range_released_.resize(rb);
    range_breaks_.resize(rb);
    range_broken_.assign(rb, 0);
    range_declined_.resize(rb);
    range_incoming_.resize(static_cast<std::size_t>(contact_ranges_));
    range_incoming_pairs_.resize(static_cast<std::size_t>(contact_ranges_));
    for (int r = 0; r < contact_ranges_; ++r) {
        range_incoming_pairs_[r].resize(incoming_[r].size());
        range_incoming_[r].resize(p.scatter_bonds ? bond_incoming_[r].size() : 0);
    }
}

// Phase::incoming: the pairs and bonds reaching into a range from earlier ones, from the state
// before the step (their owners update their histories and cracks in Phase::ranges),
// evaluated for their force on j into range_incoming_pairs_ and range_incoming_. Which thread
// evaluates one does not matter; what its range adds, and in which order, is fixed in
// Phase::ranges. So every list is shared out evenly among the ranges' threads, share t of
// `shares` taking its t-th part: a range that evaluated its own lists (the first has none)
// would leave the others waiting at the end of the phase, and no cut of the disks could
// balance that, since Phase::ranges is where the cut decides.
void FastPath::incoming(const Pass& p, int t, int shares) {
    incoming_pairs(p, t, shares);
    if (p.scatter_bonds) incoming_bonds(p, t, shares);
}

// The ranges 0 .. ranges - 1 of `phase` on the threads; in kBalancedPhase, each range's time
// added to range_seconds_ for rebalance (with more than one range).
template <class Body>
void FastPath::in_ranges(Phase phase, int ranges, Body&& body) {
    if (phase != fast::kBalancedPhase || ranges < 2) {
        parallel_ranges(pool_.get(), ranges, body);
        return;
    }
    parallel_ranges(pool_.get(), ranges, [&](int r) {
        const auto start = std::chrono::steady_clock::now();
        body(r);
        range_seconds_[r] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    });
}

ForceSums FastPath::forces(World& world, const Controls& controls, const ForcePass& pass,
                           std::vector<std::uint8_t>& broken, std::int64_t list_version) {
    const std::size_t n = world.disks.size(), nbonds = world.bonds.size();
    // Phase::partition: the disk ranges, and the pairs and bonds each owns (kept while the
    // neighbour list and the bonds stay the same)
    prepare_contacts(world, list_version);
    rebalance(world);
    if (nbonds > 0) prepare_bonds(world);
    if (!pass_) pass_ = std::make_unique<Pass>();
    Pass& p = *pass_;
    p.renew();
    set_up(p, world, controls, pass, broken);
    const int ranges = contact_ranges_;
    // (none with one range)
    if (ranges > 1) in_ranges(Phase::incoming, ranges, [&](int t) { incoming(p, t, ranges); });
    in_ranges(Phase::ranges, ranges, [&](int r) {
        add_incoming_pairs(p, r);
        own_contacts(p, r);
        if (!p.scatter_bonds) return;
        add_incoming_bonds(p, r);
        own_bonds(p, r, bond_first_[r], bond_first_[r + 1], disk_first_[r + 1], true);
    });
    if (nbonds > 0 && !p.scatter_bonds) {
        const int bond_ranges = p.bond_ranges;
        in_ranges(Phase::unsorted_bonds, bond_ranges, [&](int r) {
            own_bonds(p, r, range_start(nbonds, bond_ranges, r, B), range_start(nbonds, bond_ranges, r + 1, B), 0, false);
        });
        const int gather_ranges = fast::range_count(threads_, n);
        in_ranges(Phase::unsorted_bonds, gather_ranges, [&](int r) {
            gather_bonds(p, range_start(n, gather_ranges, r), range_start(n, gather_ranges, r + 1));
        });
    }
    ForceSums sums = reduce(p, world, broken);  // Phase::reduction
    sums.plant_pair_terms = p.contacts.plant_k_l2 != nullptr;
    return sums;
}

}  // namespace dembond
