// Building the initial World of a scenario: packing generation (random in a periodic cell,
// gravity deposition, hexagonal lattice, CSV file), groups, walls and the bonding rule.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "dembond/scenario.hpp"
#include "dembond/world.hpp"

namespace dembond {

/// A small, portable random generator (splitmix64): the same stream on every platform and
/// standard library, so that a seed gives the same packing everywhere.
class Random {
public:
    explicit Random(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull) {}
    std::uint64_t next();
    /// Uniform in [0, 1).
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    double draw(const Distribution& d) {
        if (d.constant()) return d.min;
        if (d.values.empty()) return uniform(d.min, d.max);
        const double u = uniform();  // the first class whose cumulative probability exceeds u
        for (std::size_t k = 0; k + 1 < d.values.size(); ++k)
            if (u < d.cumulative[k]) return d.values[k];
        return d.values.back();
    }

private:
    std::uint64_t state_;
};

/// SIGINT during set-up (packing generation, deposition): the run ends "interrupted".
struct SetUpInterrupted : std::runtime_error {
    using std::runtime_error::runtime_error;
};
/// Throws SetUpInterrupted once a stop was requested (request_stop, Ctrl-C).
void check_set_up_interrupt();

/// Random sequential addition of non-overlapping disks in a periodic cell whose area gives
/// the target solid fraction. Throws std::runtime_error if it cannot place them.
void generate_random(World& world, const PackingSpec& spec, double density, Random& rng);
/// Rows of a hexagonal (triangular) lattice.
void generate_hex(World& world, const PackingSpec& spec, double density);
/// Disks read from a CSV file with columns x, y, r.
void generate_from_file(World& world, const PackingSpec& spec, double density);
/// Disks dropped in batches into a box of walls and settled under gravity (runs the engine).
void generate_deposition(World& world, const PackingSpec& spec, const DiskMaterial& material, Random& rng);

/// Bonds every pair whose surface gap is below gap_ratio times the pair radius, with
/// alpha and the initial crack drawn per bond (docs/model.md §5; eq. 1 for the stiffness).
/// Pairs already bonded are left as they are. Returns the number of bonds made.
std::size_t bond_close_pairs(World& world, const BondingSpec& spec, Random& rng);

/// One bond between disks i and j, unstressed at their present distance: bond material
/// `material` (an index into World::bond_materials), cement half-width alpha (over the
/// pair's harmonic mean radius R) and an initial crack of crack_fraction * alpha; a Trent
/// bond's stiffness from eq. 1, with the half-gap floored at min_delta. Returns its index.
std::size_t add_bond(World& world, int material, int i, int j, double alpha, double crack_fraction, double min_delta);

/// The whole initial World of a scenario: packing, material, groups, walls, bonds.
World build_world(const Scenario& scenario);

}  // namespace dembond
