// Regression tests of the quasi-static experiments (paper §3, Figs. 7-13; issue 4).
//
// Each test loads the real scenario file from experiments/paper/ and shrinks it with the same
// --set overrides a user would give (80 disks at a solid fraction of 0.5 instead of 244 at 0.51, faster strain rates, shorter
// shear), runs it through run_scenario into a temporary folder and checks properties of the
// series that must hold for any sample, not numbers of one draw:
//   - the pressure is the sum of its contact and bond parts (eq. 6 split in two);
//   - at the start of the compaction the bonds carry the load (no contacts yet);
//   - the count of broken bonds never falls, and intact + broken stays the initial count;
//   - the servo holds the mean stress during shear;
//   - unloading leaves a permanent volumetric strain.
// The full-size runs and what they show are in docs/quasi-static.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dembond/run.hpp"
#include "dembond/scenario.hpp"

namespace {

namespace fs = std::filesystem;

fs::path experiment(const std::string& name) {
    return fs::path(DEMBOND_SOURCE_DIR) / "experiments" / "paper" / (name + ".toml");
}

fs::path temp_dir(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / ("dembond-qs-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

/// series.csv as columns: numeric columns by name, plus the stage of each row.
struct Series {
    std::map<std::string, std::vector<double>> col;
    std::vector<std::string> stage;
    std::size_t rows() const { return stage.size(); }
    const std::vector<double>& operator[](const std::string& name) const {
        const auto it = col.find(name);
        if (it == col.end()) throw std::runtime_error("series.csv has no column " + name);
        return it->second;
    }
    /// Row indices of one stage.
    std::vector<std::size_t> in(const std::string& name) const {
        std::vector<std::size_t> r;
        for (std::size_t k = 0; k < stage.size(); ++k)
            if (stage[k] == name) r.push_back(k);
        return r;
    }
};

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
}

Series read_series(const fs::path& file) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    const auto header = split(line);
    Series s;
    while (std::getline(in, line)) {
        const auto cells = split(line);
        for (std::size_t k = 0; k < header.size() && k < cells.size(); ++k) {
            if (header[k] == "stage") s.stage.push_back(cells[k]);
            else s.col[header[k]].push_back(std::stod(cells[k]));
        }
    }
    return s;
}

struct RunOutput {
    fs::path dir;
    Series series;
    nlohmann::json summary;
};

/// Loads experiments/paper/NAME.toml with the overrides, runs it, reads its outputs.
RunOutput run_small(const std::string& name, std::vector<std::string> overrides) {
    overrides.push_back("output.snapshots=false");
    const dembond::Scenario s = dembond::load_scenario(experiment(name), overrides);
    dembond::RunOptions o;
    o.simulation = dembond::SimulationOptions::from_environment();
    o.out_dir = temp_dir(name);
    const dembond::RunResult r = dembond::run_scenario(s, o);
    EXPECT_EQ(r.status, "ok") << r.error;
    RunOutput out;
    out.dir = o.out_dir;
    out.series = read_series(o.out_dir / "series.csv");
    std::ifstream in(o.out_dir / "summary.json");
    out.summary = nlohmann::json::parse(in);
    return out;
}

double mean(const std::vector<double>& v, const std::vector<std::size_t>& rows) {
    double s = 0.0;
    for (std::size_t k : rows) s += v[k];
    return rows.empty() ? NAN : s / static_cast<double>(rows.size());
}

// The checks shared by every run: eq. 6's parts add up, bonds only ever break.
void check_bookkeeping(const RunOutput& r) {
    const Series& s = r.series;
    ASSERT_GT(s.rows(), 10u);
    double pmax = 0.0;
    for (double p : s["p"]) pmax = std::max(pmax, std::abs(p));
    const double bonds0 = r.summary["bonds_initial"].get<double>();
    for (std::size_t k = 0; k < s.rows(); ++k) {
        EXPECT_NEAR(s["p"][k], s["p_contact"][k] + s["p_bond"][k], 1e-9 * pmax) << "row " << k;
        EXPECT_EQ(s["bonds_intact"][k] + s["bonds_broken"][k], bonds0) << "row " << k;
        if (k > 0) {
            EXPECT_GE(s["bonds_broken"][k], s["bonds_broken"][k - 1]) << "row " << k;
        }
    }
}

/// The run's folder is kept when a check failed, for a look at series.csv.
void clean_up(const RunOutput& r) {
    if (!::testing::Test::HasFailure()) fs::remove_all(r.dir);
}

}  // namespace

// Figs. 7-9 in small: 80 disks compacted at 10/s to 300 kPa, unloaded to 3 kPa.
TEST(QuasiStatic, CompactionBondsCarryEarlyLoadAndLeavePermanentStrain) {
    const RunOutput r = run_small("compaction", {"packing.count=80", "packing.solid_fraction=0.5", "output.every=50",
                                     "stage.compact.cell.rate_xx=-10.0", "stage.compact.cell.rate_yy=-10.0",
                                     "stage.compact.until={quantity=\"p\", above=3.0e5}",
                                     "stage.unload.cell.rate_xx=5.0", "stage.unload.cell.rate_yy=5.0",
                                     "stage.unload.until={quantity=\"p\", below=3.0e3}"});
    check_bookkeeping(r);
    const Series& s = r.series;
    EXPECT_GT(r.summary["bonds_initial"].get<double>(), 40.0);  // ~1.2 bonds per disk at solid fraction 0.52
    EXPECT_EQ(r.summary["stages"][0]["end_reason"], "p above 300000");
    EXPECT_EQ(r.summary["stages"][1]["end_reason"], "p below 3000");

    // bonds carry the early load: over the first 2 % of volumetric strain almost all of it
    std::vector<std::size_t> early;
    for (std::size_t k : s.in("compact"))
        if (s["ev"][k] < 0.02 && s["p"][k] > 0.0) early.push_back(k);
    ASSERT_GT(early.size(), 3u);
    EXPECT_GT(mean(s["p_bond"], early) / mean(s["p"], early), 0.9);

    // compaction breaks bonds, and contacts carry a good part of the load at the end
    const std::size_t last_compact = s.in("compact").back();
    EXPECT_GT(s["bonds_broken"][last_compact], 0.0);
    EXPECT_GT(s["p_contact"][last_compact] / s["p"][last_compact], 0.2);

    // permanent volumetric strain after unloading: most of the compaction stays
    const double ev_max = s["ev"][last_compact];
    const double ev_end = s["ev"][s.in("unload").back()];
    EXPECT_GT(ev_max, 0.1);
    EXPECT_GT(ev_end, 0.0);
    EXPECT_GT(ev_end / ev_max, 0.5);
    clean_up(r);
}

// Figs. 10-11 in small: compaction to 50 kPa, a hold there, then pure shear with the servo on p.
TEST(QuasiStatic, ShearServoHoldsMeanStress) {
    const RunOutput r = run_small("shear-nc", {"packing.count=80", "packing.solid_fraction=0.5", "output.every=50",
                                   "stage.compact.cell.rate_xx=-10.0", "stage.compact.cell.rate_yy=-10.0",
                                   "stage.shear.cell.max_rate=5.0", "stage.hold.steps=20000",
                                   "stage.shear.until={quantity=\"gamma\", above=0.04}"});
    check_bookkeeping(r);
    const Series& s = r.series;
    const auto shear = s.in("shear");
    const auto hold = s.in("hold");
    ASSERT_FALSE(hold.empty());
    // the hold brings the sample to rest at the target before shear starts: gamma does not move
    EXPECT_NEAR(s["p"][hold.back()] / 5.0e4, 1.0, 0.02);
    EXPECT_NEAR(s["gamma"][hold.back()], s["gamma"][hold.front()], 1e-12);
    ASSERT_GT(shear.size(), 20u);
    // skip the first tenth of the shear: the servo takes over from the strain-rate compaction
    const std::vector<std::size_t> held(shear.begin() + shear.size() / 10, shear.end());
    const double target = 5.0e4;
    EXPECT_NEAR(mean(s["p"], held) / target, 1.0, 0.05);  // a proportional servo lags a contracting sample
    double var = 0.0;
    for (std::size_t k : held) var += std::pow(s["p"][k] - target, 2);
    EXPECT_LT(std::sqrt(var / static_cast<double>(held.size())) / target, 0.10);
    // it shears: pure shear strain reached, a shear stress carried, e11 and e22 apart
    EXPECT_GE(s["gamma"][shear.back()], 0.04);
    EXPECT_GT(mean(s["tau"], held), 0.0);

    // the cluster table before shear: one row per cluster of the snapshot's numbering
    std::ifstream in(r.dir / "clusters_before_shear.csv");
    ASSERT_TRUE(in.good());
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "cluster,size,gyration_radius,x,y,spans");
    int rows = 0, disks = 0;
    while (std::getline(in, line)) {
        const auto c = split(line);
        EXPECT_EQ(std::stoi(c[0]), rows);
        EXPECT_GE(std::stoi(c[1]), 2);
        EXPECT_GT(std::stod(c[2]), 0.0);
        disks += std::stoi(c[1]);
        ++rows;
    }
    EXPECT_EQ(rows, static_cast<int>(s["clusters"][hold.back()]));  // cluster_report = "hold"
    EXPECT_LE(disks, 80);
    clean_up(r);
}

// Figs. 12-13 in small: compaction to 1 MPa, unloading by the servo to 50 kPa, shear.
TEST(QuasiStatic, OverconsolidationLeavesPermanentStrainAndServoHolds) {
    const RunOutput r = run_small("shear-oc", {"packing.count=80", "packing.solid_fraction=0.5", "output.every=50",
                                   "stage.compact.cell.rate_xx=-10.0", "stage.compact.cell.rate_yy=-10.0",
                                   "stage.unload.steps=20000",
                                   "stage.shear.cell.rate_xx=-1.0", "stage.shear.cell.rate_yy=1.0",
                                   "stage.shear.cell.max_rate=5.0",
                                   "stage.shear.until={quantity=\"gamma\", above=0.04}"});
    check_bookkeeping(r);
    const Series& s = r.series;
    const auto compact = s.in("compact"), unload = s.in("unload"), shear = s.in("shear");
    ASSERT_FALSE(unload.empty());
    ASSERT_GT(shear.size(), 10u);
    const double ev_max = s["ev"][compact.back()];
    const double ev_unloaded = s["ev"][unload.back()];
    EXPECT_GT(s["p"][compact.back()], 1.0e6 * 0.999);
    // the servo brought p down to 50 kPa, and most of the compaction stayed
    EXPECT_NEAR(s["p"][unload.back()] / 5.0e4, 1.0, 0.05);
    EXPECT_GT(ev_unloaded, 0.0);
    EXPECT_GT(ev_unloaded / ev_max, 0.5);
    EXPECT_LT(ev_unloaded, ev_max);  // some elastic rebound
    EXPECT_NEAR(mean(s["p"], shear) / 5.0e4, 1.0, 0.05);
    clean_up(r);
}

// Without bonds the bond part of the pressure is zero throughout, and there are no clusters.
TEST(QuasiStatic, UnbondedRunHasNoBondPressure) {
    // (the servo is checked on the bonded runs: a compaction of loose unbonded disks as fast
    // as this one overshoots 50 kPa in a dynamic jam that then collapses)
    const RunOutput r = run_small("shear-nc-unbonded", {"packing.count=80", "packing.solid_fraction=0.5", "output.every=50",
                                            "stage.compact.cell.rate_xx=-10.0", "stage.compact.cell.rate_yy=-10.0",
                                            "stage.shear.until={quantity=\"gamma\", above=0.01}"});
    check_bookkeeping(r);
    EXPECT_EQ(r.summary["bonds_initial"].get<double>(), 0.0);
    for (double pb : r.series["p_bond"]) EXPECT_EQ(pb, 0.0);
    for (double c : r.series["clusters"]) EXPECT_EQ(c, 0.0);
    // the cluster table is written, with its header and no rows
    std::ifstream in(r.dir / "clusters_before_shear.csv");
    std::string header, row;
    ASSERT_TRUE(std::getline(in, header));
    EXPECT_EQ(header, "cluster,size,gyration_radius,x,y,spans");
    EXPECT_FALSE(std::getline(in, row));
    clean_up(r);
}
