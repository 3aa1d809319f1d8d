// Owning a run's output folder (docs/reliability.md): an advisory lock, so that a second run
// into a folder in use is refused, and the removal of an earlier run's outputs, so that no
// stale frame or row of it is mistaken for the new run's.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace dembond {

/// The output folder is locked by another process.
struct OutputDirBusy : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// flock(2) on DIR/.dembond.lock, held for the object's lifetime (the file stays; the lock
/// goes with the process, however it ends). Re-entrant within a process: `dembond run` takes
/// it before the run, and the run takes it again. Throws OutputDirBusy when another process
/// holds it, std::runtime_error when it cannot be taken at all. The folder must exist.
class OutputDirLock {
public:
    explicit OutputDirLock(const std::filesystem::path& dir);
    ~OutputDirLock();
    OutputDirLock(const OutputDirLock&) = delete;
    OutputDirLock& operator=(const OutputDirLock&) = delete;

private:
    std::string key_;
};

/// A command's output folder (`dembond run`, `paper`, `lab`, `sweep`, `calibrate`): checked
/// (check_output_dir, which creates it), then locked into `lock` for the command's lifetime, so
/// that a second command into it is refused. Prints "error: ..." and returns false when the
/// folder cannot be used (the command then exits 2).
bool claim_output_dir(const std::filesystem::path& dir, std::optional<OutputDirLock>& lock);

/// If `dir` holds an earlier run (its summary.json), removes that run's outputs: series.csv,
/// breaks.csv, summary.json, checkpoint.bin, snapshots.pvd, snapshots/{frame,bonds,contacts,cell}_NNNNN.vtp (and
/// snapshots/ if it is left empty), the cluster report named in the old summary and `cluster_file`, and the
/// .tmp of each. Nothing else is touched. Throws std::runtime_error if a removal fails.
void clear_previous_outputs(const std::filesystem::path& dir, const std::string& cluster_file);

}  // namespace dembond
