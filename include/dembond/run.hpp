// Running a scenario through its stages, writing the outputs of docs/output-format.md.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dembond/generate.hpp"
#include "dembond/scenario.hpp"
#include "dembond/simulation.hpp"
#include "dembond/stop.hpp"

namespace dembond {

struct Progress {
    std::string stage;
    std::int64_t step = 0;
    double time = 0.0;
    double steps_per_second = 0.0;
    double fraction = -1.0;  ///< of the stage, -1 when the end is a measured quantity
    double seconds_left = -1.0;
};

struct RunOptions {
    std::filesystem::path out_dir;
    /// The engine's options (threads, the reference path, SIMD). The caller applies the
    /// environment's test hooks (SimulationOptions::from_environment) if it wants them.
    SimulationOptions simulation;
    /// Continue from the folder's checkpoint (include/dembond/checkpoint.hpp) instead of
    /// clearing it; without a checkpoint the run starts from the beginning.
    bool resume = false;
    /// Called about five times a second while running.
    std::function<void(const Progress&)> on_progress;
};

struct RunResult {
    std::string status = "ok";  ///< ok, failed or interrupted
    std::string error;
    std::vector<std::string> warnings;  ///< e.g. a servo that sat at its cap (also in summary.json)
    bool scenario_error = false;  ///< the failure is the scenario's (a ScenarioError): `dembond run` exits 2
    bool folder_refused = false;  ///< the output folder is in use (locked) or cannot be cleared: nothing ran, exit 2
    bool not_started = false;     ///< a batch's case whose turn came after a stop was requested: its folder is untouched
    double wall_seconds = 0.0;
};

/// The time step of a run: time.dt if given (refused above `stable`, the stable step times
/// time.safety, unless time.force), else `stable`. Throws ScenarioError. `dembond check` and
/// a run make the same choice with the same message.
/// `after_stage`: the stable step is re-taken after that `[[stage]] bond = true` made its
/// bonds, and the refusal names the stage.
double choose_time_step(const Scenario& scenario, double stable, const StageSpec* after_stage = nullptr);

/// The random stream with which `[[stage]] bond = true` draws its bonds' alpha and initial
/// crack (one per stage, so that cementing later does not change earlier draws).
Random cementing_random(const Scenario& scenario, std::size_t stage_index);

/// What `dembond check` predicts of each cementing stage: the stable time step (times
/// time.safety) once the `[bonding]` rule has been applied to the sample as it is at set-up,
/// and the step the run would take there (choose_time_step, which throws for a time.dt above
/// it). A run re-takes the step on the sample as it is when the stage begins, so the two can
/// differ when earlier stages move the disks (a compaction closes gaps and makes more bonds).
struct CementingStep {
    std::string stage;
    std::size_t bonds = 0;
    double stable_dt = 0.0, dt = 0.0;
};
std::vector<CementingStep> predict_cementing_steps(const Scenario& scenario, const World& world);

/// The message for an allocation that failed (std::bad_alloc said only "std::bad_alloc"):
/// out of memory, and what bounds the process's memory.
std::string out_of_memory_message();

/// Checks that `dir` can be created and written, before anything runs.
void check_output_dir(const std::filesystem::path& dir);

/// Runs the scenario; writes series.csv, snapshots, breaks.csv and summary.json into
/// options.out_dir, which it locks for the run and clears of an earlier run's outputs first. Errors in the scenario or the run are reported in the result (and in
/// summary.json), never thrown; a folder that cannot be used (locked, not writable, not
/// cleared) gives status "failed" with folder_refused.
RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

/// A run driven from outside, step by step (the Python module, docs/python.md): the stage
/// loop of run_scenario, which drives one to its end, so that both write the same files.
/// Stages end and begin as their ends are reached; once the last has ended (or a stop was
/// requested, or finish() is called) the run is finished and its summary written.
class ScenarioRun {
public:
    /// Opens options.out_dir as run_scenario does (locks it; clears an earlier run's outputs,
    /// or with options.resume continues from its checkpoint), writes summary.json, builds the
    /// World and sets up the first stage. Throws ScenarioError for the scenario's errors (the
    /// summary says "failed"), std::runtime_error for a folder that cannot be used.
    ScenarioRun(Scenario scenario, RunOptions options);
    ~ScenarioRun();
    ScenarioRun(const ScenarioRun&) = delete;
    ScenarioRun& operator=(const ScenarioRun&) = delete;

    /// One pass of the stage loop: ends the present stage if its end is reached and begins
    /// the next (then no step is taken: false), else takes one step with its outputs (true).
    /// False once done. A stage is open from the end of the previous one (or construction)
    /// on, so that controls a script sets between passes apply to it.
    /// An error (a blow-up, a write error, a stop quantity that does not exist) finishes the
    /// run as failed and is rethrown.
    bool advance();
    /// Up to n steps, across stage ends; returns the steps taken (fewer once the run is done).
    std::int64_t step(std::int64_t n);
    /// To the end of the present stage.
    void run_stage();
    /// Ends the run now: the open stage ends with the reason "finished", the final row,
    /// final_packing.csv and summary.json are written. Called by the destructor if needed.
    const RunResult& finish();
    bool done() const;
    /// The run's result (status "running" until done).
    const RunResult& result() const;

    const Scenario& scenario() const;
    /// The present stage's index into scenario().stages (its size once done).
    std::size_t stage_index() const;
    Simulation& simulation();
    /// The series columns (their names and values now: sampler().sample(simulation())).
    const class SeriesSampler& sampler() const;
    /// Writes the run folder's checkpoint (include/dembond/checkpoint.hpp) now, as
    /// [output] checkpoint_every does; ScenarioRun with options.resume continues from it.
    void checkpoint();

private:
    std::unique_ptr<class Run> run_;
};

/// A progress line for a terminal: stage, step, simulated time, rate, time left.
std::string format_progress(const Progress& p);

}  // namespace dembond
