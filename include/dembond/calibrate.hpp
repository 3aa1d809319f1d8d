// Calibration: `dembond calibrate FILE.toml` finds the micro-parameters (scenario keys such as
// bonding.E, bonding.T) whose laboratory tests give target macro-properties (names of
// properties.json: E50, ucs, tensile_strength, ...), with a derivative-free optimiser of NLopt
// (BOBYQA by default) over the parameters scaled to [0, 1] (docs/calibration.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dembond/batch.hpp"

namespace dembond {

struct CalibrationParameter {
    std::string key;     ///< a scenario key path, as --set takes it
    double min = 0.0, max = 0.0;
    bool log = false;    ///< scale = "log": searched in log10 of the value
    double start = 0.0;  ///< the first point: `start`, or the middle of [min, max] on its scale
    int line = 0;
    /// The value at u in [0, 1] (0: min, 1: max) on the parameter's scale, and back.
    double value(double u) const;
    double unit(double value) const;
};

struct CalibrationTarget {
    std::string name;    ///< a number of properties.json (E50), or TEST.NAME (ucs.E50) where tests share a name
    double value = 0.0;
    double weight = 1.0;
    int line = 0;
};

/// `lab = {material, tests}`: each evaluation runs the laboratory suite (`dembond lab`,
/// include/dembond/lab_suite.hpp) and its targets are the numbers of its lab.json.
struct CalibrationLab {
    std::filesystem::path material;             ///< a material card; empty: the tests' own cement
    std::vector<std::filesystem::path> tests;   ///< the suite's tests (default: the shipped four)
    std::filesystem::path prepare;              ///< the sample preparation (experiments/lab/prepare.toml)
    int runs = 0;                               ///< runs of one evaluation: the samples, then the tests
};

struct CalibrationSpec {
    std::filesystem::path file;
    std::vector<std::filesystem::path> tests;  ///< scenario files, relative to `file` (none with `lab`)
    std::optional<CalibrationLab> lab;          ///< the laboratory suite instead of `tests`
    std::vector<CalibrationParameter> parameters;  ///< in the order of their names
    std::vector<CalibrationTarget> targets;        ///< in the order of their names
    std::vector<std::int64_t> seeds{1};            ///< each evaluation runs every test with each seed
    double tolerance = 0.03;                       ///< relative: |achieved - target| <= tolerance |target|
    int budget = 100;                              ///< the most runs (evaluations x tests x seeds)
    std::string method = "bobyqa";                 ///< bobyqa, cobyla, neldermead or sbplx (NLopt's LN_ methods)
    std::vector<std::string> overrides;            ///< the --set calibrate.KEY=VALUE it was read with
    int runs_per_evaluation() const { return lab ? lab->runs : static_cast<int>(tests.size() * seeds.size()); }
};

/// Reads FILE's [calibrate] table, after `overrides` ("calibrate.KEY=VALUE", as --set takes
/// them; any other key is refused). Throws ScenarioError naming FILE:LINE: calibrate.KEY (or
/// "--set ...") and what was expected; each test is checked with the parameters at their start
/// (load_scenario).
/// `source_dir` holds experiments/lab/ (the shipped suite and prepare.toml), for `lab`.
CalibrationSpec read_calibration(const std::filesystem::path& file, const std::vector<std::string>& overrides = {},
                                 const std::filesystem::path& source_dir = {});

/// What `dembond calibrate` is asked to do.
struct CalibrateRequest {
    std::filesystem::path file;
    std::filesystem::path out;            ///< empty: out/calibrate-STEM
    std::vector<std::string> overrides;   ///< --set calibrate.KEY=VALUE
    bool resume = false;                  ///< --resume: read back the runs of the evaluations made before
};

/// `dembond calibrate FILE [--out DIR] [--set ...] [--resume] [--jobs N]`: writes
/// DIR/calibration.json and DIR/index.html (report/make_calibration_report.py under
/// source_dir), one folder per evaluation (DIR/eval-NNN/TEST-seed-S, or with `lab` the suite's
/// folder DIR/eval-NNN with its lab.json). Returns 0 when every
/// target was reached within the tolerance, 1 when the budget ran out first or a run or the
/// report failed, 2 for bad input (and for --resume where DIR holds no calibration), 130 when
/// interrupted.
int calibrate_command(const CalibrateRequest& request, const BatchOptions& options, const std::filesystem::path& source_dir);

}  // namespace dembond
