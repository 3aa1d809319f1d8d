// Throughput benchmarks against peer codes (issue 7; docs/performance.md):
//
//   hex2d           the LAMMPS problem of bench/peers/lammps-hex2d.in: 316 x 316 hexagonal cells
//                   of 2 disks (199,712), periodic, Hookean contacts with history, viscous normal
//                   damping on the reduced mass, temperature 0.5, dt 0.001
//   lattice-bonded  the bonded problem of bench/peers/README.md: a 200 x 200 triangular
//                   lattice of touching disks (40,000) with 119,201 unbreakable Trent bonds, free
//                   boundaries, kn = 1000, ks = 500, dt 0.002
//   biaxial-bonded  a real cemented sample (issue 14): 20,000 polydisperse disks (radius ratio
//                   1.5) placed at random in a periodic cell, compacted by the pressure servo,
//                   cemented by the paper's rule with breakable Trent bonds (initial cracks of
//                   20-90 % of the width, nominal stress measure), then sheared in pure shear
//                   at constant mean stress, so that bonds crack and break while it is timed
//
// Each run builds the problem, runs the warm-up steps untimed, then times the steps and reports
// particle-steps per second and the peak resident memory.
#pragma once

#include <cstdint>
#include <string>

#include "dembond/controls.hpp"
#include "dembond/simulation.hpp"
#include "dembond/world.hpp"

namespace dembond::bench {

struct BenchOptions {
    std::string problem = "hex2d";  ///< hex2d, lattice-bonded or biaxial-bonded
    int steps = -1;                 ///< timed steps (-1: the problem's default, 2000)
    int warmup = -1;                ///< untimed steps first (-1: 100 for hex2d, 200 for lattice-bonded)
    int threads = 1;
    int cells = -1;                 ///< lattice side: hex cells per side (316) or disks per row (200)
    int disks = -1;                 ///< biaxial-bonded: disks (-1: 20,000)
    double skin = -1.0;             ///< Verlet skin as a fraction of the radius (-1: the problem's default)
    bool reference = false;         ///< run the plain serial reference path instead of the fast one
    bool generator_order = false;   ///< biaxial-bonded: keep generate_random's disk order (by radius)
    bool simd = true;               ///< the fast path's AVX-512 kernels, where the build has them
    /// biaxial-bonded: folder to write the timed sample to (after the warm-up, before the timed
    /// steps) as CSV files for the peer codes (write_biaxial_sample); empty: none
    std::string write_sample;
    std::uint64_t seed = 12345;
};

struct BenchResult {
    std::string problem;
    std::size_t particles = 0, bonds = 0;
    int steps = 0, warmup = 0, threads = 1;
    bool reference = false;
    bool simd = false;                   ///< the AVX-512 kernels ran
    double seconds = 0.0;                ///< wall time of the timed steps
    double cpu_seconds = 0.0;            ///< CPU time of the process (all threads) over the timed steps
    double particle_steps_per_s = 0.0;
    std::int64_t peak_rss_bytes = 0;     ///< getrusage ru_maxrss of the whole process
    std::int64_t neighbor_rebuilds = 0;  ///< during the timed steps
    std::size_t contacts = 0;            ///< touching pairs at the end
    std::size_t pairs = 0;               ///< candidate pairs of the Verlet list at the end
    double kinetic_energy = 0.0;         ///< at the end
    double temperature = 0.0;            ///< at the end: 2D kinetic temperature (translation only)
    std::size_t bonds_broken_during_timing = 0;
    double setup_seconds = 0.0;          ///< wall time of building the problem and the warm-up steps
    /// The result as one line of JSON (the last line `dembond bench` prints).
    std::string json() const;
};

/// The LAMMPS hex2d problem with n x n hexagonal cells of 2 disks (n = 316: 199,712 disks).
World make_hex2d(int n, std::uint64_t seed);
/// The bonded lattice of nx x nx disks with Trent bonds (nx = 200: 40,000 disks, 119,201 bonds).
World make_bonded_lattice(int nx, std::uint64_t seed);

/// The biaxial-bonded sample, compacted and cemented, and the shear that loads it.
struct BiaxialSample {
    World world;                 ///< with its bonds, dt set
    Controls shear;              ///< the timed loading: pure shear at constant mean stress
    double dt = 0.0;             ///< s: the stable time step of the unbonded sample times 0.2
    double pressure = 1.0e5;     ///< Pa: the mean stress of compaction, cementing and shear
    double shear_rate = 5.0;     ///< 1/s: -L_xx = L_yy
    std::int64_t setup_steps = 0;  ///< steps of the compaction
};
/// Builds the biaxial-bonded sample of `disks` disks (the compaction runs on `options`' path;
/// every path gives the same sample). `in_rows`: the disks renumbered in rows across the cell
/// after generation (the default; else in generate_random's order, by decreasing radius).
BiaxialSample make_biaxial_bonded(int disks, std::uint64_t seed, const SimulationOptions& options, bool in_rows = true);

/// Writes the state of a biaxial-bonded run as the peer codes read it (bench/peers/esys-biaxial.py):
/// dir/disks.csv (id, x, y, radius, mass, vx, vy, omega: positions wrapped into the cell,
/// velocities the fluctuation about the mean field L x as the engine holds them), dir/bonds.csv
/// (i, j, the geometry, the crack, the intact springs, the last forces and the strengths the
/// crack leaves) and dir/cell.csv (one row: the cell, its periodicity, L, dt, the contact law,
/// the loading). Creates dir; writes nothing outside it. Reads the world only.
void write_biaxial_sample(const World& w, const Controls& shear, const std::string& dir);

/// Builds the problem, runs it and measures it.
BenchResult run_bench(const BenchOptions& options);

/// Peak resident set size of this process so far, bytes (getrusage ru_maxrss).
std::int64_t peak_rss_bytes();

}  // namespace dembond::bench
