// Experiments of `dembond paper`: a scenario file run as a plain run, as a table of
// eq. 1 (bond-stiffness), or as a sweep of runs over one parameter (docs/scenario.md).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dembond/run.hpp"
#include "dembond/scenario.hpp"

namespace dembond {

/// Runs one experiment file into out_dir (created). Never throws for a failing
/// experiment: the error is in the result and in out_dir/summary.json.
RunResult run_experiment(const std::filesystem::path& scenario_file, const std::vector<std::string>& overrides,
                         const RunOptions& options);

/// The experiment files of the paper: experiments/paper/*.toml under the source folder,
/// in the order of the paper's figures.
std::vector<std::filesystem::path> paper_experiments(const std::filesystem::path& source_dir);

}  // namespace dembond
