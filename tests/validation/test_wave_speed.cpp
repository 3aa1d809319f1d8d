// The speed of a longitudinal wave through a regular bonded triangular ("hexagonal") lattice,
// measured from the arrival of a velocity step, against the analytic long-wavelength speed.
//
// Derivation (docs/waves.md §2). Disks of mass m on a triangular lattice of spacing a, each
// bonded to its six nearest neighbours by a normal spring kn and a shear spring ks. Under a
// uniform strain e every bond of direction n stretches by a (n.e.n) and shears by a (t.e.n)
// (the lattice is a Bravais lattice: the affine field is the equilibrium, and a symmetric
// strain turns no disk). The energy per disk is (1/2) a^2 sum over its 3 bonds of
// [kn (n.e.n)^2 + ks (t.e.n)^2], on the area sqrt(3) a^2 / 2 of one disk, so for a uniaxial
// strain along d,
//     C_dd = (2 / sqrt 3) [ kn sum (n.d)^4 + ks sum (n.d)^2 (t.d)^2 ] = (2 / sqrt 3) (9 kn + 3 ks) / 8
// (the sums over the bonds at 0, 60 and 120 degrees are 9/8 and 3/8 for any d: the lattice is
// isotropic), with the density m / (sqrt(3) a^2 / 2):
//     c_L^2 = (9 kn + 3 ks) a^2 / (8 m).
// With ks = 0 (central springs) c_L^2 = 9 kn a^2 / (8 m), and c_T^2 = 3 kn a^2 / (8 m) (not
// tested; with shear springs a transverse wave turns the disks and the lattice is a Cosserat
// medium).
//
// Along y, a front that is uniform along the rows is exactly a 1D chain of rows (spacing
// h = a sqrt(3)/2, spring (3 kn + ks)/2 per disk): its step response has an Airy-shaped front
// whose point at 1/3 of the plateau moves at c_L, while the 10 % point runs slightly ahead and
// approaches c_L only slowly (the front widens as t^(1/3)). Both are checked: over layers
// 10-150 the 1/3 point gives c_L to 0.02 % and the 10 % point 1 % fast (tolerances 0.5 %, 2 %).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "dembond/generate.hpp"
#include "dembond/simulation.hpp"
#include "dembond/trent_bond.hpp"
#include "dembond/wave_speed.hpp"

namespace dembond {
namespace {

constexpr double kRadius = 1e-3;       // m
constexpr double kSpacing = 2.1e-3;    // m: a gap of 0.1 R, so no contacts; second neighbours are 1.64 R apart
constexpr double kDensity = 2650.0;    // kg/m^3
constexpr double kV0 = 0.01;           // m/s: a strain of ~1e-5, far from closing the gaps

double disk_mass() { return kDensity * std::numbers::pi * kRadius * kRadius; }

BondMaterial linear_bond(double kn, double ks) {
    BondMaterial m;
    m.law = LinearBondSprings{.kn = kn, .ks = ks, .kr = 0.0};
    m.breakable = false;
    return m;
}

/// nx by ny disks, rows along x at heights (j + 1/2) h, odd rows shifted by a/2; periodic along
/// the axes asked for; nearest neighbours bonded by the scenario's rule (gap below R/2).
World triangular_lattice(int nx, int ny, bool periodic_x, bool periodic_y, const BondMaterial& bond) {
    World w;
    w.disk_material.density = kDensity;
    w.disk_material.kn = 1e9;  // contacts never close here
    w.disk_material.ks = 0.5e9;
    const double h = kSpacing * std::sqrt(3.0) / 2.0;
    w.cell = Cell::rectangle(nx * kSpacing, ny * h, periodic_x, periodic_y);
    w.h_reference = w.cell.h();
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
            w.add_disk({(i + 0.5 * (j % 2) + 0.25) * kSpacing, (j + 0.5) * h}, kRadius, kDensity);
    BondingSpec spec;
    spec.enabled = true;
    spec.gap_ratio = 0.5;
    spec.material = bond;
    spec.alpha = {0.5, 0.5};
    Random rng(1);
    bond_close_pairs(w, spec, rng);
    return w;
}

double analytic_cl(double kn, double ks) {
    return kSpacing * std::sqrt((9.0 * kn + 3.0 * ks) / (8.0 * disk_mass()));
}

/// Least-squares slope of y against x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < x.size(); ++k) { mx += x[k]; my += y[k]; }
    mx /= x.size();
    my /= y.size();
    double sxy = 0, sxx = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        sxy += (x[k] - mx) * (y[k] - my);
        sxx += (x[k] - mx) * (x[k] - mx);
    }
    return sxy / sxx;
}

struct Fronts {
    double speed_10 = 0.0;     ///< m/s from the 10 % arrivals (the experiments' criterion)
    double speed_third = 0.0;  ///< m/s from the 1/3 arrivals
    bool ordered = true;       ///< arrival times increase with the distance from the boundary
};

/// Drives the layer with coordinate (along `axis`) below `driven_below` at kV0 away from the
/// lattice and times the front at each layer of spacing `layer` (the layers between `first`
/// and `last`). The run stops before the front reaches the far end.
Fronts time_fronts(World w, int axis, double layer, double offset, double driven_below, int first, int last,
                   double expected) {
    const int bottom = w.add_group("driven");
    const std::size_t n = w.disks.size();
    std::vector<int> layer_of(n);
    int layers = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const double s = axis == 0 ? w.disks.position[k].x : w.disks.position[k].y;
        layer_of[k] = static_cast<int>(std::lround((s - offset) / layer));
        layers = std::max(layers, layer_of[k] + 1);
        if (s < driven_below) w.disks.groups[k] |= 1u << bottom;
    }
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    Controls c;
    PrescribedVelocity pv;
    pv.group = bottom;
    pv.velocity = axis == 0 ? Vec2{-kV0, 0.0} : Vec2{0.0, -kV0};
    c.prescribed.push_back(pv);
    sim.set_controls(c);
    World& world = sim.world();
    world.dt = sim.stable_time_step(0.2);
    const double duration = (last + 8) * layer / expected;
    const std::vector<double> levels{0.1, 1.0 / 3.0};
    std::vector<std::vector<double>> arrival(levels.size(), std::vector<double>(layers, -1.0));
    std::vector<double> before(layers, 0.0);
    while (world.time < duration) {
        sim.step();
        std::vector<double> sum(layers, 0.0);
        std::vector<int> count(layers, 0);
        for (std::size_t k = 0; k < n; ++k) {
            sum[layer_of[k]] += -(axis == 0 ? world.disks.velocity[k].x : world.disks.velocity[k].y);
            ++count[layer_of[k]];
        }
        for (int l = 0; l < layers; ++l) {
            const double v = sum[l] / count[l];
            for (std::size_t q = 0; q < levels.size(); ++q) {
                const double level = levels[q] * kV0;
                if (arrival[q][l] < 0.0 && v >= level)  // linear interpolation inside the step
                    arrival[q][l] = world.time - world.dt * (v - level) / (v - before[l]);
            }
            before[l] = v;
        }
    }
    Fronts f;
    for (std::size_t q = 0; q < levels.size(); ++q) {
        std::vector<double> t, s;
        for (int l = first; l <= last; ++l) {
            EXPECT_GT(arrival[q][l], 0.0) << "layer " << l << " not reached at level " << levels[q];
            if (!t.empty() && arrival[q][l] < t.back()) f.ordered = false;
            t.push_back(arrival[q][l]);
            s.push_back(l * layer);
        }
        (q == 0 ? f.speed_10 : f.speed_third) = slope(t, s);
    }
    std::printf("    c_L = %.1f m/s; fitted from the 1/3 arrivals %.1f m/s (%.4f), from the 10 %% arrivals %.1f m/s (%.4f)\n",
                expected, f.speed_third, f.speed_third / expected, f.speed_10, f.speed_10 / expected);
    return f;
}

// The affine estimate used for the experiments' expected_wave_speed is exact on this lattice.
TEST(WaveSpeed, AffineEstimateIsTheAnalyticSpeedOnAPeriodicLattice) {
    for (double ks : {0.0, 0.4e9}) {
        const World w = triangular_lattice(6, 6, true, true, linear_bond(1e9, ks));
        ASSERT_EQ(w.bonds.size(), 3u * w.disks.size());
        for (Vec2 d : {Vec2{0.0, 1.0}, Vec2{1.0, 0.0}, Vec2{0.6, 0.8}}) {
            const WaveSpeedEstimate e = affine_wave_speed(w, d);
            EXPECT_NEAR(e.speed, analytic_cl(1e9, ks), 1e-9 * analytic_cl(1e9, ks)) << "ks " << ks;
            EXPECT_NEAR(e.coordination, 6.0, 1e-12);
        }
    }
}

// Central springs only (the linear bond with ks = kr = 0): c_L^2 = 9 k a^2 / (8 m).
TEST(WaveSpeed, CentralSpringLatticeAlongY) {
    const double kn = 1e9, cl = analytic_cl(kn, 0.0);
    const double h = kSpacing * std::sqrt(3.0) / 2.0;
    const World w = triangular_lattice(4, 170, true, false, linear_bond(kn, 0.0));
    const Fronts f = time_fronts(w, 1, h, 0.5 * h, h, 10, 150, cl);
    EXPECT_TRUE(f.ordered);
    EXPECT_NEAR(f.speed_third / cl, 1.0, 0.005) << "c_L = " << cl << " m/s";
    EXPECT_NEAR(f.speed_10 / cl, 1.0, 0.02) << "c_L = " << cl << " m/s";
}

// The same lattice driven along x (layers of disks a/2 apart): the speed is isotropic.
TEST(WaveSpeed, CentralSpringLatticeAlongX) {
    const double kn = 1e9, cl = analytic_cl(kn, 0.0);
    const World w = triangular_lattice(150, 4, false, true, linear_bond(kn, 0.0));
    const Fronts f = time_fronts(w, 0, 0.5 * kSpacing, 0.25 * kSpacing, kSpacing, 10, 250, cl);
    EXPECT_TRUE(f.ordered);
    EXPECT_NEAR(f.speed_third / cl, 1.0, 0.005);
    EXPECT_NEAR(f.speed_10 / cl, 1.0, 0.02);
}

// Shear springs add 3 ks / 8: c_L^2 = (9 kn + 3 ks) a^2 / (8 m).
TEST(WaveSpeed, LatticeWithShearSprings) {
    const double kn = 1e9, ks = 0.5e9, cl = analytic_cl(kn, ks);
    const double h = kSpacing * std::sqrt(3.0) / 2.0;
    const World w = triangular_lattice(4, 170, true, false, linear_bond(kn, ks));
    const Fronts f = time_fronts(w, 1, h, 0.5 * h, h, 10, 150, cl);
    EXPECT_TRUE(f.ordered);
    EXPECT_NEAR(f.speed_third / cl, 1.0, 0.005);
    EXPECT_GT(f.speed_third / analytic_cl(kn, 0.0), 1.05);  // the shear springs do count
}

// A lattice of intact Trent bonds: kn = E K(alpha, 0, delta) from eq. 1, ks = G K; the wave
// speed follows from the bond's own stiffness.
TEST(WaveSpeed, TrentBondLattice) {
    const TrentCement cement{.E = 1e8, .nu = 0.25};
    BondMaterial m;
    m.law = cement;
    m.breakable = false;
    const double delta = 0.5 * (kSpacing - 2 * kRadius) / kRadius;
    const trent::Stiffness k0 = trent::intact_stiffness(cement, kRadius, 0.5, delta);
    const double cl = analytic_cl(k0.kn, k0.ks);
    const double h = kSpacing * std::sqrt(3.0) / 2.0;
    const World w = triangular_lattice(4, 170, true, false, m);
    ASSERT_NEAR(w.bonds.kn0[0], k0.kn, 1e-9 * k0.kn);
    const Fronts f = time_fronts(w, 1, h, 0.5 * h, h, 10, 150, cl);
    EXPECT_TRUE(f.ordered);
    EXPECT_NEAR(f.speed_third / cl, 1.0, 0.005) << "c_L = " << cl << " m/s";
    EXPECT_NEAR(f.speed_10 / cl, 1.0, 0.02);
}

}  // namespace
}  // namespace dembond
