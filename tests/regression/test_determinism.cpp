// Determinism across thread counts, and the fast path against the plain serial reference
// (issue 7; docs/design.md, principles 7 and 9; docs/performance.md "Determinism").
//
//  - Engine level: worlds that exercise every branch of the step (periodic cell deformed
//    by a servo and a shear rate, polydisperse damped contacts with friction, local damping,
//    gravity and a wall, prescribed velocities, breakable Trent bonds that break, damped
//    linear bonds) run on the reference path and on the fast path with 1, 2 and 3 threads;
//    after every few steps the whole state (every array of the World, the energies, the
//    stress sums, the breaks) must be the same bits.
//  - Run level: one scenario through run_scenario with 1 and 2 threads and on the reference
//    path gives byte-identical series.csv, breaks.csv and snapshots (the final positions).
//
// The worlds have more than 3 x 2048 disks so that 2 and 3 threads really split the work
// into ranges (and the ranges into several blocks of the sums).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bench/bench.hpp"
#include "dembond/generate.hpp"
#include "dembond/run.hpp"
#include "dembond/scenario.hpp"
#include "dembond/simulation.hpp"
#include "engine/fast_path.hpp"
#include "core/parallel.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

namespace fs = std::filesystem;

using testing::random_packing;

void randomize_velocities(World& w, double v, double omega, std::uint64_t seed) {
    Random rng(seed);
    for (std::size_t k = 0; k < w.disks.size(); ++k) {
        w.disks.velocity[k] = {rng.uniform(-v, v), rng.uniform(-v, v)};
        w.disks.omega[k] = rng.uniform(-omega, omega);
    }
}

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
template <class T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// The first array or number in which the two simulations differ, or "" if none.
std::string first_difference(const Simulation& sa, const Simulation& sb) {
    const World& a = sa.world();
    const World& b = sb.world();
#define DEMBOND_SAME(field) \
    if (!same_bits(a.field, b.field)) return #field
    DEMBOND_SAME(disks.position);
    DEMBOND_SAME(disks.velocity);
    DEMBOND_SAME(disks.omega);
    DEMBOND_SAME(disks.theta);
    DEMBOND_SAME(disks.force);
    DEMBOND_SAME(disks.moment);
    DEMBOND_SAME(pairs.shear_force);
    DEMBOND_SAME(pairs.rolling_moment);
    DEMBOND_SAME(bonds.i);
    DEMBOND_SAME(bonds.j);
    DEMBOND_SAME(bonds.beta);
    DEMBOND_SAME(bonds.shear);
    DEMBOND_SAME(bonds.rolling);
    DEMBOND_SAME(bonds.fn);
    DEMBOND_SAME(bonds.fs);
    DEMBOND_SAME(bonds.moment);
    DEMBOND_SAME(faces.i);
    DEMBOND_SAME(faces.j);
    DEMBOND_SAME(faces.rest_length);
    DEMBOND_SAME(faces.shear_force);
    DEMBOND_SAME(faces.moment);
    DEMBOND_SAME(wall_shear);
    DEMBOND_SAME(cell.h());
    DEMBOND_SAME(velocity_gradient);
    DEMBOND_SAME(strain);
    DEMBOND_SAME(bonds_broken);
    DEMBOND_SAME(fracture_work);
    DEMBOND_SAME(surface_work);
    DEMBOND_SAME(damping_work);
    DEMBOND_SAME(friction_work);
    DEMBOND_SAME(boundary_work);
#undef DEMBOND_SAME
    // the pair lists may differ in candidates (they are rebuilt at the same steps here, but
    // only the touching pairs matter): compare the pairs with a history
    if (a.breaks.size() != b.breaks.size()) return "breaks";
    for (std::size_t k = 0; k < a.breaks.size(); ++k)
        if (a.breaks[k].i != b.breaks[k].i || a.breaks[k].j != b.breaks[k].j || a.breaks[k].step != b.breaks[k].step ||
            !same_bits(a.breaks[k].position, b.breaks[k].position))
            return "breaks[" + std::to_string(k) + "]";
    for (std::size_t w = 0; w < a.walls.size(); ++w)
        if (!same_bits(a.walls[w].force, b.walls[w].force) || !same_bits(a.walls[w].point, b.walls[w].point))
            return "walls";
    if (!same_bits(sa.stress_sums().contact, sb.stress_sums().contact)) return "stress_sums.contact";
    if (!same_bits(sa.stress_sums().bond, sb.stress_sums().bond)) return "stress_sums.bond";
    if (sa.touching_pairs() != sb.touching_pairs()) return "touching_pairs";
    return "";
}

struct Case {
    std::string name;
    World world;
    Controls controls;
    double dt = 0.0;
    int steps = 0;
};

/// Runs the case on the reference path, on the fast path with 1, 2 and 3 threads, and on the
/// fast path's scalar loops (simd off, 1 thread: where the build has AVX-512 the other fast
/// runs use its kernels), and compares the state every `every` steps. Returns the reference
/// simulation at the end.
std::unique_ptr<Simulation> expect_same_on_every_path(const Case& c, int every = 10) {
    auto make = [&](bool reference, int threads, bool simd = true) {
        SimulationOptions o;
        o.reference = reference;
        o.threads = threads;
        o.simd = simd;
        auto sim = std::make_unique<Simulation>(c.world, o);
        sim->world().dt = c.dt;
        sim->set_controls(c.controls);
        return sim;
    };
    auto ref = make(true, 1);
    std::vector<std::unique_ptr<Simulation>> fast;
    for (int t : {1, 2, 3}) fast.push_back(make(false, t));
    fast.push_back(make(false, 1, false));
    auto path = [](std::size_t f) {
        return f < 3 ? std::to_string(f + 1) + " thread(s)" : std::string("the scalar loops (simd off)");
    };
    for (std::size_t f = 0; f < fast.size(); ++f) {
        EXPECT_EQ(first_difference(*ref, *fast[f]), "") << c.name << ": after set-up, " << path(f);
        if (!first_difference(*ref, *fast[f]).empty()) return ref;
    }
    for (int s = 1; s <= c.steps; ++s) {
        ref->step();
        for (auto& f : fast) f->step();
        if (s % every != 0 && s != c.steps) continue;
        EXPECT_TRUE(std::isfinite(ref->world().disks.position[0].x)) << c.name << ": the case diverged at step " << s;
        for (std::size_t f = 0; f < fast.size(); ++f) {
            const std::string d = first_difference(*ref, *fast[f]);
            EXPECT_EQ(d, "") << c.name << ": step " << s << ", fast path with " << path(f)
                             << " against the reference";
            if (!d.empty()) return ref;
        }
    }
    return ref;
}

/// 6500 damped frictional disks of radii 0.8-1.2 mm, moving, in a periodic cell.
World damped_polydisperse(double solid_fraction, std::uint64_t seed, std::uint64_t velocity_seed) {
    World w = random_packing(6500, 0.8e-3, 1.2e-3, solid_fraction, seed);
    w.disk_material.damping_ratio = 0.3;
    w.disk_material.shear_damping_ratio = 0.2;
    randomize_velocities(w, 0.5, 200.0, velocity_seed);
    return w;
}

/// The engine's stable time step of a world, with the safety factor 0.2.
double stable_dt(const World& w) {
    SimulationOptions o;
    o.reference = true;
    return Simulation(w, o).stable_time_step(0.2);
}

TEST(Determinism, ShearedDampedPolydisperseContacts) {
    // 6500 disks of radii 0.8-1.2 mm in a periodic cell, squeezed into contact and sheared:
    // viscous normal and shear damping (per-pair masses), friction, cell deformation, wrap.
    World w = damped_polydisperse(0.5, 11, 5);
    Case c{"sheared", std::move(w), {}, 0.0, 200};
    c.controls.cell.xx = {StrainControl::Mode::rate, -500.0, 0.0};
    c.controls.cell.yy = {StrainControl::Mode::rate, -500.0, 0.0};
    c.controls.cell.xy = {StrainControl::Mode::rate, 300.0, 0.0};
    c.dt = stable_dt(c.world);
    const auto ref = expect_same_on_every_path(c);
    EXPECT_GT(ref->touching_pairs(), 2000u);
    EXPECT_GT(ref->world().friction_work, 0.0);
    EXPECT_GT(ref->world().damping_work, 0.0);
}

TEST(Determinism, CompressedDampedPolydisperseBox) {
    // polydisperse damped frictional disks in a periodic rectangle compressed along both axes
    // (the cell stays a rectangle: the short forms of the image and the wrap, a nonzero
    // velocity gradient, dashpots from each pair's masses), every kernel of the fast path
    World w = damped_polydisperse(0.55, 17, 8);
    Case c{"compressed", std::move(w), {}, 0.0, 200};
    c.controls.cell.xx = {StrainControl::Mode::rate, -600.0, 0.0};
    c.controls.cell.yy = {StrainControl::Mode::rate, -400.0, 0.0};
    c.dt = stable_dt(c.world);
    const auto ref = expect_same_on_every_path(c);
    EXPECT_EQ(ref->world().cell.kind(), CellKind::periodic_box);
    EXPECT_GT(ref->touching_pairs(), 2000u);
    EXPECT_GT(ref->world().friction_work, 0.0);
    EXPECT_GT(ref->world().damping_work, 0.0);
}

TEST(Determinism, HertzMindlinContacts) {
    // the Hertz-Mindlin law (docs/model.md §4b), damped, frictional, polydisperse: in a sheared
    // periodic cell and in a compressed periodic rectangle (the fast path's scalar loop for
    // this law, its incoming pairs across ranges, the per-pair dashpots)
    for (const bool sheared : {true, false}) {
        World w = damped_polydisperse(sheared ? 0.5 : 0.55, sheared ? 21 : 23, 4);
        w.disk_material.contact_model = ContactModel::hertz_mindlin;
        w.disk_material.E = 5e10;
        w.disk_material.nu = 0.2;
        Case c{sheared ? "hertz sheared" : "hertz compressed", std::move(w), {}, 0.0, 150};
        c.controls.cell.xx = {StrainControl::Mode::rate, -500.0, 0.0};
        c.controls.cell.yy = {StrainControl::Mode::rate, -400.0, 0.0};
        if (sheared) c.controls.cell.xy = {StrainControl::Mode::rate, 300.0, 0.0};
        c.dt = stable_dt(c.world);
        const auto ref = expect_same_on_every_path(c);
        EXPECT_GT(ref->touching_pairs(), 2000u) << c.name;
        EXPECT_GT(ref->world().friction_work, 0.0) << c.name;
        EXPECT_GT(ref->world().damping_work, 0.0) << c.name;
    }
}

TEST(Determinism, RestitutionContacts) {
    // the restitution law (docs/model.md §4d), damped from e, frictional, polydisperse (per-pair
    // dashpots) in a compressed periodic rectangle: its scalar loops and the linear law's
    // AVX-512 kernel, which it shares
    World w = damped_polydisperse(0.55, 41, 6);
    w.disk_material.contact_model = ContactModel::linear_restitution;
    w.disk_material.restitution = 0.4;
    Case c{"restitution", std::move(w), {}, 0.0, 150};
    c.controls.cell.xx = {StrainControl::Mode::rate, -500.0, 0.0};
    c.controls.cell.yy = {StrainControl::Mode::rate, -400.0, 0.0};
    c.dt = stable_dt(c.world);
    const auto ref = expect_same_on_every_path(c);
    EXPECT_GT(ref->touching_pairs(), 2000u);
    EXPECT_GT(ref->world().damping_work, 0.0);
}

TEST(Determinism, RollingResistanceContacts) {
    // rolling resistance on the linear contacts (docs/rolling-resistance.md): damped, frictional,
    // polydisperse, in a sheared periodic cell and in a compressed periodic rectangle (where the
    // fast path declines its AVX-512 contact kernel and takes the scalar loop), with the rolling
    // moments carried across ranges, neighbour-list rebuilds and separations; some springs slide
    for (const bool sheared : {true, false}) {
        World w = damped_polydisperse(sheared ? 0.5 : 0.55, sheared ? 31 : 33, 6);
        w.disk_material.rolling_friction = 0.05;
        w.disk_material.rolling_stiffness_factor = 0.5;
        Case c{sheared ? "rolling sheared" : "rolling compressed", std::move(w), {}, 0.0, 200};
        c.controls.cell.xx = {StrainControl::Mode::rate, -500.0, 0.0};
        c.controls.cell.yy = {StrainControl::Mode::rate, -400.0, 0.0};
        if (sheared) c.controls.cell.xy = {StrainControl::Mode::rate, 300.0, 0.0};
        c.dt = stable_dt(c.world);
        const auto ref = expect_same_on_every_path(c);
        EXPECT_GT(ref->touching_pairs(), 1500u) << c.name;
        EXPECT_GT(ref->world().friction_work, 0.0) << c.name;
        // some rolling springs at their limit mu_r max(Fn, 0) R_eff, others inside it
        const World& world = ref->world();
        std::size_t at_limit = 0, inside = 0;
        for (std::size_t k = 0; k < world.pairs.size(); ++k) {
            const double m = world.pairs.rolling_moment[k];
            if (m == 0.0) continue;
            const int i = world.pairs.i[k], j = world.pairs.j[k];
            const double ri = world.disks.radius[i], rj = world.disks.radius[j];
            const double u = ri + rj - norm(world.cell.minimum_image(world.disks.position[j] - world.disks.position[i]));
            const double limit = 0.05 * world.disk_material.kn * u * ri * rj / (ri + rj);
            ++(std::abs(m) > 0.9 * limit ? at_limit : inside);
        }
        EXPECT_GT(at_limit, 50u) << c.name;
        EXPECT_GT(inside, 50u) << c.name;
    }
}

TEST(Determinism, RestingDisksOnAGridOpenCell) {
    // a square grid of touching equal disks in an open cell, most at rest and a few moving
    // along an axis: exact zeros in the branch vectors and the relative velocities (the cases
    // where the short forms fall back to the full ones), sliding and sticking contacts
    World w = bench::make_bonded_lattice(80, 3);
    w.bonds = BondArrays{};
    w.disk_material.damping_ratio = 0.2;
    w.disk_material.shear_damping_ratio = 0.1;
    for (std::size_t k = 0; k < w.disks.size(); ++k) {
        w.disks.position[k] = {static_cast<double>(k % 80) * 0.999, static_cast<double>(k / 80) * 0.999};
        w.disks.velocity[k] = k % 9 == 0 ? Vec2{0.01, 0.0} : k % 13 == 0 ? Vec2{0.0, -0.02} : Vec2{};
        w.disks.omega[k] = k % 11 == 0 ? 0.05 : 0.0;
    }
    Case c{"grid", std::move(w), {}, 0.002, 100};
    const auto ref = expect_same_on_every_path(c);
    EXPECT_EQ(ref->world().cell.kind(), CellKind::open);
    EXPECT_GT(ref->touching_pairs(), 10000u);
    EXPECT_GT(ref->world().friction_work, 0.0);
}

TEST(Determinism, ServoLocalDampingEqualDisks) {
    // the hex2d benchmark's lattice at 7200 disks (equal masses: the dashpots computed once),
    // compressed, with local damping and a servo on the shear stress (it reads the stress sums)
    World w = bench::make_hex2d(60, 3);
    Case c{"servo", std::move(w), {}, 0.001, 150};
    c.controls.local_damping = 0.3;
    c.controls.cell.xx = {StrainControl::Mode::rate, -2.0, 0.0};
    c.controls.cell.yy = {StrainControl::Mode::rate, -1.0, 0.0};
    c.controls.cell.xy = {StrainControl::Mode::stress, 0.0, 0.05};
    c.controls.cell.servo_gain = 0.02;
    c.controls.cell.max_rate = 1.0;
    const auto ref = expect_same_on_every_path(c);
    EXPECT_GT(ref->touching_pairs(), 3000u);
    EXPECT_NE(ref->world().velocity_gradient.xy, 0.0) << "the servo acts";
    EXPECT_GT(ref->world().damping_work, 0.0);
}

TEST(Determinism, Hex2dBenchmarkPhysics) {
    // the hex2d benchmark as it runs: periodic rectangle, equal disks, damped contacts, no
    // controls (the vectorised plain integration and contact loops)
    Case c{"hex2d", bench::make_hex2d(60, 7), {}, 0.001, 120};
    const auto ref = expect_same_on_every_path(c, 20);
    EXPECT_GT(ref->touching_pairs(), 3000u);
}

TEST(Determinism, BreakingBondsGravityWallPrescribed) {
    // the bonded lattice at 6400 disks, stretched by an affine velocity field so that bonds
    // break; breakable Trent bonds with a small strength, one family of damped linear bonds,
    // gravity onto a floor wall, a prescribed row
    World w = bench::make_bonded_lattice(80, 9);
    BondMaterial& trent = w.bond_materials[0];
    trent.breakable = true;
    std::get<TrentCement>(trent.law).T = 2e-4;
    std::get<TrentCement>(trent.law).crack_speed = 20.0;
    const LinearBondSprings springs{.kn = 800.0, .ks = 300.0, .kr = 5.0, .tensile_strength = 0.2};
    BondMaterial linear;
    linear.law = springs;
    linear.damping_ratio = 0.1;
    w.bond_materials.push_back(linear);
    auto& b = w.bonds;
    for (std::size_t k = 0; k < b.size(); ++k) {
        b.breakable[k] = k % 3 == 0 ? 0 : 1;  // unbreakable ones between the others
        if (k % 5 == 0) {
            b.material[k] = 1;
            b.kn0[k] = springs.kn;
            b.ks0[k] = springs.ks;
            b.kr0[k] = springs.kr;
        } else if (k % 7 == 0) {
            b.beta0[k] = b.beta[k] = 0.3 * b.alpha[k];  // cracked from the start
        }
    }
    Vec2 centre;
    for (const Vec2& x : w.disks.position) centre += x * (1.0 / static_cast<double>(w.disks.size()));
    for (std::size_t k = 0; k < w.disks.size(); ++k) {
        w.disks.velocity[k] += (w.disks.position[k] - centre) * 0.03;
        w.disks.omega[k] = 0.01 * static_cast<double>(k % 7) - 0.03;
    }
    Wall floor;
    floor.name = "floor";
    floor.point = {0.0, -0.45};
    w.walls.push_back(floor);
    w.disk_material.wall_kn = 2000.0;
    const int g = w.add_group("top");
    for (std::size_t k = w.disks.size() - 80; k < w.disks.size(); ++k) w.disks.groups[k] |= 1u << g;
    Case c{"bonded", std::move(w), {}, 0.002, 200};
    c.controls.gravity = {0.0, -0.5};
    c.controls.prescribed.push_back(PrescribedVelocity{g, {0.0, 0.02}, 0.0});
    const auto ref = expect_same_on_every_path(c);
    EXPECT_GT(ref->world().bonds_broken, 100);
    EXPECT_GT(ref->world().fracture_work, 0.0);
    EXPECT_NE(ref->world().walls[0].force.y, 0.0);
    EXPECT_NE(ref->world().boundary_work, 0.0);
}

TEST(Determinism, BondsInAnyOrder) {
    // bonds not sorted by their first disk (some reversed, the list shuffled): the bond
    // records gathered per disk instead of the ranges' scatter
    World w = bench::make_bonded_lattice(80, 21);
    BondMaterial& trent = w.bond_materials[0];
    trent.breakable = true;
    std::get<TrentCement>(trent.law).T = 2e-4;
    auto& b = w.bonds;
    Random rng(4);
    for (std::size_t k = b.size(); k-- > 1;) {
        const std::size_t q = static_cast<std::size_t>(rng.uniform(0.0, static_cast<double>(k + 1)));
        std::swap(b.i[k], b.i[q]);
        std::swap(b.j[k], b.j[q]);
        if (k % 4 == 0) std::swap(b.i[k], b.j[k]);
        b.breakable[k] = k % 3 == 0 ? 0 : 1;
        if (k % 2 == 0) b.beta0[k] = b.beta[k] = 0.3 * b.alpha[k];  // cracked: can grow (S(0) is infinite)
    }
    Vec2 centre;
    for (const Vec2& x : w.disks.position) centre += x * (1.0 / static_cast<double>(w.disks.size()));
    for (std::size_t k = 0; k < w.disks.size(); ++k) w.disks.velocity[k] += (w.disks.position[k] - centre) * 0.03;
    Case c{"unsorted", std::move(w), {}, 0.002, 150};
    const auto ref = expect_same_on_every_path(c);
    EXPECT_GT(ref->world().bonds_broken, 100);
}

TEST(Determinism, BondsWithFewContacts) {
    // the lattice spread by 20 %: no contact candidates at first, so the work is split by disks
    // (not by pairs) and the bonds, stretched, pull the disks back together
    World w = bench::make_bonded_lattice(80, 5);
    for (auto& x : w.disks.position) x = x * 1.2;
    Case c{"spread", std::move(w), {}, 0.002, 150};
    {
        Simulation probe(c.world);
        EXPECT_LT(probe.world().pairs.size(), probe.world().disks.size()) << "few candidate pairs at the start";
    }
    const auto ref = expect_same_on_every_path(c, 15);
    EXPECT_GT(ref->world().disks.velocity[0].x * ref->world().disks.velocity[0].x, 0.0);
}

TEST(Determinism, BondedLatticeBenchmarkPhysics) {
    // the lattice-bonded benchmark as it runs (unbreakable Trent bonds, contacts, no damping)
    Case c{"lattice", bench::make_bonded_lattice(80, 12345), {}, 0.002, 100};
    const auto ref = expect_same_on_every_path(c, 25);
    EXPECT_GT(ref->touching_pairs(), 1000u);
}

// The biaxial-bonded benchmark's sample (polydisperse, compacted, cemented with breakable
// Trent bonds of the nominal stress measure, sheared at constant mean stress with local
// damping), sheared `speedup` times faster than the benchmark so that cracks grow and bonds
// break within the compared steps, on every path; `law` its damage law, `adjust` any other
// change to the cemented sample before the comparison.
void expect_sheared_sample_same_on_every_path(const char* name, int disks, std::uint64_t seed, double speedup,
                                              DamageLaw law, const std::function<void(World&)>& adjust = {}) {
    SimulationOptions o;
    o.reference = true;
    bench::BiaxialSample sample = bench::make_biaxial_bonded(disks, seed, o);
    for (BondMaterial& m : sample.world.bond_materials) std::get<TrentCement>(m.law).damage_law = law;
    if (adjust) adjust(sample.world);
    const std::size_t bonds = sample.world.bonds.size();
    ASSERT_GT(bonds, static_cast<std::size_t>(disks)) << "the cement bonds more than one pair per disk";
    Controls shear = sample.shear;
    shear.cell.xx.rate *= speedup;
    shear.cell.yy.rate *= speedup;
    shear.cell.max_rate *= speedup;
    Case c{name, std::move(sample.world), shear, sample.dt, 150};
    const auto ref = expect_same_on_every_path(c, 25);
    const auto& b = ref->world().bonds;
    std::size_t growing = 0;
    for (std::size_t k = 0; k < b.size(); ++k) growing += b.beta[k] > b.beta0[k] ? 1 : 0;
    EXPECT_GT(growing, 10u) << "cracks grew while compared";
    EXPECT_GT(ref->world().bonds_broken, 0) << "bonds broke while compared";
    EXPECT_EQ(b.size() + static_cast<std::size_t>(ref->world().bonds_broken), bonds);
}

TEST(Determinism, BiaxialBondedBenchmarkPhysics) {
    // at 4500 disks: two ranges of the threaded path
    expect_sheared_sample_same_on_every_path("biaxial-bonded", 4500, 3, 40.0, DamageLaw::linear);
}

TEST(Determinism, ExactDamageLawUnderTheServo) {
    // damage_law = "exact": the fast path and the servo's plant take its factors through the
    // per-bond memo (src/bond/damage_memo.hpp), the reference recomputes them every time;
    // cracks grow and bonds break (entries go stale, bonds are renumbered) while compared
    expect_sheared_sample_same_on_every_path("exact-law", 2000, 5, 150.0, DamageLaw::exact);
}

TEST(Determinism, LigamentMeasureAndTwoCements) {
    // the vector bond kernel's criterion with per-bond materials: two Trent cements, the
    // ligament stress measure (T raised, as calibrated, so that not every bond breaks at once)
    // and the nominal one with another surface energy, every third bond of the second
    expect_sheared_sample_same_on_every_path("two-cements", 3000, 7, 40.0, DamageLaw::linear, [](World& w) {
        BondMaterial second = w.bond_materials[0];
        TrentCement& ligament = std::get<TrentCement>(w.bond_materials[0].law);
        ligament.stress_measure = BondStressMeasure::ligament;
        ligament.T = 300.0;
        std::get<TrentCement>(second.law).T = 2.0;
        w.bond_materials.push_back(second);
        for (std::size_t k = 0; k < w.bonds.size(); k += 3) w.bonds.material[k] = 1;
    });
}

TEST(Determinism, CrackFrictionOfTwoCements) {
    // bonding.crack_friction (docs/bond-model.md §3) in the scalar criterion, the vector
    // kernel's per-material lanes and the batched arrest roots: two cements, one with friction
    // on its closed cracks, every other bond of it, compressed and sheared while they crack
    expect_sheared_sample_same_on_every_path("crack-friction", 3000, 13, 40.0, DamageLaw::linear, [](World& w) {
        BondMaterial frictional = w.bond_materials[0];
        std::get<TrentCement>(frictional.law).crack_friction = 0.6;
        w.bond_materials.push_back(frictional);
        for (std::size_t k = 0; k < w.bonds.size(); k += 2) w.bonds.material[k] = 1;
    });
}

TEST(Determinism, CementFacesOfBrokenBonds) {
    // broken cement faces (docs/cement-face.md) with rolling resistance on the contacts: the
    // sheared cemented sample, faster, so that bonds break closed and leave faces whose shear and
    // moment springs load, slide and open while compared; the faces are made in the bond stage of
    // either path and evaluated by one serial loop after it
    SimulationOptions o;
    o.reference = true;
    bench::BiaxialSample sample = bench::make_biaxial_bonded(3000, 11, o);
    for (BondMaterial& m : sample.world.bond_materials) m.face_friction = 0.5;
    sample.world.disk_material.rolling_friction = 0.1;
    Controls shear = sample.shear;
    const double speedup = 60.0;
    shear.cell.xx.rate *= speedup;
    shear.cell.yy.rate *= speedup;
    shear.cell.max_rate *= speedup;
    Case c{"faces", std::move(sample.world), shear, sample.dt, 300};
    const auto ref = expect_same_on_every_path(c, 25);
    const World& w = ref->world();
    EXPECT_GT(w.bonds_broken, 20) << "bonds broke while compared";
    std::size_t sliding = 0, loaded = 0;
    for (std::size_t k = 0; k < w.faces.size(); ++k) {
        loaded += w.faces.moment[k] != 0.0 ? 1 : 0;
        const double fn = w.faces.kn[k] * (w.faces.rest_length[k] -
                                           norm(w.cell.minimum_image(w.disks.position[w.faces.j[k]] -
                                                                     w.disks.position[w.faces.i[k]])));
        sliding += std::abs(w.faces.shear_force[k]) >= 0.5 * fn * (1.0 - 1e-12) ? 1 : 0;
    }
    std::printf("[ measured ] %lld bonds broken, %zu faces (%zu with a moment, %zu sliding)\n",
                static_cast<long long>(w.bonds_broken), w.faces.size(), loaded, sliding);
    EXPECT_GT(w.faces.size(), 5u) << "faces made and kept";
    EXPECT_GT(loaded, 5u);
}

// The threaded path's disk ranges move with the time each range takes (FastPath::rebalance),
// which no test can steer. Here they are cut at random block boundaries every few steps
// (FastPath::cut_ranges; empty ranges and a range of every disk among them) while a sheared
// cemented sample cracks and breaks on 3 threads: the state stays the reference's, bit for bit.
TEST(Determinism, AnyCutOfTheRangesGivesTheSameBits) {
    SimulationOptions o;
    o.reference = true;
    bench::BiaxialSample sample = bench::make_biaxial_bonded(6200, 11, o);
    Controls shear = sample.shear;
    for (double* rate : {&shear.cell.xx.rate, &shear.cell.yy.rate, &shear.cell.max_rate}) *rate *= 40.0;
    const auto make = [&](bool reference, int threads) {
        SimulationOptions options;
        options.reference = reference;
        options.threads = threads;
        auto sim = std::make_unique<Simulation>(sample.world, options);
        sim->world().dt = sample.dt;
        sim->set_controls(shear);
        return sim;
    };
    const auto ref = make(true, 1);
    const auto fast = make(false, 3);
    FastPath* path = dynamic_cast<FastPath*>(&fast->path());
    if (!path) GTEST_SKIP() << "the environment asks for the reference path";
    const std::size_t n = sample.world.disks.size(), blocks = n / kReductionBlock;  // 6200 disks: 6 whole blocks
    ASSERT_EQ(blocks, 6u);
    Random rng(20261220);
    std::size_t empty_ranges = 0;
    for (int s = 1; s <= 150; ++s) {
        if (s % 5 == 1) {
            // three ranges: two cuts at random among the block boundaries and the end
            std::vector<std::size_t> cut{0};
            for (int c = 1; c < 3; ++c) {
                const std::size_t from = (cut.back() + kReductionBlock - 1) / kReductionBlock;
                const std::size_t pick = from + static_cast<std::size_t>(rng.uniform(0.0, double(blocks - from) + 1.999));
                cut.push_back(pick > blocks ? n : pick * kReductionBlock);
            }
            cut.push_back(n);
            for (std::size_t c = 1; c < cut.size(); ++c) empty_ranges += cut[c] == cut[c - 1] ? 1 : 0;
            path->cut_ranges(cut);
        }
        ref->step();
        fast->step();
        if (s % 5 == 0) {
            ASSERT_EQ(first_difference(*ref, *fast), "") << "step " << s;
        }
    }
    EXPECT_GT(empty_ranges, 0u) << "some cuts left a range without disks";
    const auto& b = ref->world().bonds;
    std::size_t growing = 0;
    for (std::size_t k = 0; k < b.size(); ++k) growing += b.beta[k] > b.beta0[k] ? 1 : 0;
    EXPECT_GT(growing, 10u) << "cracks grew while compared";
    EXPECT_GT(ref->world().bonds_broken, 0) << "bonds broke while compared";
    path->cut_ranges({0, 1000, 2048, n});  // 1000 is no block boundary: the next step says so
    EXPECT_THROW(fast->step(), std::invalid_argument);
}

// ---- run level: series.csv and the snapshots, 1 and 2 threads and the reference ---------

TEST(Determinism, ScenarioOutputsAreByteIdentical) {
    const fs::path root = fs::temp_directory_path() / ("dembond-determinism-" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    const fs::path file = root / "determinism.toml";
    // a bonded random assembly, compacted fast enough to break bonds, then unloaded
    std::ofstream(file, std::ios::binary) << R"(name = "determinism"
seed = 3
[packing]
generator = "random"
count = 6200
radius = { min = 0.8e-3, max = 1.2e-3 }
solid_fraction = 0.5
[material]
density = 2650
kn = 1e8
ks = 5e7
friction = 0.5
damping_ratio = 0.1
[bonding]
model = "trent"
gap_ratio = 0.5
alpha = 0.5
initial_crack = { min = 0.2, max = 0.9 }
E = 5e7
nu = 0.25
T = 0.2
crack_speed = 50.0
[output]
every = 20
snapshot_every = 100
[[stage]]
name = "compact"
local_damping = 0.5
steps = 300
[stage.cell]
rate_xx = -400.0
rate_yy = -400.0
[[stage]]
name = "unload"
local_damping = 0.5
steps = 100
[stage.cell]
rate_xx = 200.0
rate_yy = 200.0
)";
    ASSERT_TRUE(fs::exists(file));
    const Scenario s = load_scenario(file, {});
    auto run = [&](const std::string& name, int threads, bool reference) {
        RunOptions o;
        o.out_dir = root / name;
        o.simulation.threads = threads;
        o.simulation.reference = reference;
        const RunResult r = run_scenario(s, o);
        EXPECT_EQ(r.status, "ok") << name << ": " << r.error;
        return o.out_dir;
    };
    const fs::path one = run("one", 1, false), two = run("two", 2, false), ref = run("reference", 1, true);
    const std::string series = read_file(one / "series.csv");
    ASSERT_GT(series.size(), 1000u);
    EXPECT_EQ(read_file(two / "series.csv"), series) << "series.csv: 2 threads against 1";
    EXPECT_EQ(read_file(ref / "series.csv"), series) << "series.csv: the reference path against the fast path";
    EXPECT_EQ(read_file(two / "breaks.csv"), read_file(one / "breaks.csv"));
    EXPECT_EQ(read_file(ref / "breaks.csv"), read_file(one / "breaks.csv"));
    EXPECT_GT(read_file(one / "breaks.csv").size(), 200u) << "bonds should break in this run";
    // every snapshot (the last one holds the final positions), byte for byte
    int snapshots = 0;
    for (const auto& entry : fs::recursive_directory_iterator(one)) {
        if (!entry.is_regular_file()) continue;
        const fs::path rel = fs::relative(entry.path(), one);
        if (rel.extension() != ".vtk" && rel.extension() != ".vtu" && rel.extension() != ".vtp") continue;
        ++snapshots;
        EXPECT_EQ(read_file(two / rel), read_file(entry.path())) << rel;
        EXPECT_EQ(read_file(ref / rel), read_file(entry.path())) << rel;
    }
    EXPECT_GE(snapshots, 2);
    fs::remove_all(root);
}

}  // namespace
}  // namespace dembond
