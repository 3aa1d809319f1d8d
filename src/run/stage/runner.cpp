// The stage loop of a run and its outputs.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <new>
#include <nlohmann/json.hpp>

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
#include "run/stage/health.hpp"
#include "dembond/output_dir.hpp"
#include "run/stage/run_summary.hpp"
#include "run/stage/stage_records.hpp"

namespace dembond {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

std::string format_progress(const Progress& p) {
    std::string left = p.seconds_left >= 0 ? fmt::format("{:.0f} s left", p.seconds_left) : std::string("? left");
    std::string bar;
    if (p.fraction >= 0) {
        const int filled = static_cast<int>(std::round(20 * std::clamp(p.fraction, 0.0, 1.0)));
        bar = "[" + std::string(filled, '#') + std::string(20 - filled, '.') + "] ";
    }
    return fmt::format("{}{} step {} t={:.4g} s {:.3g} steps/s {}", bar, p.stage, p.step, p.time, p.steps_per_second, left);
}

using run_detail::LabRecorder;
using run_detail::scenario_parameters;
using run_detail::StopWatch;

/// The stage loop of a run, one pass at a time (ScenarioRun; run_scenario drives it to the end).
class Run {
public:
    Run(Scenario s, RunOptions o) : s_(std::move(s)), o_(std::move(o)) {}

    /// Locks and clears the folder (or keeps it for --resume). False (result() says why): the
    /// folder is refused and nothing ran.
    bool open_folder() {
        try {
            // inside the try: a folder that fails here after the command's own check (a disk
            // that filled in between) is refused like any other, not an uncaught exception
            check_output_dir(o_.out_dir);
            lock_.emplace(o_.out_dir);  // held until the run's last write (src/run/stage/output_dir.cpp)
            // --resume: a checkpoint of another scenario or version is refused before anything is
            // touched; without one the run starts over
            Checkpoint checkpoint;
            if (!o_.resume || !read_checkpoint(o_.out_dir, scenario_fingerprint(s_), checkpoint))
                clear_previous_outputs(o_.out_dir, s_.output.cluster_file);
        } catch (const std::exception& e) {
            result_.status = "failed";
            result_.error = e.what();
            result_.folder_refused = true;
            finished_ = true;
            return false;
        }
        return true;
    }

    /// The whole run, every error caught into the result (run_scenario).
    RunResult execute() {
        try {
            if (start())
                while (!finished_) advance();
        } catch (const std::exception&) {  // already in the result and the summary
        }
        return result_;
    }

    /// The summary, the World and the first stage. False: failed (in the result and the summary).
    bool start() {
        run_clock_ = Clock::now();
        result_.status = "running";
        summary_["name"] = s_.name;
        summary_["scenario"] = std::filesystem::absolute(s_.path).string();
        summary_["parameters"] = scenario_parameters(s_);
        summary_["status"] = "running";
        try {
            write_summary();
        } catch (const std::exception& e) {  // nothing ran, and there is no summary to say so
            result_.status = "failed";
            result_.error = e.what();
            result_.wall_seconds = seconds_since(run_clock_);
            finished_ = true;
            return false;
        }
        guarded([&] { set_up(); });
        return !finished_;
    }

    bool advance() {
        bool stepped = false;
        if (!finished_) guarded([&] { stepped = pass(); });
        return stepped;
    }
    /// The run ends now, with the open stage (the script's finish).
    const RunResult& finish() {
        if (!finished_) guarded([&] {
                if (stage_) end_stage("finished");
                end_run();
            });
        return result_;
    }
    /// A checkpoint between two passes.
    void checkpoint_now() {
        if (!finished_) guarded([&] { checkpoint(); });
    }

    bool done() const { return finished_; }
    const RunResult& result() const { return result_; }
    const Scenario& scenario() const { return s_; }
    std::size_t stage_index() const { return si_; }
    Simulation& simulation() { return *sim_; }
    const SeriesSampler& sampler() const { return *sampler_; }

private:
    void write_summary() { write_file_atomically(o_.out_dir / "summary.json", json_text(summary_)); }

    /// Runs `part`; an error ends the run as failed (result and summary) and is rethrown.
    template <class Part>
    void guarded(Part&& part) {
        try {
            part();
            if (finished_) close(interrupted_ ? "interrupted" : "ok", "");
        } catch (const SetUpInterrupted& e) {  // Ctrl-C while the packing was being made
            close("interrupted", e.what());
        } catch (const ScenarioError& e) {
            result_.scenario_error = true;
            close("failed", e.what());
            throw;
        } catch (const std::bad_alloc&) {
            close("failed", out_of_memory_message());
            throw;
        } catch (const std::exception& e) {
            close("failed", e.what());
            throw;
        }
    }

    /// The run's status in its result and summary.json (a write error here is the run's
    /// failure, never an abort).
    void close(const std::string& status, const std::string& error) {
        finished_ = true;
        result_.status = status;
        result_.error = error;
        result_.wall_seconds = seconds_since(run_clock_);
        summary_["status"] = result_.status;
        summary_["error"] = result_.error;
        summary_["wall_seconds"] = result_.wall_seconds;
        summary_["stages"] = stages_;
        summary_["warnings"] = warnings_;
        result_.warnings = warnings_;
        try {
            write_summary();
        } catch (const std::exception& e) {
            result_.error = result_.status == "failed" ? result_.error + "; then " + e.what() : std::string(e.what());
            result_.status = "failed";
            summary_["status"] = result_.status;
            summary_["error"] = result_.error;
            try {
                write_summary();  // a smaller file may still fit
            } catch (const std::exception&) {
            }
        }
        lock_.reset();
    }

    /// Everything before the first stage: the World (or the checkpoint's), the outputs.
    void set_up() {
        resume_ = resume_point();  // --resume: the latest checkpoint (none: from the start)
        sim_.emplace(resume_ ? resume_.world() : build_world(s_), o_.simulation);
        World& w = sim_->world();
        if (!resume_) set_up_time_step(*sim_);
        if (s_.output.probe) describe_probe_bond(w);
        sampler_.emplace(w, s_.regions, s_.output.probe, s_.lab);
        series_file_.emplace(o_.out_dir / "series.csv", sampler_->names(), s_.output.columns, resume_.series_at);
        lab_.emplace(s_.lab, *sampler_, s_.packing.crop.flats);
        breaks_.emplace(o_.out_dir / "breaks.csv", resume_.breaks_at);
        health_.emplace(w);
        if (s_.output.snapshots) snaps_ = std::make_unique<SnapshotWriter>(o_.out_dir, parse_vtk_format(s_.output.vtk_format));
        if (resume_) {
            CheckpointReader in = resume_.checkpoint.read("outputs");
            sampler_->load(in), lab_->load(in), health_->load(in);
            if (snaps_) snaps_->load(in);
            in.finish();
        }
        simulate_start_ = Clock::now();
        last_progress_ = Clock::now();
        // [output] record_from: the stages before it prepare the sample and are not recorded
        for (std::size_t k = 0; k < s_.stages.size(); ++k)
            if (s_.stages[k].name == s_.output.record_from) first_recorded_ = k;
        si_ = resume_.stage;
        if (si_ < s_.stages.size()) begin_stage();
        else end_run();
    }

    /// A series row, then the check of its energies (the offending row stays in the file).
    void row(const std::string& stage, const std::vector<double>& values) {
        const World& w = sim_->world();
        series_file_->row(w.step, w.time, stage, values);
        health_->check_row(w, sampler_->names(), values);
        if (loading_) lab_->add(w.step, values);
    }

    /// The open stage: where it started and what ends it.
    struct OpenStage {
        const StageSpec& spec;
        StopWatch stop;
        std::vector<int> stop_columns;
        std::size_t bonds_made = 0;
        double t_start = 0.0;
        std::int64_t step_start = 0;
        bool recording = false;
        Clock::time_point wall_start = Clock::now();
    };

    void begin_stage() {
        Simulation& sim = *sim_;
        World& w = sim.world();
        const StageSpec& st = s_.stages[si_];
        const bool resuming = resume_ && si_ == resume_.stage;  // the checkpoint's stage: its start is past
        std::size_t bonds_made = resuming ? resume_.bonds_made : 0;
        if (st.bond && !resuming) bonds_made = cement(sim, si_);
        sim.set_controls(st.controls);
        if (resuming) {
            CheckpointReader in = resume_.checkpoint.read("simulation");
            sim.load_state(in);
            in.finish();
        }
        loading_ = s_.lab.test != LabSpec::Test::none && st.name == s_.lab.loading_stage;
        if (loading_ && !resuming) {
            check_platens(w);
            sampler_->start_loading(w);
            lab_->start(st, *sampler_, w);
        }
        if (si_ == first_recorded_ && si_ > 0 && !resuming) {  // the clock starts with the recording
            w.time = 0.0;
            w.step = 0;
        }
        if (si_ == first_recorded_ && !s_.experiment.wave_group.empty() && !resuming) record_wave(sim, st);
        stage_.emplace(OpenStage{st, StopWatch(st.end, *sampler_, s_.path.string(), st), {}, bonds_made,
                                 resuming ? resume_.t_start : w.time, resuming ? resume_.step_start : w.step,
                                 si_ >= first_recorded_});
        stage_->stop_columns = stage_->stop.columns();
        if (resuming) {
            CheckpointReader in = resume_.checkpoint.read("stop");
            stage_->stop.load(in);
            in.finish();
        } else if (stage_->stop.needs_samples()) {
            stage_->stop.start(sampler_->sample(sim, stage_->stop_columns));
        }
        if (si_ == first_recorded_ && !resuming) {
            row(st.name, sampler_->sample(sim));
            if (snaps_) snaps_->write(w);
        }
        // cheap enough to test a measured end every step on small samples
        check_every_ = w.disks.size() > 20000 ? 10 : 1;
    }

    /// The latest checkpoint (include/dembond/checkpoint.hpp): the state between two steps.
    void checkpoint() {
        const OpenStage& o = *stage_;
        series_file_->csv().sync();
        breaks_->csv().sync();
        Checkpoint c;
        CheckpointWriter& run = c.section("run");
        run.put(static_cast<std::uint64_t>(si_)), run.put(o.t_start), run.put(o.step_start);
        run.put(static_cast<std::uint64_t>(o.bonds_made)), run.put(series_file_->csv().offset());
        run.put(breaks_->csv().offset()), run.put(summary_.dump()), run.put(stages_.dump()), run.put(warnings_);
        sim_->save_state(c.section("simulation"));
        CheckpointWriter& out = c.section("outputs");
        sampler_->save(out), lab_->save(out), health_->save(out);
        if (snaps_) snaps_->save(out);
        o.stop.save(c.section("stop"));
        write_checkpoint(o_.out_dir, c, resume_.fingerprint ? resume_.fingerprint : scenario_fingerprint(s_));
    }

    /// One pass of the stage loop: the open stage ends if its end is reached (and the next
    /// begins, so that what a script changes next applies to it); else one step and its
    /// outputs (true).
    bool pass() {
        Simulation& sim = *sim_;
        World& w = sim.world();
        OpenStage& o = *stage_;
        const StageSpec& st = o.spec;
        const std::int64_t checkpoint_every = s_.output.checkpoint_every;
        const double elapsed = w.time - o.t_start;
        const std::int64_t steps = w.step - o.step_start;
        std::string reason;
        if (st.end.duration && elapsed >= *st.end.duration * (1.0 - 1e-12))
            reason = "duration";
        else if (st.end.steps && steps >= *st.end.steps)
            reason = "steps";
        else if (o.stop.needs_samples() && steps > 0 && steps % check_every_ == 0)
            reason = o.stop.check(sampler_->sample(sim, o.stop_columns));
        if (reason.empty() && stop_requested()) {
            interrupted_ = true;
            reason = "interrupted";
            if (checkpoint_every > 0) checkpoint();  // --resume continues from here
        }
        if (!reason.empty()) {
            end_stage(reason);
            if (interrupted_ || ++si_ >= s_.stages.size()) end_run();
            else begin_stage();
            return false;
        }
        sim.step();
        health_->check_step(w);
        if (snaps_) snaps_->follow(w);
        if (!w.breaks.empty()) {
            breaks_->write(w.breaks);
            if (loading_) lab_->add_breaks(w.breaks);
            w.breaks.clear();
        }
        if (o.recording && w.step % s_.output.series_every == 0) row(st.name, sampler_->sample(sim));
        if (o.recording && snaps_ && s_.output.snapshot_every > 0 && w.step % s_.output.snapshot_every == 0) snaps_->write(w);
        if (checkpoint_every > 0 && w.step % checkpoint_every == 0) checkpoint();
        if (o_.on_progress && seconds_since(last_progress_) > 0.2) {
            last_progress_ = Clock::now();
            Progress p;
            p.stage = st.name;
            p.step = w.step;
            p.time = w.time;
            const double wall = seconds_since(o.wall_start);
            p.steps_per_second = (w.step - o.step_start) / std::max(wall, 1e-9);
            if (st.end.duration) p.fraction = (w.time - o.t_start) / *st.end.duration;
            if (st.end.steps) p.fraction = std::max(p.fraction, double(w.step - o.step_start) / *st.end.steps);
            if (p.fraction > 0) p.seconds_left = wall * (1.0 - p.fraction) / p.fraction;
            o_.on_progress(p);
        }
        return true;
    }

    void end_stage(const std::string& reason) {
        Simulation& sim = *sim_;
        World& w = sim.world();
        const OpenStage& o = *stage_;
        const StageSpec& st = o.spec;
        // the state at the stage's end, unless the step's row is already written (an
        // interruption included: a second row for the same step would break "one row per
        // output step")
        if (o.recording && w.step % s_.output.series_every != 0) row(st.name, sampler_->sample(sim));
        if (o.recording && snaps_ && (s_.output.snapshot_every == 0 || w.step % s_.output.snapshot_every != 0)) snaps_->write(w);
        if (st.name == s_.output.cluster_report && reason != "interrupted") write_cluster_report(w);
        nlohmann::json stage = {{"name", st.name}, {"steps", w.step - o.step_start}, {"time", w.time - o.t_start},
                                {"end_reason", reason}, {"ke", kinetic_energy(w)}};
        if (st.bond) stage["bonds_made"] = o.bonds_made, stage["dt"] = w.dt;  // the step re-taken after cementing
        report_servos(sim, st, stage);
        stages_.push_back(stage);
        summary_["stages"] = stages_;
        write_summary();
        stage_.reset();
    }

    /// After the last stage: the final values, final_packing.csv, the lab's properties.
    void end_run() {
        Simulation& sim = *sim_;
        const World& w = sim.world();
        const std::vector<double> last = sampler_->sample(sim);
        nlohmann::json final;
        for (std::size_t k = 0; k < sampler_->names().size(); ++k)
            final[sampler_->names()[k]] = std::isfinite(last[k]) ? nlohmann::json(last[k]) : nlohmann::json(nullptr);
        summary_["final"] = final;
        summary_["steps"] = w.step;
        summary_["simulated_time"] = w.time;
        summary_["neighbor_rebuilds"] = sim.neighbor_rebuilds();
        write_final_packing(w);
        if (s_.lab.test != LabSpec::Test::none && !interrupted_) {
            nlohmann::json props;
            try {
                props = lab_->properties();
            } catch (const std::exception& e) {  // e.g. no peak: the run stands, its properties do not
                props = {{"error", e.what()}};
                warnings_.push_back(fmt::format("properties.json: {}", e.what()));
            }
            write_file_atomically(o_.out_dir / "properties.json", json_text(props));
            summary_["properties"] = props;
        }
        summary_["run_seconds"] = seconds_since(simulate_start_);
        si_ = s_.stages.size();
        finished_ = true;
    }

    /// ucs, brazilian: each platen must bear on the specimen when loading starts (a platen far
    /// from it would load nothing until it arrives, and the strains would count from a gap).
    void check_platens(const World& w) const {
        if ((s_.lab.test != LabSpec::Test::ucs && s_.lab.test != LabSpec::Test::brazilian) || s_.lab.grips || w.disks.size() == 0)
            return;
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
        Random rng = cementing_random(s_, stage_index);
        const std::size_t made = bond_close_pairs(sim.world(), rule, rng);
        // Cement stiffer than the contacts lowers the stable step: it is taken again here (or
        // a user's time.dt above it is refused, naming this stage), else the first cemented
        // step would diverge.
        World& w = sim.world();
        const double stable = sim.stable_time_step(s_.dt_safety);
        w.dt = choose_time_step(s_, stable, &s_.stages[stage_index]);
        sim.refresh_forces();
        return made;
    }

    /// The stage's servo loops in its summary, and a warning when a cap bound after the target
    /// was reached in more than kCappedWarning of the stage's steps: a servo at its cap does not
    /// hold its target, and the rows written meanwhile show it. Below that share (a few steps
    /// after a collapse of bonds) the counts in summary.json say it without a warning.
    static constexpr double kCappedWarning = 0.005;
    void report_servos(const Simulation& sim, const StageSpec& st, nlohmann::json& stage) {
        nlohmann::json loops = nlohmann::json::array();
        for (const ServoReport& r : sim.servo_reports()) {
            loops.push_back({{"loop", r.loop}, {"steps", r.steps}, {"capped_steps", r.capped_steps},
                             {"capped_after_settle", r.capped_after_settle}});
            if (double(r.capped_after_settle) <= kCappedWarning * double(std::max<std::int64_t>(r.steps, 1))) continue;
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

    /// [experiment] wave_group: the boundary velocity (or force) and the affine estimate of the wave speed
    /// (include/dembond/wave_speed.hpp) of the sample as it is when recording starts.
    void record_wave(const Simulation& sim, const StageSpec& st) {
        const World& w = sim.world();
        const ExperimentSpec& e = s_.experiment;
        for (std::size_t p = 0; p < st.prescribed_groups.size(); ++p)
            if (st.prescribed_groups[p] == e.wave_group)
                summary_["boundary_velocity"] = {st.controls.prescribed[p].velocity.x, st.controls.prescribed[p].velocity.y};
        for (std::size_t p = 0; p < st.force_groups.size(); ++p)
            if (st.force_groups[p] == e.wave_group)
                summary_["boundary_force"] = {st.controls.forces[p].force.x, st.controls.forces[p].force.y};
        const int g = w.group_index(e.wave_group);
        std::size_t members = 0;
        double group_mass = 0.0;  // the kinetic energy a velocity step gives by fiat is 1/2 group_mass v^2
        for (std::size_t k = 0; k < w.disks.size(); ++k)
            if (g >= 0 && (w.disks.groups[k] >> g) & 1u) {
                ++members;
                group_mass += w.disks.mass(k);
            }
        const WaveSpeedEstimate est = affine_wave_speed(w, e.wave_direction);
        summary_["expected_wave_speed"] = est.speed;
        summary_["wave_speed_estimate"] = {
            {"method", "affine: c^2 = sum l^2 [kn (n.d)^4 + ks (n.d)^2 (t.d)^2] / sum m"},
            {"direction", {e.wave_direction.x, e.wave_direction.y}}, {"bonds_only", est.speed},
            {"bonds_and_contacts", est.speed_with_contacts}, {"bonds", est.bonds}, {"contacts", est.contacts},
            {"disks", est.disks}, {"mass", est.mass}, {"mean_kn", est.mean_kn}, {"mean_ks", est.mean_ks},
            {"mean_length", est.mean_length}, {"coordination", est.coordination},
            {"group", e.wave_group}, {"group_disks", members}, {"group_mass", group_mass}};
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
            visit_bond_law(
                m,
                [&](const TrentCement& cement) {
                    if (!(b.beta0[k] > 0.0)) return;
                    const double half =
                        (cement.stress_measure == BondStressMeasure::ligament ? b.alpha[k] - b.beta0[k] : b.alpha[k]) *
                        b.radius[k];
                    const double force = 2.0 * half * trent::griffith_strength(cement, b.beta0[k] * b.radius[k]);
                    j["quasi_static_peak_force"] = force;
                    summary_["quasi_static_peak_force"] = force;
                },
                [](const LinearBondSprings&) {});
            summary_["probe_bond"] = j;
        }
    }

    const Scenario s_;
    const RunOptions o_;
    std::optional<OutputDirLock> lock_;
    RunResult result_;
    bool finished_ = false;
    Clock::time_point run_clock_, simulate_start_, last_progress_;
    nlohmann::json summary_;
    nlohmann::json stages_ = nlohmann::json::array();
    std::vector<std::string> warnings_;
    bool interrupted_ = false;
    ResumePoint resume_;
    std::optional<Simulation> sim_;
    std::optional<SeriesSampler> sampler_;
    std::optional<SeriesWriter> series_file_;
    std::optional<LabRecorder> lab_;
    bool loading_ = false;  ///< in the lab's loading stage: its rows make the curves of properties.json
    std::optional<BreaksWriter> breaks_;
    std::optional<HealthMonitor> health_;
    std::unique_ptr<SnapshotWriter> snaps_;
    std::size_t first_recorded_ = 0;
    std::size_t si_ = 0;                  ///< the present stage
    std::optional<OpenStage> stage_;      ///< begun and not yet ended: open while the run is not finished
    std::int64_t check_every_ = 1;
};

RunResult run_scenario(const Scenario& scenario, const RunOptions& options) {
    Run run(scenario, options);
    if (!run.open_folder()) return run.result();
    return run.execute();
}

ScenarioRun::ScenarioRun(Scenario scenario, RunOptions options)
    : run_(std::make_unique<Run>(std::move(scenario), std::move(options))) {
    if (!run_->open_folder()) throw std::runtime_error(run_->result().error);
    if (!run_->start() && run_->result().status == "failed") throw std::runtime_error(run_->result().error);
}
ScenarioRun::~ScenarioRun() {
    try {
        run_->finish();
    } catch (const std::exception&) {  // recorded in summary.json; a destructor does not throw
    }
}
bool ScenarioRun::advance() { return run_->advance(); }
std::int64_t ScenarioRun::step(std::int64_t n) {
    std::int64_t taken = 0;
    while (taken < n && !run_->done())
        if (run_->advance()) ++taken;
    return taken;
}
void ScenarioRun::run_stage() {
    const std::size_t stage = run_->stage_index();
    while (!run_->done() && run_->stage_index() == stage) run_->advance();
}
const RunResult& ScenarioRun::finish() { return run_->finish(); }
bool ScenarioRun::done() const { return run_->done(); }
const RunResult& ScenarioRun::result() const { return run_->result(); }
const Scenario& ScenarioRun::scenario() const { return run_->scenario(); }
std::size_t ScenarioRun::stage_index() const { return run_->stage_index(); }
Simulation& ScenarioRun::simulation() { return run_->simulation(); }
const SeriesSampler& ScenarioRun::sampler() const { return run_->sampler(); }
void ScenarioRun::checkpoint() { run_->checkpoint_now(); }

}  // namespace dembond
