// The biaxial-bonded benchmark (issue 14; docs/performance.md): its sample is what it claims
// (compacted to the mean stress p0, cemented by the paper's rule with breakable cracked
// bonds) and its result line carries the counts it reports.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "bench/bench.hpp"
#include "dembond/measure.hpp"
#include "dembond/simulation.hpp"

namespace dembond {
namespace {

TEST(BenchBiaxialBonded, SampleIsCompactedAndCemented) {
    SimulationOptions o;
    const bench::BiaxialSample s = bench::make_biaxial_bonded(800, 5, o);
    const World& w = s.world;
    ASSERT_EQ(w.disks.size(), 800u);
    double solid = 0.0, rmin = 1.0, rmax = 0.0;
    for (double r : w.disks.radius) {
        solid += std::numbers::pi * r * r;
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
    }
    // compacted from the random packing's 0.54 to a jammed frictional packing
    EXPECT_GT(solid / measurement_volume(w), 0.65);
    EXPECT_GT(rmax / rmin, 1.4);  // radii drawn over 0.8-1.2 mm
    EXPECT_LE(rmax / rmin, 1.5);
    // the paper's rule bonds the contacts and the near gaps: more than one bond per disk,
    // each with an initial crack of 20-90 % of its half-width, breakable, nominal measure
    ASSERT_GT(w.bonds.size(), w.disks.size());
    for (std::size_t k = 0; k < w.bonds.size(); ++k) {
        EXPECT_GE(w.bonds.beta0[k], 0.2 * w.bonds.alpha[k]);
        EXPECT_LE(w.bonds.beta0[k], 0.9 * w.bonds.alpha[k]);
        EXPECT_EQ(w.bonds.breakable[k], 1);
    }
    EXPECT_EQ(std::get<TrentCement>(w.bond_materials.at(0).law).stress_measure, BondStressMeasure::nominal);
    // the mean stress at cementing (the bonds unstressed as made): within 20 % of p0
    Simulation sim(w, o);
    const Mat2 st = sim.average_stress();
    const double p = -0.5 * (st.xx + st.yy);
    EXPECT_NEAR(p, s.pressure, 0.2 * s.pressure);
}

TEST(BenchBiaxialBonded, ResultLineCountsBondsAndBreaks) {
    bench::BenchOptions bo;
    bo.problem = "biaxial-bonded";
    bo.disks = 600;
    bo.steps = 300;
    bo.warmup = 0;
    const bench::BenchResult r = bench::run_bench(bo);
    const nlohmann::json j = nlohmann::json::parse(r.json());
    EXPECT_EQ(j.at("bench"), "biaxial-bonded");
    EXPECT_EQ(j.at("particles").get<std::size_t>(), 600u);
    EXPECT_GT(j.at("bonds").get<std::size_t>(), 600u);
    EXPECT_EQ(j.at("bonds_broken_during_timing").get<std::size_t>(), r.bonds_broken_during_timing);
    EXPECT_LE(r.bonds_broken_during_timing, r.bonds);
    EXPECT_GT(j.at("setup_seconds").get<double>(), 0.0);
    EXPECT_EQ(j.at("steps").get<int>(), 300);
    EXPECT_TRUE(std::isfinite(j.at("kinetic_energy").get<double>()));
}

}  // namespace
}  // namespace dembond
