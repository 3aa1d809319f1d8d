// Running a scenario through its stages, writing the outputs of docs/output-format.md.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dembond/scenario.hpp"
#include "dembond/simulation.hpp"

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
    double wall_seconds = 0.0;
};

/// The time step of a run: time.dt if given (refused above `stable`, the stable step times
/// time.safety, unless time.force), else `stable`. Throws ScenarioError. `dembond check` and
/// a run make the same choice with the same message.
double choose_time_step(const Scenario& scenario, double stable);

/// Checks that `dir` can be created and written, before anything runs.
void check_output_dir(const std::filesystem::path& dir);

/// Runs the scenario; writes series.csv, snapshots, breaks.csv and summary.json into
/// options.out_dir, which it locks for the run and clears of an earlier run's outputs first. Errors in the scenario or the run are reported in the result (and in
/// summary.json), never thrown, except a bad output folder (std::runtime_error).
RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

/// Ctrl-C: ask every running scenario to stop at the end of its current step.
void request_stop();
bool stop_requested();
void install_interrupt_handler();

/// A progress line for a terminal: stage, step, simulated time, rate, time left.
std::string format_progress(const Progress& p);

}  // namespace dembond
