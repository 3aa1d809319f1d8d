// Parameter sweeps: `dembond sweep FILE.toml` runs a scenario once per combination of the
// values of its `[sweep]` table, each case in its own folder, and tabulates the cases'
// properties in sweep.csv (docs/calibration.md). Cases run side by side in one process
// (`--jobs`), or one per rank under `mpirun` (src/run/farm/farm.hpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dembond/batch.hpp"

namespace dembond {

/// A range of values for one key: `count` values from `min` to `max`, evenly spaced on a
/// linear or a logarithmic scale (both ends included).
struct ValueRange {
    double min = 0.0, max = 0.0;
    int count = 0;
    bool log = false;
    /// The values, min first and max last exactly, those between rounded to 12 significant digits.
    std::vector<double> values() const;
};

/// One swept key (a scenario key path, as `--set` takes it) and its values, each as the TOML
/// text given to `--set` (an integer stays an integer: `seed = [1, 2, 3]`).
struct SweepKey {
    std::string key;
    std::vector<std::string> values;
    int line = 0;  ///< where it is set in the sweep file, for messages
};

struct SweepSpec {
    std::filesystem::path file;      ///< the file that holds the [sweep] table
    std::filesystem::path scenario;  ///< the scenario every case runs: [sweep] scenario, or the file itself
    std::vector<SweepKey> keys;      ///< in the order of their names; the grid is every combination
};

/// Reads FILE's [sweep] table. Throws ScenarioError naming FILE:LINE: sweep.KEY and what was
/// expected; every case's overrides are checked against the scenario (load_scenario), so a
/// value the scenario refuses is reported here, before anything runs.
SweepSpec read_sweep(const std::filesystem::path& file);

/// One combination of the grid.
struct SweepCase {
    std::vector<std::string> values;     ///< one per key, in the spec's key order
    std::vector<std::string> overrides;  ///< "key=value", as for --set
    std::string folder;                  ///< named from the values: KEY=VALUE joined by '_'
};

/// Every combination, the last key varying fastest.
std::vector<SweepCase> sweep_cases(const SweepSpec& spec);

/// The TOML text of a swept number: shortest round trip, always a float (1e+09, 2.0).
std::string sweep_value_text(double v);

/// `dembond sweep FILE [--out DIR] [--jobs N]`: runs the cases not already complete in DIR,
/// writes DIR/sweep.csv and DIR/sweep.json, prints a line per case and a total. Under mpirun
/// (with MPI built) rank 0 does this and the other ranks run the cases it sends them.
/// Returns the exit status: 0 all cases ok, 1 some failed, 2 bad input or folder, 130 interrupted.
int sweep_command(const std::filesystem::path& file, const std::filesystem::path& out, const BatchOptions& options);

}  // namespace dembond
