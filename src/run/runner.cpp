// The stage loop of a run and its outputs.
#include <fmt/format.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "dembond/checkpoint.hpp"
#include "dembond/generate.hpp"
#include "dembond/lab.hpp"
#include "dembond/output.hpp"
#include "dembond/run.hpp"
#include "dembond/series.hpp"
#include "dembond/simulation.hpp"
#include "dembond/trent_bond.hpp"
#include "dembond/wave_speed.hpp"
#include "output/json_text.hpp"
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

double choose_time_step(const Scenario& s, double stable) {
    if (!(s.dt > 0.0)) return stable;
    if (s.dt > stable && !s.dt_force)  // named where time.dt is set (the scenario, or a file it extends)
        throw ScenarioError(s.dt_file.empty() ? s.path.string() : s.dt_file, s.dt_line, "time.dt",
                            fmt::format("{:g} s is above the stable time step {:g} s (safety {:g} times "
                                        "sqrt(m/k) of the stiffest spring); lower it or set time.force = true",
                                        s.dt, stable, s.dt_safety));
    return s.dt;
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

/// A stage's stop conditions (StageEnd::conditions) over the sampled columns: the values
/// at the stage's start (for relative crossings) and each crossing's peak so far.
class StopWatch {
public:
    StopWatch(const StageEnd& end, const SeriesSampler& sampler, const std::string& file, const StageSpec& st)
        : end_(end) {
        for (const StopCondition& c : end.conditions) {
            std::vector<int> cols;
            for (const Crossing& x : c.all) {
                cols.push_back(sampler.index(x.quantity));
                if (cols.back() < 0)
                    throw ScenarioError(file, st.line, fmt::format("stage.{}.until.quantity", st.name),
                                        fmt::format("no measured quantity \"{}\" (see docs/output-format.md)", x.quantity));
            }
            columns_.push_back(cols);
            peaks_.emplace_back(c.all.size(), -INFINITY);
        }
    }
    bool needs_samples() const { return !end_.conditions.empty(); }
    /// The columns the conditions read (SeriesSampler::sample's `only`).
    std::vector<int> columns() const {
        std::vector<int> all;
        for (const auto& c : columns_) all.insert(all.end(), c.begin(), c.end());
        return all;
    }
    void start(std::vector<double> values) { start_ = std::move(values); }
    void save(CheckpointWriter& out) const { out.put(start_), out.put(peaks_); }
    void load(CheckpointReader& in) { in.get(start_), in.get(peaks_); }

    /// The reason the stage ends now ("p above 1e+05 and ev above 0.01"), or empty.
    std::string check(const std::vector<double>& now) {
        for (std::size_t c = 0; c < end_.conditions.size(); ++c) {
            const std::vector<Crossing>& all = end_.conditions[c].all;
            bool holds = true;
            std::string reason;
            for (std::size_t k = 0; k < all.size(); ++k) {  // every peak is kept up to date
                const Crossing& x = all[k];
                const int col = columns_[c][k];
                const double v = now[col] - (x.relative ? start_[col] : 0.0);
                double& peak = peaks_[c][k];
                peak = std::max(peak, v);
                bool met = false;
                std::string what;
                switch (x.test) {
                    case Crossing::Test::above: met = v >= x.value; what = " above " + format_number(x.value); break;
                    case Crossing::Test::below: met = v <= x.value; what = " below " + format_number(x.value); break;
                    case Crossing::Test::below_fraction_of_peak:
                        met = peak > 0.0 && peak > x.min_peak && v <= x.value * peak;
                        what = fmt::format(" below {} of its peak {}", format_number(x.value), format_number(peak));
                        break;
                }
                holds = holds && met;
                reason += (k ? " and " : "") + x.quantity + (x.relative ? " (change in stage)" : "") + what;
            }
            if (holds) return reason;
        }
        return {};
    }

private:
    const StageEnd& end_;
    std::vector<std::vector<int>> columns_;
    std::vector<std::vector<double>> peaks_;
    std::vector<double> start_;
};

/// The laboratory test's curves over its loading stage, and their properties
/// (include/dembond/lab.hpp): what properties.json holds.
class LabRecorder {
public:
    LabRecorder(const LabSpec& lab, const SeriesSampler& sampler) : lab_(lab) {
        if (lab.test == LabSpec::Test::none) return;
        const bool brazilian = lab.test == LabSpec::Test::brazilian;
        for (const char* name : brazilian ? std::vector<const char*>{"platen_force", "platen_displacement"}
                                          : std::vector<const char*>{"axial_strain", "lateral_strain", "axial_stress",
                                                                     "lateral_stress", "deviator"})
            columns_.push_back(sampler.index(name));
    }
    void start(const StageSpec& loading, const SeriesSampler& sampler, const World& w) {
        // the specimen as loading begins: how dense and how cemented it is
        double solid = 0.0;
        for (double r : w.disks.radius) solid += std::numbers::pi * r * r;
        sample_ = {{"disks", w.disks.size()}, {"bonds", w.bonds.size()},
                   {"bonds_per_disk", w.disks.size() ? 2.0 * double(w.bonds.size()) / double(w.disks.size()) : 0.0},
                   {"solid_fraction", solid / specimen_area(sampler, w)}};
        // biaxial: the confining stress is the target of the loading stage's lateral servo
        const StrainControl& xx = loading.controls.cell.xx;
        if (xx.mode == StrainControl::Mode::stress) confining_ = -xx.stress;
        diameter_ = sampler.loading_width();
        started_ = true;
    }
    /// The specimen's area: the cell (biaxial), the platens' separation times the width (ucs),
    /// the disk of the measured diameter (brazilian, flats neglected).
    double specimen_area(const SeriesSampler& sampler, const World& w) const {
        switch (lab_.test) {
            case LabSpec::Test::ucs: return sampler.loading_width() * sampler.loading_separation();
            case LabSpec::Test::brazilian: return 0.25 * std::numbers::pi * sampler.loading_width() * sampler.loading_width();
            default: return measurement_volume(w);
        }
    }

    void save(CheckpointWriter& out) const {
        out.put(rows_), out.put(confining_), out.put(diameter_), out.put(started_), out.put(sample_.dump());
    }
    void load(CheckpointReader& in) {
        in.get(rows_), in.get(confining_), in.get(diameter_), in.get(started_);
        sample_ = nlohmann::json::parse(in.get<std::string>());
    }
    void add(const std::vector<double>& values) {
        rows_.emplace_back();
        for (int c : columns_) rows_.back().push_back(values[c]);
    }

    nlohmann::json properties() const {
        const char* names[] = {"", "biaxial", "ucs", "brazilian"};
        nlohmann::json j = {{"test", names[static_cast<int>(lab_.test)]}, {"loading_stage", lab_.loading_stage},
                            {"rows", rows_.size()}, {"specimen_at_loading", sample_}};
        if (!started_) throw std::runtime_error(fmt::format("lab: the loading stage \"{}\" did not run", lab_.loading_stage));
        auto column = [&](std::size_t c) {
            std::vector<double> v;
            for (const auto& r : rows_) v.push_back(r[c]);
            return v;
        };
        if (lab_.test == LabSpec::Test::brazilian) {
            const lab::BrazilianProperties p = lab::brazilian_properties(column(0), column(1), diameter_);
            j.update({{"tensile_strength", p.tensile_strength}, {"peak_force", p.peak_force}, {"diameter", p.diameter},
                      {"platen_displacement_at_peak", p.displacement_at_peak}});
            return j;
        }
        const lab::SpecimenCurve curve{column(0), column(1), column(2), column(3), column(4)};
        const lab::CompressionProperties p = lab::compression_properties(curve, confining_);
        j.update({{"E50", p.E50}, {"nu", p.nu}, {"axial_strain_at_peak", p.axial_strain_at_peak}});
        if (lab_.test == LabSpec::Test::ucs) {
            j["ucs"] = p.peak_deviator;
            j["residual_stress"] = p.residual_deviator;
        } else {
            j.update({{"confining_stress", confining_}, {"mean_confining_stress", p.mean_lateral_stress},
                      {"confining_stress_error", p.lateral_stress_error}, {"peak_deviator", p.peak_deviator},
                      {"residual_deviator", p.residual_deviator}, {"dilatancy_angle_deg", p.dilatancy_angle_deg}});
        }
        return j;
    }

private:
    const LabSpec& lab_;
    std::vector<int> columns_;
    std::vector<std::vector<double>> rows_;
    double confining_ = 0.0, diameter_ = 0.0;
    bool started_ = false;
    nlohmann::json sample_;
};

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
        } catch (const SetUpInterrupted& e) {  // Ctrl-C while the packing was being made
            result.status = "interrupted";
            result.error = e.what();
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
        summary_["warnings"] = warnings_;
        result.warnings = warnings_;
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
    void write_summary() { write_file_atomically(o_.out_dir / "summary.json", json_text(summary_)); }

    void simulate() {
        const ResumePoint resume = resume_point();  // --resume: the latest checkpoint (none: from the start)
        Simulation sim(resume ? resume.world() : build_world(s_), o_.simulation);
        World& w = sim.world();
        if (!resume) set_up_time_step(sim);
        if (s_.output.probe) describe_probe_bond(w);
        SeriesSampler sampler(w, s_.regions, s_.output.probe, s_.lab);
        SeriesWriter series_file(o_.out_dir / "series.csv", sampler.names(), s_.output.columns, resume.series_at);
        LabRecorder lab(s_.lab, sampler);
        bool loading = false;  // in the lab's loading stage: its rows make the curves of properties.json
        BreaksWriter breaks(o_.out_dir / "breaks.csv", resume.breaks_at);
        HealthMonitor health(w);
        // a series row, then the check of its energies (the offending row stays in the file)
        auto row = [&](const std::string& stage, const std::vector<double>& values) {
            series_file.row(w.step, w.time, stage, values);
            health.check_row(w, sampler.names(), values);
            if (loading) lab.add(values);
        };
        std::unique_ptr<SnapshotWriter> snaps;
        if (s_.output.snapshots) snaps = std::make_unique<SnapshotWriter>(o_.out_dir, parse_vtk_format(s_.output.vtk_format));
        if (resume) {
            CheckpointReader in = resume.checkpoint.read("outputs");
            sampler.load(in), lab.load(in), health.load(in);
            if (snaps) snaps->load(in);
            in.finish();
        }
        const auto run_start = Clock::now();
        auto last_progress = Clock::now();
        std::vector<double> last;
        // [output] record_from: the stages before it prepare the sample and are not recorded
        std::size_t first_recorded = 0;
        for (std::size_t k = 0; k < s_.stages.size(); ++k)
            if (s_.stages[k].name == s_.output.record_from) first_recorded = k;

        for (std::size_t si = resume.stage; si < s_.stages.size() && !interrupted_; ++si) {
            const StageSpec& st = s_.stages[si];
            const bool resuming = resume && si == resume.stage;  // the checkpoint's stage: its start is past
            std::size_t bonds_made = resuming ? resume.bonds_made : 0;
            if (st.bond && !resuming) bonds_made = cement(sim, si);
            sim.set_controls(st.controls);
            if (resuming) {
                CheckpointReader in = resume.checkpoint.read("simulation");
                sim.load_state(in);
                in.finish();
            }
            loading = s_.lab.test != LabSpec::Test::none && st.name == s_.lab.loading_stage;
            if (loading && !resuming) {
                check_platens(w);
                sampler.start_loading(w);
                lab.start(st, sampler, w);
            }
            const bool recording = si >= first_recorded;
            if (si == first_recorded && si > 0 && !resuming) {  // the clock starts with the recording
                w.time = 0.0;
                w.step = 0;
            }
            if (si == first_recorded && !s_.experiment.wave_group.empty() && !resuming) record_wave(sim, st);
            const double t_start = resuming ? resume.t_start : w.time;
            const std::int64_t step_start = resuming ? resume.step_start : w.step;
            StopWatch stop(st.end, sampler, s_.path.string(), st);
            const std::vector<int> stop_columns = stop.columns();
            if (resuming) {
                CheckpointReader in = resume.checkpoint.read("stop");
                stop.load(in);
                in.finish();
            } else if (stop.needs_samples()) {
                stop.start(sampler.sample(sim, stop_columns));
            }
            if (si == first_recorded && !resuming) {
                row(st.name, sampler.sample(sim));
                if (snaps) snaps->write(w);
            }
            // the latest checkpoint (include/dembond/checkpoint.hpp): the state between two steps
            auto checkpoint = [&] {
                series_file.csv().sync();
                breaks.csv().sync();
                Checkpoint c;
                CheckpointWriter& run = c.section("run");
                run.put(static_cast<std::uint64_t>(si)), run.put(t_start), run.put(step_start);
                run.put(static_cast<std::uint64_t>(bonds_made)), run.put(series_file.csv().offset());
                run.put(breaks.csv().offset()), run.put(summary_.dump()), run.put(stages_.dump()), run.put(warnings_);
                sim.save_state(c.section("simulation"));
                CheckpointWriter& out = c.section("outputs");
                sampler.save(out), lab.save(out), health.save(out);
                if (snaps) snaps->save(out);
                stop.save(c.section("stop"));
                write_checkpoint(o_.out_dir, c, resume.fingerprint);
            };
            const std::int64_t checkpoint_every = s_.output.checkpoint_every;
            std::string reason;
            const auto stage_wall = Clock::now();
            // cheap enough to test a measured end every step on small samples
            const std::int64_t check_every = w.disks.size() > 20000 ? 10 : 1;
            while (true) {
                const double elapsed = w.time - t_start;
                const std::int64_t steps = w.step - step_start;
                if (st.end.duration && elapsed >= *st.end.duration * (1.0 - 1e-12)) { reason = "duration"; break; }
                if (st.end.steps && steps >= *st.end.steps) { reason = "steps"; break; }
                if (stop.needs_samples() && steps > 0 && steps % check_every == 0) {
                    reason = stop.check(sampler.sample(sim, stop_columns));
                    if (!reason.empty()) break;
                }
                if (stop_requested()) {
                    interrupted_ = true;
                    reason = "interrupted";
                    if (checkpoint_every > 0) checkpoint();  // --resume continues from here
                    break;
                }
                sim.step();
                health.check_step(w);
                if (snaps) snaps->follow(w);
                if (!w.breaks.empty()) {
                    breaks.write(w.breaks);
                    w.breaks.clear();
                }
                if (recording && w.step % s_.output.series_every == 0) row(st.name, sampler.sample(sim));
                if (recording && snaps && s_.output.snapshot_every > 0 && w.step % s_.output.snapshot_every == 0) snaps->write(w);
                if (checkpoint_every > 0 && w.step % checkpoint_every == 0) checkpoint();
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
                row(st.name, last = sampler.sample(sim));
            if (recording && snaps && (s_.output.snapshot_every == 0 || w.step % s_.output.snapshot_every != 0)) snaps->write(w);
            if (st.name == s_.output.cluster_report && reason != "interrupted") write_cluster_report(w);
            nlohmann::json stage = {{"name", st.name}, {"steps", w.step - step_start}, {"time", w.time - t_start},
                                    {"end_reason", reason}, {"ke", kinetic_energy(w)}};
            if (st.bond) stage["bonds_made"] = bonds_made;
            report_servos(sim, st, stage);
            stages_.push_back(stage);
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
        write_final_packing(w);
        if (s_.lab.test != LabSpec::Test::none && !interrupted_) {
            nlohmann::json props;
            try {
                props = lab.properties();
            } catch (const std::exception& e) {  // e.g. no peak: the run stands, its properties do not
                props = {{"error", e.what()}};
                warnings_.push_back(fmt::format("properties.json: {}", e.what()));
            }
            write_file_atomically(o_.out_dir / "properties.json", json_text(props));
            summary_["properties"] = props;
        }
        summary_["run_seconds"] = seconds_since(run_start);
    }

    /// ucs, brazilian: each platen must bear on the specimen when loading starts (a platen far
    /// from it would load nothing until it arrives, and the strains would count from a gap).
    void check_platens(const World& w) const {
        if ((s_.lab.test != LabSpec::Test::ucs && s_.lab.test != LabSpec::Test::brazilian) || w.disks.size() == 0) return;
        for (const std::string* name : {&s_.lab.top, &s_.lab.bottom}) {
            for (const Wall& wall : w.walls) {
                if (wall.name != *name) continue;
                const double gap = wall_gap(w.disks, wall);
                const double rmax = *std::max_element(w.disks.radius.begin(), w.disks.radius.end());
                if (gap > 0.5 * rmax)
                    throw ScenarioError(s_.path.string(), s_.lab.line, name == &s_.lab.top ? "lab.top" : "lab.bottom",
                                        fmt::format("the platen \"{}\" touches no disk when loading starts: the nearest "
                                                    "disk is {:g} m away; move its point or give the [[wall]] snap = true",
                                                    *name, gap));
            }
        }
    }

    void set_up_time_step(Simulation& sim) {
        World& w = sim.world();
        const double stable = sim.stable_time_step(s_.dt_safety);
        w.dt = choose_time_step(s_, stable);
        summary_["dt"] = w.dt;
        summary_["stable_dt"] = stable;
        summary_["disks"] = w.disks.size();
        summary_["bonds_initial"] = w.bonds.size();
        summary_["regions"] = nlohmann::json::array();
        for (const Region& r : s_.regions)
            summary_["regions"].push_back({{"name", r.name}, {"xmin", r.xmin}, {"xmax", r.xmax}, {"ymin", r.ymin}, {"ymax", r.ymax}});
        write_summary();
    }

    /// Where the run starts: at the beginning, or (--resume) at the latest checkpoint, whose
    /// summary, stage list and warnings it takes over.
    struct ResumePoint {
        bool from_checkpoint = false;
        Checkpoint checkpoint;
        std::uint64_t fingerprint = 0;
        std::size_t stage = 0, bonds_made = 0;
        double t_start = 0.0;
        std::int64_t step_start = 0, series_at = -1, breaks_at = -1;  ///< -1: new files
        explicit operator bool() const { return from_checkpoint; }
        World world() const {
            World w;
            CheckpointReader in = checkpoint.read("simulation");
            load_world(in, w);
            return w;
        }
    };
    ResumePoint resume_point() {
        ResumePoint r;
        if (s_.output.checkpoint_every == 0 && !o_.resume) return r;
        r.fingerprint = scenario_fingerprint(s_);
        if (!o_.resume || !read_checkpoint(o_.out_dir, r.fingerprint, r.checkpoint)) return r;
        CheckpointReader in = r.checkpoint.read("run");
        std::uint64_t stage = 0, made = 0;
        in.get(stage), in.get(r.t_start), in.get(r.step_start), in.get(made), in.get(r.series_at), in.get(r.breaks_at);
        summary_ = nlohmann::json::parse(in.get<std::string>());
        stages_ = nlohmann::json::parse(in.get<std::string>());
        in.get(warnings_);
        in.finish();
        if (stage >= s_.stages.size()) throw CheckpointError("the checkpoint's stage is past the scenario's last");
        r.stage = static_cast<std::size_t>(stage);
        r.bonds_made = static_cast<std::size_t>(made);
        r.from_checkpoint = true;
        return r;
    }

    /// final_packing.csv: the disks at the end of the run as a packing file (x, y, r), so
    /// that a prepared sample can be loaded again, or cut into a specimen (docs/lab.md).
    void write_final_packing(const World& w) {
        const auto& d = w.disks;
        std::string text = fmt::format("# final state of {} at step {}, t = {} s\n", s_.name, w.step, format_number(w.time));
        if (w.cell.any_periodic()) {
            const Mat2 h = w.cell.h();
            text += fmt::format("# periodic cell [{}, {}] (cell = [Lx, Ly] in [packing] to load it periodic{})\n",
                                format_number(h.xx), format_number(h.yy),
                                h.xy != 0.0 || h.yx != 0.0 ? "; the cell is sheared: only its diagonal is given" : "");
        }
        text += "x,y,r\n";
        for (std::size_t k = 0; k < d.size(); ++k)
            text += format_number(d.position[k].x) + "," + format_number(d.position[k].y) + "," + format_number(d.radius[k]) + "\n";
        write_file_atomically(o_.out_dir / "final_packing.csv", text);
    }

    /// [[stage]] bond = true: the [bonding] rule applied to the sample as it is now; the new
    /// bonds start unstressed (their rest length is the present distance).
    std::size_t cement(Simulation& sim, std::size_t stage_index) {
        BondingSpec rule = s_.bonding;
        rule.enabled = true;
        // a stream of its own per stage, so that cementing later does not change earlier draws
        Random rng(s_.seed ^ (0xCE3E47ull * (stage_index + 1)));
        const std::size_t made = bond_close_pairs(sim.world(), rule, rng);
        sim.refresh_forces();
        return made;
    }

    /// The stage's servo loops in its summary, and a warning when a cap bound: a servo at
    /// its cap does not hold its target, and the rows written meanwhile show it.
    void report_servos(const Simulation& sim, const StageSpec& st, nlohmann::json& stage) {
        nlohmann::json loops = nlohmann::json::array();
        for (const ServoReport& r : sim.servo_reports()) {
            loops.push_back({{"loop", r.loop}, {"steps", r.steps}, {"capped_steps", r.capped_steps},
                             {"capped_after_settle", r.capped_after_settle}});
            if (r.capped_after_settle == 0) continue;
            const std::string cap = r.loop.rfind("wall.", 0) == 0 ? "max_speed" : "max_rate";
            warnings_.push_back(fmt::format("stage {}: the {} servo sat at its cap ({}) in {} of {} steps ({:.1f} %) after "
                                            "reaching its target; the controlled stress lagged meanwhile: raise {} or "
                                            "slow the loading",
                                            st.name, r.loop, cap, r.capped_after_settle, r.steps,
                                            100.0 * double(r.capped_after_settle) / double(std::max<std::int64_t>(r.steps, 1)), cap));
        }
        if (!loops.empty()) stage["servo"] = loops;
        summary_["warnings"] = warnings_;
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
    std::vector<std::string> warnings_;
    bool interrupted_ = false;
};

}  // namespace

RunResult run_scenario(const Scenario& scenario, const RunOptions& options) {
    check_output_dir(options.out_dir);
    std::optional<OutputDirLock> lock;  // held until the run's last write (src/run/output_dir.cpp)
    try {
        lock.emplace(options.out_dir);
        // --resume: a checkpoint of another scenario or version is refused before anything is
        // touched; without one the run starts over
        Checkpoint checkpoint;
        if (!options.resume || !read_checkpoint(options.out_dir, scenario_fingerprint(scenario), checkpoint))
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
