// A batch of cases that can be taken up again: each case that ends leaves case.json in its
// folder (its scenario, overrides, status and record), and a case whose case.json says it
// ended ok with the same scenario and overrides is not run again but read back. `dembond sweep`
// resumes so always; `dembond calibrate` with --resume (docs/calibration.md).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "dembond/batch.hpp"

namespace dembond {

class Farm;

struct ResumableBatch {
    std::vector<nlohmann::json> records;  ///< per case, in order: read back or run
    std::vector<bool> reused;             ///< per case: read back from its case.json
    std::size_t reused_count() const;
};

/// Runs `cases` on `farm`, except those already complete when `reuse` (their records are the
/// stored ones: JSON numbers, so the same doubles). A case about to run loses its old case.json
/// first, so that one interrupted leaves no stale record; a case that did not start (the farm
/// stopped first) writes none. Failing to write a case.json is a warning, not an error.
/// `planned`, if given, hears how many cases are read back and how many will run, before any runs.
ResumableBatch run_resumable(Farm& farm, const std::vector<BatchCase>& cases, const BatchOptions& options, bool reuse,
                             const std::function<void(std::size_t reused, std::size_t to_run)>& planned = {});

}  // namespace dembond
