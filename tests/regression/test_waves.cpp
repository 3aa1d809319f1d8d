// Small versions of the stress-wave experiments of the paper (experiments/paper/wave-soft,
// wave-stiff, wave-breakable; docs/waves.md): the scenario files themselves, run through
// run_experiment with overrides that put them on the lower-left corner of the same deposit
// (x < 20 mm, y < 25 mm: 130-odd disks of data/wave-deposit.csv) with five bands of 4.7 mm as
// regions 2-6 and a window of 60 us.
//
// They check what docs/waves.md reports for the full runs: the front reaches the regions in
// order and all of them, at a speed within 15 % of the affine estimate; the energy bookkeeping
// closes without damping (ke + e_bond + e_contact + w_friction = w_boundary + the kinetic energy
// given to the boundary row by the velocity step, to 1 %); bonds 15 times stiffer give a wave
// sqrt(15) times faster and sharper; the same stress step gives a velocity sqrt(15) smaller
// through the stiffer bonds; and the bond strength (T) governs the signal above the first
// section of the deposit, with broken bonds (breaks.csv) in the weak run, none of them in the
// loaded row's bonds. The polydisperse deposit (wave-soft-poly, wave-stiff-poly) runs in full:
// its stiff / soft speed ratio is sqrt(15) as on the equal disks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "dembond/experiment.hpp"

namespace dembond {
namespace {

namespace fs = std::filesystem;

const fs::path kPaper = fs::path(DEMBOND_SOURCE_DIR) / "experiments" / "paper";
constexpr double kV0 = 1.0;  // m/s, the boundary speed of the scenarios

fs::path temp_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("dembond-waves-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

/// The lower-left corner of the stored deposit, as a packing file.
fs::path corner_packing(const fs::path& dir) {
    std::ifstream in(kPaper / "data" / "wave-deposit.csv");
    const fs::path out_path = dir / "corner.csv";
    std::ofstream out(out_path);
    std::string line;
    bool header = false;
    int kept = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') { out << line << "\n"; continue; }
        if (!header) { out << "# the disks of wave-deposit.csv with x < 20 mm and y < 25 mm\n" << line << "\n"; header = true; continue; }
        double x, y;
        char comma;
        std::stringstream ss(line);
        ss >> x >> comma >> y;
        if (x < 20e-3 && y < 25e-3) { out << line << "\n"; ++kept; }
    }
    EXPECT_GT(kept, 100);
    return out_path;
}

std::vector<std::string> small_overrides(const fs::path& packing) {
    std::vector<std::string> o{"packing.file=\"" + packing.string() + "\"",
                               "stage.wave.duration=6.0e-5",
                               "stage.release.steps=1500",
                               "output.snapshot_every=0"};
    const double edges[] = {1.5e-3, 6.2e-3, 10.9e-3, 15.6e-3, 20.3e-3, 26.0e-3};
    for (int k = 1; k <= 6; ++k) o.push_back("region.region_" + std::to_string(k) + ".xmax=20.0e-3");
    for (int k = 2; k <= 6; ++k) {
        o.push_back("region.region_" + std::to_string(k) + ".ymin=" + std::to_string(edges[k - 2]));
        o.push_back("region.region_" + std::to_string(k) + ".ymax=" + std::to_string(edges[k - 1]));
    }
    return o;
}

struct Table {
    std::map<std::string, std::vector<double>> col;
    const std::vector<double>& operator[](const std::string& name) const {
        const auto it = col.find(name);
        if (it == col.end()) throw std::runtime_error("no column " + name);
        return it->second;
    }
};

Table read_table(const fs::path& p) {
    std::ifstream in(p);
    std::string line;
    std::vector<std::string> names;
    Table t;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;  // a packing file's provenance lines
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
        if (names.empty()) { names = cells; continue; }
        for (std::size_t k = 0; k < names.size() && k < cells.size(); ++k) {
            try {
                t.col[names[k]].push_back(std::stod(cells[k]));
            } catch (const std::exception&) {
            }
        }
    }
    return t;
}

nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

/// First time |v| reaches `level`, linearly interpolated; -1 if never.
double arrival(const std::vector<double>& t, const std::vector<double>& v, double level) {
    for (std::size_t k = 1; k < t.size(); ++k)
        if (std::abs(v[k]) >= level)
            return t[k - 1] + (level - std::abs(v[k - 1])) / (std::abs(v[k]) - std::abs(v[k - 1])) * (t[k] - t[k - 1]);
    return -1.0;
}

struct WaveRun {
    Table series;
    nlohmann::json summary;
    std::vector<double> arrivals;  ///< regions 1-6, 10 % of v0
    double speed = 0.0;            ///< fitted to regions 2-6
    double rise2 = 0.0;            ///< region 2, 10 % to 90 % of v0
};

WaveRun run_wave(const std::string& name, const fs::path& dir, const std::vector<std::string>& overrides) {
    RunOptions o;
    o.simulation = SimulationOptions::from_environment();
    o.out_dir = dir / name;
    const RunResult r = run_experiment(kPaper / (name + ".toml"), overrides, o);
    EXPECT_EQ(r.status, "ok") << r.error;
    WaveRun w;
    w.series = read_table(o.out_dir / "series.csv");
    w.summary = read_json(o.out_dir / "summary.json");
    const auto& t = w.series["time"];
    std::vector<double> ts, ys;
    for (int k = 1; k <= 6; ++k) {
        const std::string name_k = "region_" + std::to_string(k);
        w.arrivals.push_back(arrival(t, w.series["vy_" + name_k], 0.1 * kV0));
        double ymin = 0, ymax = 0;
        for (const auto& reg : w.summary["regions"])
            if (reg["name"] == name_k) { ymin = std::max(0.0, reg["ymin"].get<double>()); ymax = reg["ymax"]; }
        if (k >= 2 && w.arrivals.back() > 0) { ts.push_back(w.arrivals.back()); ys.push_back(0.5 * (ymin + ymax)); }
    }
    double mt = 0, my = 0, sty = 0, stt = 0;
    for (std::size_t k = 0; k < ts.size(); ++k) { mt += ts[k] / ts.size(); my += ys[k] / ys.size(); }
    for (std::size_t k = 0; k < ts.size(); ++k) { sty += (ts[k] - mt) * (ys[k] - my); stt += (ts[k] - mt) * (ts[k] - mt); }
    w.speed = stt > 0 ? sty / stt : 0.0;
    w.rise2 = arrival(t, w.series["vy_region_2"], 0.9 * kV0) - w.arrivals[1];
    return w;
}

class Waves : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new fs::path(temp_dir("suite"));
        overrides_ = new std::vector<std::string>(small_overrides(corner_packing(*dir_)));
    }
    static void TearDownTestSuite() {
        fs::remove_all(*dir_);
        delete dir_;
        delete overrides_;
    }
    static fs::path* dir_;
    static std::vector<std::string>* overrides_;
};
fs::path* Waves::dir_ = nullptr;
std::vector<std::string>* Waves::overrides_ = nullptr;

TEST_F(Waves, SoftFrontRisesRegionByRegionAtTheExpectedSpeed) {
    const WaveRun w = run_wave("wave-soft", *dir_, *overrides_);
    // the scenario's preparation: at rest before the step, then the step at t = 0
    const auto& stages = w.summary["stages"];
    ASSERT_EQ(stages.size(), 3u);
    EXPECT_LT(stages[1]["ke"].get<double>(), 1e-12);
    EXPECT_EQ(w.summary["boundary_velocity"][1].get<double>(), -kV0);
    EXPECT_DOUBLE_EQ(w.series["time"].front(), 0.0);
    for (int k = 0; k < 6; ++k) {
        EXPECT_GT(w.arrivals[k], 0.0) << "region " << k + 1 << " not reached";
        if (k > 0) {
            EXPECT_GT(w.arrivals[k], w.arrivals[k - 1]) << "region " << k + 1 << " before region " << k;
        }
    }
    const double expected = w.summary["expected_wave_speed"];
    EXPECT_NEAR(w.speed / expected, 1.0, 0.15) << "fitted " << w.speed << " m/s, affine " << expected << " m/s";
    // velocities stay physical: at most twice the boundary speed (free-surface doubling) plus overshoot
    for (int k = 1; k <= 6; ++k)
        for (double v : w.series["vy_region_" + std::to_string(k)]) ASSERT_LT(std::abs(v), 2.6 * kV0);
}

/// Energy against work in a velocity-step run: ke + e_bond + e_contact + w_friction against
/// w_boundary plus the kinetic energy 1/2 m v0^2 that the step gives the loaded group by fiat
/// (m: summary.json's group_mass), no force supplying it.
struct Bookkeeping {
    double worst = 0.0;  ///< largest |energy change - work| over the record
    double scale = 0.0;  ///< largest |work|
    double jump = 0.0;
};

Bookkeeping bookkeeping(const WaveRun& w) {
    const Table& t = w.series;
    Bookkeeping b;
    b.jump = 0.5 * w.summary["wave_speed_estimate"]["group_mass"].get<double>() * kV0 * kV0;
    const double e0 = t["ke"][0] + t["e_bond"][0] + t["e_contact"][0] + t["w_friction"][0];
    for (std::size_t k = 1; k < t["time"].size(); ++k) {
        const double e = t["ke"][k] + t["e_bond"][k] + t["e_contact"][k] + t["w_friction"][k];
        const double work = t["w_boundary"][k] - t["w_boundary"][0] + b.jump;
        b.worst = std::max(b.worst, std::abs(e - e0 - work));
        b.scale = std::max(b.scale, std::abs(work));
    }
    return b;
}

TEST_F(Waves, EnergyBookkeepingClosesWithoutDamping) {
    const WaveRun w = run_wave("wave-soft", *dir_, *overrides_);
    const Table& t = w.series;
    for (std::size_t k = 1; k < t["time"].size(); ++k)
        EXPECT_EQ(t["w_damping"][k], t["w_damping"][0]);  // no damping once the wave starts
    // equal disks: the group's mass is its share of the total
    const auto& est = w.summary["wave_speed_estimate"];
    EXPECT_NEAR(est["group_mass"].get<double>(),
                est["mass"].get<double>() * est["group_disks"].get<double>() / est["disks"].get<double>(),
                1e-12 * est["mass"].get<double>());
    const Bookkeeping b = bookkeeping(w);
    EXPECT_GT(b.scale, 10 * b.jump);  // the boundary does real work
    EXPECT_LT(b.worst, 0.01 * b.scale);
}

TEST_F(Waves, StiffBondsGiveAFasterSharperWave) {
    const WaveRun soft = run_wave("wave-soft", *dir_, *overrides_);
    const WaveRun stiff = run_wave("wave-stiff", *dir_, *overrides_);
    EXPECT_DOUBLE_EQ(stiff.summary["parameters"]["bonding"]["E"].get<double>(),
                     15.0 * soft.summary["parameters"]["bonding"]["E"].get<double>());
    for (int k = 1; k < 6; ++k) EXPECT_GT(stiff.arrivals[k], stiff.arrivals[k - 1]);
    // the contacts open under the tensile front, so the bonds carry it: sqrt(15) = 3.87
    EXPECT_NEAR(stiff.speed / soft.speed, std::sqrt(15.0), 0.1 * std::sqrt(15.0));
    ASSERT_GT(soft.rise2, 0.0);
    ASSERT_GT(stiff.rise2, 0.0);
    EXPECT_LT(stiff.rise2 / soft.rise2, 0.5);
}

/// Median |vy| of the loaded row (region 1) over the second half of the front's rise to region 6.
double rising_row_velocity(const WaveRun& w) {
    const auto& t = w.series["time"];
    const auto& v = w.series["vy_region_1"];
    std::vector<double> window;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= 0.5 * w.arrivals[5] && t[k] <= w.arrivals[5]) window.push_back(std::abs(v[k]));
    if (window.empty()) return 0.0;
    std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
    return window[window.size() / 2];
}

TEST_F(Waves, StressStepMovesTheStifferDepositLess) {
    // [[stage.force]] in place of the velocity: the same force through bonds 15 times stiffer
    // gives a front sqrt(15) faster and a particle velocity sqrt(15) smaller (stress = rho c v);
    // and without damping the force's work is all the energy there is (no velocity jump term)
    const WaveRun soft = run_wave("wave-soft-stress", *dir_, *overrides_);
    const WaveRun stiff = run_wave("wave-stiff-stress", *dir_, *overrides_);
    EXPECT_EQ(soft.summary["boundary_force"][1].get<double>(), -5.64e4);
    EXPECT_FALSE(soft.summary.contains("boundary_velocity"));
    for (const WaveRun* w : {&soft, &stiff}) {
        for (int k = 0; k < 6; ++k) ASSERT_GT(w->arrivals[k], 0.0) << "region " << k + 1 << " not reached";
        const Table& t = w->series;
        const double e0 = t["ke"][0] + t["e_bond"][0] + t["e_contact"][0] + t["w_friction"][0];
        double worst = 0.0, scale = 0.0;
        for (std::size_t k = 1; k < t["time"].size(); ++k) {
            const double e = t["ke"][k] + t["e_bond"][k] + t["e_contact"][k] + t["w_friction"][k];
            const double work = t["w_boundary"][k] - t["w_boundary"][0];
            worst = std::max(worst, std::abs(e - e0 - work));
            scale = std::max(scale, std::abs(work));
        }
        EXPECT_GT(scale, 0.0);
        EXPECT_LT(worst, 0.01 * scale) << "energy against the force's work";
    }
    EXPECT_NEAR(stiff.speed / soft.speed, std::sqrt(15.0), 0.1 * std::sqrt(15.0));
    const double ratio = rising_row_velocity(stiff) / rising_row_velocity(soft);
    EXPECT_NEAR(ratio, 1.0 / std::sqrt(15.0), 0.2 / std::sqrt(15.0)) << "row velocity stiff / soft";
}

TEST_F(Waves, BondStrengthGovernsTheSignal) {
    RunOptions o;
    o.simulation = SimulationOptions::from_environment();
    o.out_dir = *dir_ / "wave-breakable";
    const RunResult r = run_experiment(kPaper / "wave-breakable.toml", *overrides_, o);
    ASSERT_EQ(r.status, "ok") << r.error;
    const Table t = read_table(o.out_dir / "series.csv");
    const char* labels[] = {"strong", "intermediate", "weak"};
    double peak[3], peak3[3] = {0.0, 0.0, 0.0};
    long broken[3];
    for (int s = 0; s < 3; ++s) {
        peak[s] = 0.0;
        for (double v : t[std::string("vy_region_2_") + labels[s]]) peak[s] = std::max(peak[s], std::abs(v));
        // above the first section of the deposit, where the bonds break: region 3
        const Table own = read_table(o.out_dir / labels[s] / "series.csv");  // kept alive for the loop
        for (double v : own["vy_region_3"]) peak3[s] = std::max(peak3[s], std::abs(v));
        const nlohmann::json sub = read_json(o.out_dir / labels[s] / "summary.json");
        EXPECT_TRUE(sub["parameters"]["bonding"]["breakable"].get<bool>());
        broken[s] = std::lround(sub["final"]["bonds_broken"].get<double>());
    }
    // the full run, region 2: 0.97, 0.54, 0.38 m/s (docs/waves.md); this corner's region 2
    // (1.5-6.2 mm) holds the broken section, so it moves with the loaded row: 1.07, 1.02, 0.87;
    // above it, region 3: 1.04, 0.25, 0.06 m/s
    EXPECT_GT(peak[0], peak[2]) << "strong vs weak, region 2";
    EXPECT_GT(peak3[0], 2.0 * peak3[1]) << "strong vs intermediate, region 3";
    EXPECT_GT(peak3[1], 2.0 * peak3[2]) << "intermediate vs weak, region 3";
    EXPECT_GT(broken[2], 0);
    EXPECT_GE(broken[2], broken[0]);
    // the picture of the broken bonds: breaks.csv of the weak run, one row per break
    std::ifstream breaks(o.out_dir / "weak" / "breaks.csv");
    std::string header;
    std::getline(breaks, header);
    EXPECT_EQ(header, "step,time,i,j,x,y,mode");
    long rows = 0;
    for (std::string line; std::getline(breaks, line);) {
        ++rows;
        // the loaded row's bonds never crack (unbreakable_groups): every break is above them,
        // whose midpoints lie below 2.5 mm
        std::stringstream ss(line);
        std::string cell;
        for (int c = 0; c < 6 && std::getline(ss, cell, ','); ++c) {
        }
        EXPECT_GT(std::stod(cell), 2.5e-3) << line;
    }
    EXPECT_EQ(rows, broken[2]);
}

TEST_F(Waves, PolydisperseDepositCarriesTheStiffWaveSqrt15Faster) {
    // the second sample really is polydisperse: radii drawn uniform in 0.8-1.2 mm (500 disks:
    // the extremes within 0.01 mm of the bounds, the standard deviation 0.4 mm / sqrt(12))
    std::vector<double> radii;
    {
        const Table deposit = read_table(kPaper / "data" / "wave-deposit-poly.csv");
        radii = deposit["r"];  // a copy: the table is a temporary of this block
    }
    ASSERT_GT(radii.size(), 400u);
    double mean = 0.0, var = 0.0;
    for (double r : radii) mean += r / radii.size();
    for (double r : radii) var += (r - mean) * (r - mean) / radii.size();
    EXPECT_LT(*std::min_element(radii.begin(), radii.end()), 0.81e-3);
    EXPECT_GT(*std::max_element(radii.begin(), radii.end()), 1.19e-3);
    EXPECT_NEAR(std::sqrt(var), 0.4e-3 / std::sqrt(12.0), 0.01e-3);
    EXPECT_NEAR(mean, 1.0e-3, 0.02e-3);

    // the scenario files in full (a second each), without snapshots
    const std::vector<std::string> no_snapshots{"output.snapshot_every=0"};
    const WaveRun soft = run_wave("wave-soft-poly", *dir_, no_snapshots);
    const WaveRun stiff = run_wave("wave-stiff-poly", *dir_, no_snapshots);
    EXPECT_DOUBLE_EQ(stiff.summary["parameters"]["bonding"]["E"].get<double>(),
                     15.0 * soft.summary["parameters"]["bonding"]["E"].get<double>());
    for (const WaveRun* w : {&soft, &stiff}) {
        EXPECT_GT(w->arrivals[0], 0.0) << "region 1 not reached";
        for (int k = 1; k < 6; ++k) EXPECT_GT(w->arrivals[k], w->arrivals[k - 1]) << "region " << k + 1;
        // the affine estimate is an upper bound in a disordered network (docs/waves.md §2):
        // measured 0.905 of it here, 0.968 on the equal disks
        const double expected = w->summary["expected_wave_speed"];
        EXPECT_LT(w->speed, expected);
        EXPECT_GT(w->speed, 0.85 * expected) << "fitted " << w->speed << " m/s, affine " << expected;
        // the energy closes with the loaded row's own mass (15 disks of unequal size)
        const Bookkeeping b = bookkeeping(*w);
        EXPECT_LT(b.worst, 0.01 * b.scale);
    }
    // only the bonds carry a tensile front (the contacts open), so the stiff run is the soft one
    // with time compressed by sqrt(15): measured 3.872 on this deposit, 3.871 on the equal disks
    // (docs/waves.md §6); 2 % leaves room for the series' sampling of the front (every 2 steps)
    EXPECT_NEAR(stiff.speed / soft.speed, std::sqrt(15.0), 0.02 * std::sqrt(15.0));
    ASSERT_GT(soft.rise2, 0.0);
    EXPECT_NEAR(stiff.rise2 / soft.rise2, 1.0 / std::sqrt(15.0), 0.1 / std::sqrt(15.0));
}

}  // namespace
}  // namespace dembond
