// The biaxial-bonded benchmark (issue 14; docs/performance.md): its sample is what it claims
// (compacted to the mean stress p0, cemented by the paper's rule with breakable cracked
// bonds) and its result line carries the counts it reports; --write-sample writes the timed
// sample for the peers without changing the run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include <nlohmann/json.hpp>

#include "bench/bench.hpp"
#include "dembond/measure.hpp"
#include "dembond/simulation.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

// A small biaxial-bonded benchmark: disks, timed steps, warm-up steps.
bench::BenchOptions small_biaxial(int disks, int steps, int warmup) {
    bench::BenchOptions bo;
    bo.problem = "biaxial-bonded";
    bo.disks = disks;
    bo.steps = steps;
    bo.warmup = warmup;
    return bo;
}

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
    const bench::BenchResult r = bench::run_bench(small_biaxial(600, 300, 0));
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

TEST(BenchBiaxialBonded, WriteSampleWritesTheTimedSampleAndChangesNothing) {
    namespace fs = std::filesystem;
    const fs::path dir = testing::fresh_dir("write-sample");
    bench::BenchOptions bo = small_biaxial(600, 40, 10);
    const bench::BenchResult plain = bench::run_bench(bo);
    bo.write_sample = (dir / "sample").string();
    const bench::BenchResult written = bench::run_bench(bo);

    // the run itself is the same: every field of the JSON line but the clocks and the memory
    nlohmann::json a = nlohmann::json::parse(plain.json()), b = nlohmann::json::parse(written.json());
    for (const char* clock : {"seconds", "cpu_seconds", "particle_steps_per_s", "particle_steps_per_cpu_s",
                              "peak_rss_bytes", "bytes_per_particle", "setup_seconds"}) {
        ASSERT_TRUE(a.contains(clock)) << clock;
        a.erase(clock);
        b.erase(clock);
    }
    EXPECT_EQ(a.dump(), b.dump());
    EXPECT_EQ(plain.kinetic_energy, written.kinetic_energy);  // bit for bit

    // only the three files, inside the folder
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir / "sample")) names.insert(e.path().filename().string());
    EXPECT_EQ(names, (std::set<std::string>{"bonds.csv", "cell.csv", "disks.csv"}));
    std::set<std::string> top;
    for (const auto& e : fs::directory_iterator(dir)) top.insert(e.path().filename().string());
    EXPECT_EQ(top, std::set<std::string>{"sample"});

    const testing::Csv cell = testing::read_csv(dir / "sample" / "cell.csv");
    ASSERT_EQ(cell.rows.size(), 1u);
    EXPECT_EQ(cell.header.size(), cell.rows[0].size());
    const double lx = cell.number(0, "hxx"), ly = cell.number(0, "hyy");
    EXPECT_EQ(cell.number(0, "hxy"), 0.0);  // pure shear keeps the cell a rectangle
    EXPECT_EQ(cell.number(0, "periodic_x"), 1.0);
    EXPECT_EQ(cell.number(0, "periodic_y"), 1.0);
    EXPECT_EQ(cell.number(0, "kn"), 1.0e9);
    EXPECT_EQ(cell.number(0, "ks"), 0.5e9);
    EXPECT_EQ(cell.number(0, "friction"), 0.5);
    EXPECT_EQ(cell.number(0, "local_damping"), 0.7);
    EXPECT_EQ(cell.number(0, "pressure"), 1.0e5);
    EXPECT_EQ(cell.number(0, "rate_xx"), -5.0);
    EXPECT_EQ(cell.number(0, "rate_yy"), 5.0);
    EXPECT_GT(cell.number(0, "dt"), 0.0);

    const testing::Csv disks = testing::read_csv(dir / "sample" / "disks.csv");
    EXPECT_EQ(disks.header, (std::vector<std::string>{"id", "x", "y", "radius", "mass", "vx", "vy", "omega"}));
    ASSERT_EQ(disks.rows.size(), 600u);
    EXPECT_TRUE(disks.ends_with_newline);
    for (std::size_t k = 0; k < disks.rows.size(); ++k) {
        ASSERT_EQ(disks.rows[k].size(), 8u);
        EXPECT_EQ(disks.number(k, "id"), double(k));
        const double x = disks.number(k, "x"), y = disks.number(k, "y"), r = disks.number(k, "radius");
        EXPECT_TRUE(x >= 0.0 && x < lx && y >= 0.0 && y < ly) << k;  // wrapped into the cell
        EXPECT_TRUE(r >= 0.8e-3 && r <= 1.2e-3) << k;
        EXPECT_NEAR(disks.number(k, "mass"), 2650.0 * std::numbers::pi * r * r, 1e-12 * disks.number(k, "mass"));
    }

    // the bonds at the start of the timing: those made, less the ones the 10 warm-up steps broke
    // (a run without warm-up breaks the same ones in its first 10 steps: the same steps, bit for bit)
    bench::BenchOptions first = bo;
    first.write_sample.clear();
    first.warmup = 0;
    first.steps = 10;
    const bench::BenchResult early = bench::run_bench(first);
    const testing::Csv bonds = testing::read_csv(dir / "sample" / "bonds.csv");
    ASSERT_EQ(bonds.header.size(), 17u);
    EXPECT_EQ(bonds.header[0], "i");
    EXPECT_EQ(bonds.header[1], "j");
    EXPECT_EQ(bonds.rows.size(), written.bonds - early.bonds_broken_during_timing);
    for (std::size_t k = 0; k < bonds.rows.size(); ++k) {
        ASSERT_EQ(bonds.rows[k].size(), 17u);
        EXPECT_LT(bonds.number(k, "i"), 600.0);
        EXPECT_LT(bonds.number(k, "j"), 600.0);
        // the present length is the minimum image (a bond across an edge is not a cell long)
        // and within a small fraction of the radius of the length at bonding 10 steps earlier
        EXPECT_NEAR(bonds.number(k, "length"), bonds.number(k, "rest_length"), 0.05 * bonds.number(k, "radius")) << k;
        EXPECT_GT(bonds.number(k, "kn0"), 0.0);
        EXPECT_GT(bonds.number(k, "kr0"), 0.0);
        // every bond is cracked (20-90 % of its half-width) and breakable: finite strengths
        for (const char* s : {"tension_strength", "shear_strength", "moment_strength"}) {
            EXPECT_TRUE(std::isfinite(bonds.number(k, s)) && bonds.number(k, s) > 0.0) << s << " " << k;
        }
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace dembond
