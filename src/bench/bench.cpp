#include "bench/bench.hpp"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <variant>

#include <fmt/format.h>

#include "dembond/generate.hpp"
#include "dembond/measure.hpp"
#include "dembond/output.hpp"
#include "dembond/scenario.hpp"
#include "dembond/trent_bond.hpp"
#include "bond/trent_secant.hpp"
#include "engine/fast_path.hpp"

namespace dembond::bench {

std::int64_t peak_rss_bytes() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<std::int64_t>(u.ru_maxrss) * 1024;  // Linux reports kilobytes
}

namespace {
double process_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
}  // namespace

std::string BenchResult::json() const {
    return fmt::format(
        "{{\"bench\": \"{}\", \"particles\": {}, \"bonds\": {}, \"steps\": {}, \"warmup\": {}, \"threads\": {}, "
        "\"path\": \"{}\", \"simd\": {}, \"seconds\": {:.6g}, \"cpu_seconds\": {:.6g}, \"particle_steps_per_s\": {:.6g}, "
        "\"particle_steps_per_cpu_s\": {:.6g}, \"peak_rss_bytes\": {}, "
        "\"bytes_per_particle\": {:.1f}, \"neighbor_rebuilds\": {}, \"pairs\": {}, \"contacts\": {}, "
        "\"kinetic_energy\": {:.17g}, \"temperature\": {:.6g}, \"bonds_broken_during_timing\": {}, "
        "\"setup_seconds\": {:.6g}}}",
        problem, particles, bonds, steps, warmup, threads, reference ? "reference" : "fast", simd, seconds,
        cpu_seconds, particle_steps_per_s, cpu_seconds > 0.0 ? double(particles) * steps / cpu_seconds : 0.0, peak_rss_bytes, particles ? double(peak_rss_bytes) / double(particles) : 0.0,
        neighbor_rebuilds, pairs, contacts, kinetic_energy, temperature, bonds_broken_during_timing, setup_seconds);
}

namespace {

// Disks placed straight into pre-sized arrays (no growth by doubling: the peak memory of the
// benchmark is the engine's, not the set-up's). Area density 1: mass = pi r^2, inertia m r^2 / 2.
void set_disk(World& w, std::size_t k, Vec2 x, double r, double density) {
    auto& d = w.disks;
    d.position[k] = x;
    d.radius[k] = r;
    const double mass = density * std::numbers::pi * r * r;
    d.inv_mass[k] = 1.0 / mass;
    d.inv_inertia[k] = 1.0 / (0.5 * mass * r * r);
}

// Renumbers freshly generated disks (positions, radii, masses; nothing else set yet) in rows of
// the bucket grid, bottom to top, each row by x. generate_random numbers disks by decreasing
// radius, which scatters a disk's neighbours over the whole index range: every range of the
// threaded path then shares half its pairs and bonds with another range (both evaluate them),
// and neighbours sit far apart in memory. In rows of about two radii, a range of disks is a
// band of the cell and only the pairs across its edges are shared.
void order_in_rows(World& w) {
    auto& d = w.disks;
    const std::size_t n = d.size();
    double rmax = 0.0;
    for (double r : d.radius) rmax = std::max(rmax, r);
    const Mat2 h = w.cell.h();
    const double row = 2.0 * rmax;
    const auto rows = static_cast<std::int64_t>(std::max(1.0, std::floor(h.yy / row)));
    std::vector<std::size_t> order(n);
    for (std::size_t k = 0; k < n; ++k) order[k] = k;
    auto row_of = [&](std::size_t k) {
        return std::clamp<std::int64_t>(static_cast<std::int64_t>(d.position[k].y / h.yy * double(rows)), 0, rows - 1);
    };
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        const std::int64_t ra = row_of(a), rb = row_of(b);
        return ra != rb ? ra < rb : d.position[a].x < d.position[b].x;
    });
    DiskArrays sorted;
    sorted.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t q = order[k];
        sorted.position[k] = d.position[q];
        sorted.radius[k] = d.radius[q];
        sorted.inv_mass[k] = d.inv_mass[q];
        sorted.inv_inertia[k] = d.inv_inertia[q];
    }
    d = std::move(sorted);
}

}  // namespace

World make_hex2d(int n, std::uint64_t seed) {
    if (n < 3) throw std::invalid_argument("hex2d: at least 3 cells per side");
    // LAMMPS `lattice hex 1.0` in 2D: reduced density 1 (2 disks per a x a sqrt(3) cell), so
    // a = (2 / sqrt(3))^(1/2) = 1.074570; basis (0, 0) and (1/2, 1/2) of the cell.
    const double a = std::sqrt(2.0 / std::sqrt(3.0));
    const double ax = a, ay = a * std::sqrt(3.0);
    const double r = 0.5 * 1.07, density = 1.0;
    World w;
    w.cell = Cell::rectangle(n * ax, n * ay, true, true);
    w.h_reference = w.cell.h();
    // gran/hooke/history 2000 NULL 50 NULL 0.5 0: kn = 2000, kt = 2/7 kn, gamma_n = 50 (force
    // m_eff gamma_n vn), no tangential damping, mu = 0.5
    w.disk_material.density = density;
    w.disk_material.kn = 2000.0;
    w.disk_material.ks = 2.0 / 7.0 * 2000.0;
    w.disk_material.friction = 0.5;
    // our dashpot is c = 2 zeta sqrt(m_eff kn); c = m_eff gamma_n for equal disks gives
    // zeta = gamma_n sqrt(m_eff / kn) / 2 with m_eff = m / 2
    const double mass = density * std::numbers::pi * r * r;
    w.disk_material.damping_ratio = 50.0 * std::sqrt(0.5 * mass / 2000.0) / 2.0;
    w.disk_material.shear_damping_ratio = 0.0;
    const std::size_t count = 2 * static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    w.disks.resize(count);
    std::size_t k = 0;
    for (int row = 0; row < n; ++row)
        for (int half = 0; half < 2; ++half)
            for (int col = 0; col < n; ++col)
                set_disk(w, k++, Vec2{(col + 0.5 * half) * ax, (row + 0.5 * half) * ay}, r, density);
    // `velocity all create 0.5 12345 loop geom`: uniform random components, zero total
    // momentum, scaled to the temperature 0.5 with 2N - 2 degrees of freedom (2D, kB = 1)
    Random rng(seed);
    Vec2 momentum;
    for (std::size_t q = 0; q < count; ++q) {
        w.disks.velocity[q] = Vec2{rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)};
        momentum += w.disks.velocity[q] * mass;
    }
    const Vec2 drift = momentum * (1.0 / (mass * static_cast<double>(count)));
    double twice_ke = 0.0;
    for (auto& v : w.disks.velocity) {
        v -= drift;
        twice_ke += mass * norm2(v);
    }
    const double scale = std::sqrt(0.5 * (2.0 * static_cast<double>(count) - 2.0) / twice_ke);
    for (auto& v : w.disks.velocity) v *= scale;
    return w;
}

World make_bonded_lattice(int nx, std::uint64_t seed) {
    if (nx < 2) throw std::invalid_argument("lattice-bonded: at least 2 disks per row");
    // bench/peers/lattice.py: radius 0.5, spacing 1, rows of nx disks, odd rows
    // shifted by half a spacing, uniform velocities in [-0.01, 0.01], density 1
    const int ny = nx;
    const double spacing = 1.0, r = 0.5, h = std::sqrt(3.0) / 2.0 * spacing, v0 = 0.01, density = 1.0;
    World w;
    w.cell = Cell::rectangle(nx * spacing + 1.0, ny * h + 1.0, false, false);
    w.h_reference = w.cell.h();
    w.disk_material.density = density;
    w.disk_material.kn = 1000.0;
    w.disk_material.ks = 500.0;
    w.disk_material.friction = 0.5;
    w.disk_material.damping_ratio = 0.0;
    w.disk_material.shear_damping_ratio = 0.0;
    const std::size_t count = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    w.disks.resize(count);
    Random rng(seed);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * nx + i;
            set_disk(w, k, Vec2{i * spacing + (j % 2 ? 0.5 * spacing : 0.0), j * h}, r, density);
            w.disks.velocity[k] = Vec2{rng.uniform(-v0, v0), rng.uniform(-v0, v0)};
        }

    // Unbreakable Trent bonds with all three springs (normal, shear, bending). nu = 0 gives
    // ks / kn = 1 / (2 (1 + nu)) = 1/2; E is chosen so that kn0 = E K(alpha, 0, delta) = 1000.
    // The disks touch, so delta takes the bonding rule's floor min_delta.
    const double alpha = 0.5, delta = BondingSpec{}.min_delta;
    BondMaterial m;
    const TrentCement cement{.E = 1000.0 / trent::tension_integral(alpha, 0.0, delta), .nu = 0.0};
    m.law = cement;
    m.breakable = false;
    m.damping_ratio = 0.0;
    w.bond_materials.push_back(m);
    auto idx = [nx](int i, int j) { return static_cast<std::int32_t>(j * nx + i); };
    std::vector<std::pair<std::int32_t, std::int32_t>> pairs;  // lattice.py's order
    pairs.reserve(3 * count);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            if (i + 1 < nx) pairs.emplace_back(idx(i, j), idx(i + 1, j));
            if (j + 1 < ny) {
                const int ups[2] = {j % 2 ? i : i - 1, j % 2 ? i + 1 : i};
                for (int ii : ups)
                    if (ii >= 0 && ii < nx) pairs.emplace_back(idx(i, j), idx(ii, j + 1));
            }
        }
    auto& b = w.bonds;
    b.resize(pairs.size());
    const double R = r;  // harmonic mean of two equal radii
    const trent::Stiffness k0 = trent::intact_stiffness(cement, R, alpha, delta);
    for (std::size_t q = 0; q < pairs.size(); ++q) {
        const auto [i, j] = pairs[q];
        b.i[q] = i;
        b.j[q] = j;
        b.material[q] = 0;
        b.radius[q] = R;
        b.alpha[q] = alpha;
        b.delta[q] = delta;
        b.rest_length[q] = norm(w.disks.position[j] - w.disks.position[i]);
        b.beta0[q] = b.beta[q] = 0.0;
        b.breakable[q] = 0;
        b.kn0[q] = k0.kn;
        b.ks0[q] = k0.ks;
        b.kr0[q] = k0.kr;
    }
    return w;
}

BiaxialSample make_biaxial_bonded(int disks, std::uint64_t seed, const SimulationOptions& options, bool in_rows) {
    if (disks < 50) throw std::invalid_argument("biaxial-bonded: at least 50 disks");
    BiaxialSample out;
    World w;
    // docs/lab.md's sample: radii 0.8-1.2 mm (ratio 1.5), random sequential addition at the
    // solid fraction 0.54 in a periodic cell, the lab's disk material
    PackingSpec packing;
    packing.count = disks;
    packing.radius = Distribution{0.8e-3, 1.2e-3};
    packing.solid_fraction = 0.54;
    w.disk_material.density = 2650.0;
    w.disk_material.kn = 1.0e9;
    w.disk_material.ks = 0.5e9;
    w.disk_material.friction = 0.5;
    Random rng(seed);
    generate_random(w, packing, w.disk_material.density, rng);
    if (in_rows) order_in_rows(w);
    w.h_reference = w.cell.h();

    // compaction without bonds (local damping 0.7, as the lab's compact stage) at a constant
    // isotropic strain rate until p reaches p0 (about 1,800 steps from the solid fraction 0.54),
    // then 1,000 steps of the pressure servo at p0
    Controls compact;
    compact.local_damping = 0.7;
    compact.cell.xx = compact.cell.yy = StrainControl{StrainControl::Mode::rate, -200.0, 0.0};  // 1/s
    Controls hold;
    hold.local_damping = 0.7;
    hold.cell.pressure = out.pressure;
    hold.cell.max_rate = 200.0;
    hold.cell.servo_relax_steps = 50;
    {
        Simulation sim(std::move(w), options);
        out.dt = sim.stable_time_step(0.2);
        sim.world().dt = out.dt;
        sim.set_controls(compact);
        auto p = [&] {
            const Mat2 s = sim.average_stress();
            return -0.5 * (s.xx + s.yy);
        };
        for (int s = 0; s < 20000 && p() < out.pressure; ++s) sim.step();
        sim.set_controls(hold);
        for (int s = 0; s < 1000; ++s) sim.step();
        out.setup_steps = sim.world().step;
        w = std::move(sim.world());
    }

    // cemented with the paper's rule (every pair closer than half the pair radius; alpha 0.5,
    // initial cracks of 20-90 % of the width, drawn per bond) and shear-nc.toml's cement:
    // breakable Trent bonds with the nominal stress measure
    BondingSpec bonding;
    bonding.enabled = true;
    bonding.gap_ratio = 0.5;
    bonding.alpha = Distribution{0.5, 0.5};
    bonding.initial_crack = Distribution{0.2, 0.9};
    bonding.material.law = TrentCement{.E = 5.0e7, .nu = 0.25, .T = 1.0, .crack_speed = 100.0,
                                       .stress_measure = BondStressMeasure::nominal};
    bonding.material.breakable = true;
    bond_close_pairs(w, bonding, rng);
    w.dt = out.dt;

    // pure shear (rate_xx = -rate, rate_yy = +rate) with the pressure servo holding p0, as in
    // experiments/paper/shear-nc.toml but fast enough that bonds crack and break while timed
    out.shear.local_damping = 0.7;
    out.shear.cell.xx = StrainControl{StrainControl::Mode::rate, -out.shear_rate, 0.0};
    out.shear.cell.yy = StrainControl{StrainControl::Mode::rate, out.shear_rate, 0.0};
    out.shear.cell.pressure = out.pressure;
    out.shear.cell.max_rate = 5.0 * out.shear_rate;
    out.shear.cell.servo_relax_steps = 25;
    out.world = std::move(w);
    return out;
}

void write_biaxial_sample(const World& w, const Controls& shear, const std::string& dir) {
    namespace fs = std::filesystem;
    const fs::path root(dir);
    fs::create_directories(root);
    const auto exact = [](double v) { return fmt::format("{:.17g}", v); };  // every bit, for the peers
    const DiskArrays& d = w.disks;
    {
        CsvWriter out(root / "disks.csv", {"id", "x", "y", "radius", "mass", "vx", "vy", "omega"});
        for (std::size_t k = 0; k < d.size(); ++k) {
            const Vec2 x = w.cell.wrap(d.position[k]);
            out.row({std::to_string(k), exact(x.x), exact(x.y), exact(d.radius[k]), exact(d.mass(k)),
                     exact(d.velocity[k].x), exact(d.velocity[k].y), exact(d.omega[k])});
        }
    }
    {
        // The strengths the crack leaves: the force (or moment) that alone brings the bond to
        // the Griffith criterion with its present crack, S(beta R) over the engine's own stress
        // of a unit load (bond_stress is linear in each load), so that the peers' breaking
        // forces come from the same law. The shear term of the criterion is (sigma_s over the
        // cement's shear divisor sqrt(2 (1 + nu)))^2.
        const BondArrays& b = w.bonds;
        CsvWriter out(root / "bonds.csv",
                      {"i", "j", "rest_length", "length", "radius", "alpha", "delta", "beta", "kn0", "ks0", "kr0", "fn",
                       "fs", "moment", "tension_strength", "shear_strength", "moment_strength"});
        for (std::size_t k = 0; k < b.size(); ++k) {
            const double length = norm(w.cell.minimum_image(d.position[b.j[k]] - d.position[b.i[k]]));
            double tension = std::numeric_limits<double>::infinity(), shear_s = tension, moment_s = tension;
            if (const auto* cement = std::get_if<TrentCement>(&w.bond_materials.at(b.material[k]).law);
                cement && b.breakable[k]) {
                const double S = trent::griffith_strength(*cement, b.beta[k] * b.radius[k]);
                auto unit = [&](double fn, double fs, double m) {
                    return trent::bond_stress(*cement, b.radius[k], b.alpha[k], b.beta[k], fn, fs, m);
                };
                tension = S / unit(1.0, 0.0, 0.0).normal;
                shear_s = S * trent::criterion_constants(*cement).shear_divisor / unit(0.0, 1.0, 0.0).shear;
                moment_s = S / unit(0.0, 0.0, 1.0).normal;
            }
            out.row({std::to_string(b.i[k]), std::to_string(b.j[k]), exact(b.rest_length[k]), exact(length),
                     exact(b.radius[k]), exact(b.alpha[k]), exact(b.delta[k]), exact(b.beta[k]), exact(b.kn0[k]),
                     exact(b.ks0[k]), exact(b.kr0[k]), exact(b.fn[k]), exact(b.fs[k]), exact(b.moment[k]),
                     exact(tension), exact(shear_s), exact(moment_s)});
        }
    }
    const Mat2 h = w.cell.h(), L = w.velocity_gradient;
    CsvWriter out(root / "cell.csv", {"hxx", "hxy", "hyx", "hyy", "periodic_x", "periodic_y", "Lxx", "Lxy", "Lyx", "Lyy",
                                      "dt", "step", "kn", "ks", "friction", "density", "local_damping", "pressure",
                                      "rate_xx", "rate_yy"});
    out.row({exact(h.xx), exact(h.xy), exact(h.yx), exact(h.yy), std::to_string(int(w.cell.periodic(0))),
             std::to_string(int(w.cell.periodic(1))), exact(L.xx), exact(L.xy), exact(L.yx), exact(L.yy), exact(w.dt),
             std::to_string(w.step), exact(w.disk_material.kn), exact(w.disk_material.ks),
             exact(w.disk_material.friction), exact(w.disk_material.density), exact(shear.local_damping),
             exact(shear.cell.pressure.value_or(0.0)), exact(shear.cell.xx.rate), exact(shear.cell.yy.rate)});
}

BenchResult run_bench(const BenchOptions& o) {
    if (!o.write_sample.empty() && o.problem != "biaxial-bonded")
        throw std::invalid_argument("--write-sample: only for biaxial-bonded");
    BenchResult res;
    res.problem = o.problem;
    res.threads = o.threads;
    res.reference = o.reference;
    res.simd = !o.reference && o.simd && FastPath::simd_available();
    SimulationOptions so;
    so.threads = o.threads;
    so.reference = o.reference;
    so.simd = o.simd;
    const auto s0 = std::chrono::steady_clock::now();
    World w;
    Controls controls;
    double dt = 0.0, skin = 0.0;
    if (o.problem == "biaxial-bonded") {
        so.skin_fraction = o.skin > 0.0 ? o.skin : SimulationOptions{}.skin_fraction;
        BiaxialSample sample = make_biaxial_bonded(o.disks > 0 ? o.disks : 20000, o.seed, so, !o.generator_order);
        w = std::move(sample.world);
        controls = sample.shear;
        dt = sample.dt;
        res.steps = o.steps >= 0 ? o.steps : 2000;
        res.warmup = o.warmup >= 0 ? o.warmup : 100;
        skin = so.skin_fraction;
    } else if (o.problem == "hex2d") {
        w = make_hex2d(o.cells > 0 ? o.cells : 316, o.seed);
        dt = 0.001;
        res.steps = o.steps >= 0 ? o.steps : 2000;
        res.warmup = o.warmup >= 0 ? o.warmup : 100;
        skin = 0.2 / 0.535;  // LAMMPS `neighbor 0.2 bin`, as a fraction of the radius
    } else if (o.problem == "lattice-bonded") {
        w = make_bonded_lattice(o.cells > 0 ? o.cells : 200, o.seed);
        dt = 0.002;
        res.steps = o.steps >= 0 ? o.steps : 2000;
        res.warmup = o.warmup >= 0 ? o.warmup : 200;
        skin = 0.1 / 0.5;  // LAMMPS `neighbor 0.1 bin` of in.bonded2d
    } else {
        throw std::invalid_argument("unknown benchmark \"" + o.problem + "\" (hex2d, lattice-bonded or biaxial-bonded)");
    }
    so.skin_fraction = o.skin > 0.0 ? o.skin : skin;
    Simulation sim(std::move(w), so);
    sim.world().dt = dt;
    sim.set_controls(controls);
    res.particles = sim.world().disks.size();
    res.bonds = sim.world().bonds.size();
    for (int s = 0; s < res.warmup; ++s) sim.step();
    res.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    // the sample as it is timed, for the peers (outside setup_seconds and the timing; reads only)
    if (!o.write_sample.empty()) {
        write_biaxial_sample(sim.world(), controls, o.write_sample);
    }
    const std::int64_t rebuilds0 = sim.neighbor_rebuilds();
    const std::size_t bonds0 = sim.world().bonds.size();
    const double c0 = process_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < res.steps; ++s) sim.step();
    const auto t1 = std::chrono::steady_clock::now();
    res.cpu_seconds = process_cpu_seconds() - c0;
    res.seconds = std::chrono::duration<double>(t1 - t0).count();
    res.particle_steps_per_s = res.seconds > 0.0 ? double(res.particles) * res.steps / res.seconds : 0.0;
    res.neighbor_rebuilds = sim.neighbor_rebuilds() - rebuilds0;
    res.bonds_broken_during_timing = bonds0 - sim.world().bonds.size();
    res.contacts = sim.touching_pairs();
    res.pairs = sim.world().pairs.size();
    res.kinetic_energy = kinetic_energy(sim.world());
    double twice_ke = 0.0;
    for (std::size_t k = 0; k < res.particles; ++k)
        twice_ke += norm2(sim.world().disks.velocity[k]) / sim.world().disks.inv_mass[k];
    res.temperature = res.particles > 1 ? twice_ke / (2.0 * double(res.particles) - 2.0) : 0.0;
    res.peak_rss_bytes = peak_rss_bytes();
    return res;
}

}  // namespace dembond::bench
