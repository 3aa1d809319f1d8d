// The stage loop of a run and its outputs.
#include <fmt/format.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "dembond/generate.hpp"
#include "dembond/output.hpp"
#include "dembond/run.hpp"
#include "dembond/series.hpp"
#include "dembond/simulation.hpp"
#include "dembond/trent_bond.hpp"
#include "dembond/wave_speed.hpp"
#include "run/health.hpp"
#include "run/output_dir.hpp"

namespace dembond {

namespace {
std::atomic<bool> g_stop{false};
// the first SIGINT, SIGTERM or SIGHUP asks for a stop at the end of the step; a second SIGINT
// (Ctrl-C again: the user will not wait) ends the process at once, with the status of Ctrl-C
extern "C" void on_interrupt(int sig) {
    if (sig == SIGINT && g_stop.exchange(true)) ::_exit(130);
    g_stop.store(true);
}
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

void request_stop() { g_stop.store(true); }
bool stop_requested() { return g_stop.load(); }
void install_interrupt_handler() {
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    std::signal(SIGHUP, on_interrupt);  // the terminal closed: stop cleanly too
}

std::string format_progress(const Progress& p) {
    std::string left = p.seconds_left >= 0 ? fmt::format("{:.0f} s left", p.seconds_left) : std::string("? left");
    std::string bar;
    if (p.fraction >= 0) {
        const int filled = static_cast<int>(std::round(20 * std::clamp(p.fraction, 0.0, 1.0)));
        bar = "[" + std::string(filled, '#') + std::string(20 - filled, '.') + "] ";
    }
    return fmt::format("{}{} step {} t={:.4g} s {:.3g} steps/s {}", bar, p.stage, p.step, p.time, p.steps_per_second, left);
}

void check_output_dir(const std::filesystem::path& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(fmt::format("cannot create the output folder {}: {}", dir.string(), ec.message()));
    const auto probe = dir / ".dembond-write-test";
    {
        std::ofstream out(probe);
        const bool ok = (out << "ok") && out.flush();
        out.close();
        if (!ok || out.fail()) {
            std::filesystem::remove(probe, ec);
            throw std::runtime_error(fmt::format("cannot write into the output folder {}", dir.string()));
        }
    }
    std::filesystem::remove(probe, ec);
}

namespace {

nlohmann::json scenario_parameters(const Scenario& s) {
    nlohmann::json p;
    p["seed"] = s.seed;
    p["disks_requested"] = s.packing.count;
    p["solid_fraction"] = s.packing.solid_fraction;
    p["material"] = {{"density", s.material.density}, {"kn", s.material.kn}, {"ks", s.material.ks},
                     {"friction", s.material.friction}, {"damping_ratio", s.material.damping_ratio}};
    if (s.bonding.enabled) {
        const BondMaterial& m = s.bonding.material;
        p["bonding"] = {{"model", m.model == BondModel::trent ? "trent" : "linear"},
                        {"gap_ratio", s.bonding.gap_ratio}, {"E", m.E}, {"nu", m.nu}, {"T", m.T},
                        {"crack_speed", m.crack_speed}, {"breakable", m.breakable},
                        {"damage_law", m.damage_law == DamageLaw::exact ? "exact" : "linear"},
                        {"stress_measure", m.stress_measure == BondStressMeasure::ligament ? "ligament" : "nominal"},
                        {"alpha", {s.bonding.alpha.min, s.bonding.alpha.max}},
                        {"initial_crack", {s.bonding.initial_crack.min, s.bonding.initial_crack.max}}};
    }
    {  // how the disks were made; a packing file's leading '#' lines say where it came from
        const PackingSpec& k = s.packing;
        const char* generators[] = {"random", "hex", "file", "deposition"};
        nlohmann::json pk = {{"generator", generators[static_cast<int>(k.kind)]}};
        if (k.kind == PackingSpec::Kind::file) {
            pk["file"] = k.file.string();
            std::vector<std::string> notes;
            std::ifstream in(k.file);
            for (std::string line; std::getline(in, line) && !line.empty() && line[0] == '#';) notes.push_back(line.substr(1));
            pk["notes"] = notes;
        } else if (k.kind == PackingSpec::Kind::deposition) {
            pk.update({{"count", k.count}, {"width", k.width}, {"gravity", k.gravity}, {"batch", k.batch},
                       {"settle_damping", k.settle_damping}});
        }
        p["packing"] = pk;
    }
    p["overrides"] = s.overrides;
    return p;
}

class Run {
public:
    Run(const Scenario& s, const RunOptions& o) : s_(s), o_(o) {}

    RunResult execute() {
        const auto t0 = Clock::now();
        RunResult result;
        summary_["name"] = s_.name;
        summary_["scenario"] = std::filesystem::absolute(s_.path).string();
        summary_["parameters"] = scenario_parameters(s_);
        summary_["status"] = "running";
        try {
            write_summary();
        } catch (const std::exception& e) {  // nothing ran, and there is no summary to say so
            result.status = "failed";
            result.error = e.what();
            result.wall_seconds = seconds_since(t0);
            return result;
        }
        try {
            simulate();
            result.status = interrupted_ ? "interrupted" : "ok";
        } catch (const ScenarioError& e) {
            result.status = "failed";
            result.error = e.what();
            result.scenario_error = true;
        } catch (const std::exception& e) {
            result.status = "failed";
            result.error = e.what();
        }
        result.wall_seconds = seconds_since(t0);
        summary_["status"] = result.status;
        summary_["error"] = result.error;
        summary_["wall_seconds"] = result.wall_seconds;
        summary_["stages"] = stages_;
        try {
            write_summary();
        } catch (const std::exception& e) {  // a write error is the run's failure, never an abort
            result.error = result.status == "failed" ? result.error + "; then " + e.what() : std::string(e.what());
            result.status = "failed";
            summary_["status"] = result.status;
            summary_["error"] = result.error;
            try {
                write_summary();  // a smaller file may still fit
            } catch (const std::exception&) {
            }
        }
        return result;
    }

private:
    void write_summary() { write_file_atomically(o_.out_dir / "summary.json", summary_.dump(2) + "\n"); }

    void simulate() {
        SimulationOptions so;
        so.threads = o_.threads;
        Simulation sim(build_world(s_), so);
        World& w = sim.world();
        const double stable = sim.stable_time_step(s_.dt_safety);
        if (s_.dt > 0.0) {
            if (s_.dt > stable && !s_.dt_force)
                throw ScenarioError(s_.dt_file.empty() ? s_.path.string() : s_.dt_file, s_.dt_line, "time.dt",
                                    fmt::format("{:g} s is above the stable time step {:g} s (safety {:g} times "
                                                "sqrt(m/k) of the stiffest spring); lower it or set time.force = true",
                                                s_.dt, stable, s_.dt_safety));
            w.dt = s_.dt;
        } else {
            w.dt = stable;
        }
        summary_["dt"] = w.dt;
        summary_["stable_dt"] = stable;
        summary_["disks"] = w.disks.size();
        summary_["bonds_initial"] = w.bonds.size();
        summary_["regions"] = nlohmann::json::array();
        for (const Region& r : s_.regions)
            summary_["regions"].push_back({{"name", r.name}, {"xmin", r.xmin}, {"xmax", r.xmax}, {"ymin", r.ymin}, {"ymax", r.ymax}});
        write_summary();

        if (s_.output.probe) describe_probe_bond(w);
        SeriesSampler sampler(w, s_.regions, s_.output.probe);
        SeriesWriter series(o_.out_dir / "series.csv", sampler.names(), s_.output.columns);
        BreaksWriter breaks(o_.out_dir / "breaks.csv");
        const HealthMonitor health(w);
        // a series row, then the check of its energies (the offending row stays in the file)
        auto record = [&](const std::string& stage, const std::vector<double>& row) {
            series.row(w.step, w.time, stage, row);
            health.check_row(w, sampler.names(), row);
        };
        std::unique_ptr<SnapshotWriter> snaps;
        if (s_.output.snapshots) snaps = std::make_unique<SnapshotWriter>(o_.out_dir);
        const auto run_start = Clock::now();
        auto last_progress = Clock::now();
        std::vector<double> last;
        // [output] record_from: the stages before it prepare the sample and are not recorded
        std::size_t first_recorded = 0;
        for (std::size_t k = 0; k < s_.stages.size(); ++k)
            if (s_.stages[k].name == s_.output.record_from) first_recorded = k;

        for (std::size_t si = 0; si < s_.stages.size() && !interrupted_; ++si) {
            const StageSpec& st = s_.stages[si];
            sim.set_controls(st.controls);
            const bool recording = si >= first_recorded;
            if (si == first_recorded && si > 0) {  // the clock starts with the recording
                w.time = 0.0;
                w.step = 0;
            }
            if (si == first_recorded && !s_.experiment.wave_group.empty()) record_wave(sim, st);
            const double t_start = w.time;
            const std::int64_t step_start = w.step;
            std::vector<int> qi;
            for (const Crossing& c : st.end.crossings) {
                qi.push_back(sampler.index(c.quantity));
                if (qi.back() < 0)
                    throw ScenarioError(s_.path.string(), st.line, fmt::format("stage.{}.until.quantity", st.name),
                                        fmt::format("no measured quantity \"{}\" (see docs/output-format.md)", c.quantity));
            }
            if (si == first_recorded) {
                record(st.name, sampler.sample(sim));
                if (snaps) snaps->write(w);
            }
            std::string reason;
            const auto stage_wall = Clock::now();
            // cheap enough to test a measured end every step on small samples
            const std::int64_t check_every = w.disks.size() > 20000 ? 10 : 1;
            while (true) {
                const double elapsed = w.time - t_start;
                const std::int64_t steps = w.step - step_start;
                if (st.end.duration && elapsed >= *st.end.duration * (1.0 - 1e-12)) { reason = "duration"; break; }
                if (st.end.steps && steps >= *st.end.steps) { reason = "steps"; break; }
                if (!qi.empty() && steps > 0 && steps % check_every == 0) {
                    const std::vector<double> now = sampler.sample(sim);
                    for (std::size_t c = 0; c < qi.size() && reason.empty(); ++c) {
                        const Crossing& x = st.end.crossings[c];
                        if (x.above ? now[qi[c]] >= x.value : now[qi[c]] <= x.value)
                            reason = x.quantity + (x.above ? " above " : " below ") + format_number(x.value);
                    }
                    if (!reason.empty()) break;
                }
                if (stop_requested()) { interrupted_ = true; reason = "interrupted"; break; }
                sim.step();
                health.check_step(w);
                if (!w.breaks.empty()) {
                    breaks.write(w.breaks);
                    w.breaks.clear();
                }
                if (recording && w.step % s_.output.series_every == 0) record(st.name, sampler.sample(sim));
                if (recording && snaps && s_.output.snapshot_every > 0 && w.step % s_.output.snapshot_every == 0) snaps->write(w);
                if (o_.on_progress && seconds_since(last_progress) > 0.2) {
                    last_progress = Clock::now();
                    Progress p;
                    p.stage = st.name;
                    p.step = w.step;
                    p.time = w.time;
                    const double wall = seconds_since(stage_wall);
                    p.steps_per_second = (w.step - step_start) / std::max(wall, 1e-9);
                    if (st.end.duration) p.fraction = (w.time - t_start) / *st.end.duration;
                    if (st.end.steps) p.fraction = std::max(p.fraction, double(w.step - step_start) / *st.end.steps);
                    if (p.fraction > 0) p.seconds_left = wall * (1.0 - p.fraction) / p.fraction;
                    o_.on_progress(p);
                }
            }
            // the state at the stage's end, unless the step's row is already written (an
            // interruption included: a second row for the same step would break "one row per
            // output step")
            if (recording && w.step % s_.output.series_every != 0)
                record(st.name, last = sampler.sample(sim));
            if (recording && snaps && (s_.output.snapshot_every == 0 || w.step % s_.output.snapshot_every != 0)) snaps->write(w);
            if (st.name == s_.output.cluster_report && reason != "interrupted") write_cluster_report(w);
            stages_.push_back({{"name", st.name}, {"steps", w.step - step_start}, {"time", w.time - t_start},
                               {"end_reason", reason}, {"ke", kinetic_energy(w)}});
            summary_["stages"] = stages_;
            write_summary();
        }
        last = sampler.sample(sim);
        nlohmann::json final;
        for (std::size_t k = 0; k < sampler.names().size(); ++k)
            final[sampler.names()[k]] = std::isfinite(last[k]) ? nlohmann::json(last[k]) : nlohmann::json(nullptr);
        summary_["final"] = final;
        summary_["steps"] = w.step;
        summary_["simulated_time"] = w.time;
        summary_["neighbor_rebuilds"] = sim.neighbor_rebuilds();
        summary_["run_seconds"] = seconds_since(run_start);
    }

    /// [output] cluster_report: one row per cluster of two or more bonded disks at the end of
    /// the named stage (the same numbering as the snapshot's `cluster` ids), with its shape.
    void write_cluster_report(const World& w) {
        const Clusters clusters = find_clusters(w);
        const std::vector<ClusterShape> shapes = cluster_shapes(w, clusters);
        CsvWriter csv(o_.out_dir / s_.output.cluster_file, {"cluster", "size", "gyration_radius", "x", "y", "spans"});
        for (std::size_t c = 0; c < shapes.size(); ++c)
            csv.row({std::to_string(c), std::to_string(shapes[c].size), format_number(shapes[c].gyration_radius),
                     format_number(shapes[c].centre.x), format_number(shapes[c].centre.y), shapes[c].spans ? "1" : "0"});
        summary_["cluster_report"] = {{"stage", s_.output.cluster_report}, {"file", s_.output.cluster_file},
                                      {"clusters", shapes.size()}};
    }

    /// [experiment] wave_group: the boundary velocity and the affine estimate of the wave speed
    /// (include/dembond/wave_speed.hpp) of the sample as it is when recording starts.
    void record_wave(const Simulation& sim, const StageSpec& st) {
        const World& w = sim.world();
        const ExperimentSpec& e = s_.experiment;
        for (std::size_t p = 0; p < st.prescribed_groups.size(); ++p)
            if (st.prescribed_groups[p] == e.wave_group)
                summary_["boundary_velocity"] = {st.controls.prescribed[p].velocity.x, st.controls.prescribed[p].velocity.y};
        const int g = w.group_index(e.wave_group);
        std::size_t members = 0;
        for (std::size_t k = 0; k < w.disks.size(); ++k)
            if (g >= 0 && (w.disks.groups[k] >> g) & 1u) ++members;
        const WaveSpeedEstimate est = affine_wave_speed(w, e.wave_direction);
        summary_["expected_wave_speed"] = est.speed;
        summary_["wave_speed_estimate"] = {
            {"method", "affine: c^2 = sum l^2 [kn (n.d)^4 + ks (n.d)^2 (t.d)^2] / sum m"},
            {"direction", {e.wave_direction.x, e.wave_direction.y}}, {"bonds_only", est.speed},
            {"bonds_and_contacts", est.speed_with_contacts}, {"bonds", est.bonds}, {"contacts", est.contacts},
            {"disks", est.disks}, {"mass", est.mass}, {"mean_kn", est.mean_kn}, {"mean_ks", est.mean_ks},
            {"mean_length", est.mean_length}, {"coordination", est.coordination},
            {"group", e.wave_group}, {"group_disks", members}};
        write_summary();
    }

    /// The probed pair's bond, and the force at which a slow pure pull starts its crack
    /// (eq. 5 with the initial crack: 2 w S(beta0 R), w the half-width of the stress measure).
    void describe_probe_bond(const World& w) {
        const auto [pi, pj] = *s_.output.probe;
        const auto& b = w.bonds;
        for (std::size_t k = 0; k < b.size(); ++k) {
            if (!((b.i[k] == pi && b.j[k] == pj) || (b.i[k] == pj && b.j[k] == pi))) continue;
            const BondMaterial& m = w.bond_materials[b.material[k]];
            nlohmann::json j = {{"R", b.radius[k]}, {"alpha", b.alpha[k]}, {"delta", b.delta[k]},
                                {"beta0", b.beta0[k]}, {"kn0", b.kn0[k]}, {"ks0", b.ks0[k]}, {"kr0", b.kr0[k]}};
            if (m.model == BondModel::trent && b.beta0[k] > 0.0) {
                const double half = (m.stress_measure == BondStressMeasure::ligament ? b.alpha[k] - b.beta0[k] : b.alpha[k]) *
                                    b.radius[k];
                const double force = 2.0 * half * trent::griffith_strength(m, b.beta0[k] * b.radius[k]);
                j["quasi_static_peak_force"] = force;
                summary_["quasi_static_peak_force"] = force;
            }
            summary_["probe_bond"] = j;
        }
    }

    const Scenario& s_;
    const RunOptions& o_;
    nlohmann::json summary_;
    nlohmann::json stages_ = nlohmann::json::array();
    bool interrupted_ = false;
};

}  // namespace

RunResult run_scenario(const Scenario& scenario, const RunOptions& options) {
    check_output_dir(options.out_dir);
    std::optional<OutputDirLock> lock;  // held until the run's last write (src/run/output_dir.cpp)
    try {
        lock.emplace(options.out_dir);
        clear_previous_outputs(options.out_dir, scenario.output.cluster_file);
    } catch (const std::exception& e) {
        RunResult refused;
        refused.status = "failed";
        refused.error = e.what();
        refused.folder_refused = true;
        return refused;
    }
    return Run(scenario, options).execute();
}

}  // namespace dembond
