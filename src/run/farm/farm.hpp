// Farming cases (experiment runs) out: side by side in this process (run_batch, `--jobs`), or
// over the ranks of `mpirun`, one case per rank at a time, rank 0 handing them out and
// collecting what each left. `dembond sweep` and `dembond calibrate` run every case through
// here, so a sweep gives the same records locally and under MPI.
#pragma once

#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include <optional>
#include <string>
#include <vector>

#include "dembond/batch.hpp"
#include "dembond/run.hpp"

namespace dembond {

/// What a case left, in a form that travels between ranks: {"label", "status", "error",
/// "numbers": {name: value}}, the numbers being every number of its properties.json, nested
/// names joined with '.', or, without a properties.json, of summary.json's "final".
nlohmann::json case_record(const BatchCase& c, const RunResult& r);

/// Every number of a JSON document, flattened: {"a": {"b": 1}, "c": [2]} -> a.b = 1, c.0 = 2,
/// in the document's order (nlohmann's: names sorted).
std::vector<std::pair<std::string, double>> json_numbers(const nlohmann::json& j);

/// The ranks of this program. Constructed once per command: under mpirun (when MPI was built)
/// it initialises MPI; otherwise it is a single rank. Throws std::runtime_error when mpirun
/// started several ranks of a dembond built without MPI (each would run the whole command).
class Farm {
public:
    Farm();
    ~Farm();  ///< rank 0: tells the other ranks to stop; then MPI_Finalize
    Farm(const Farm&) = delete;
    Farm& operator=(const Farm&) = delete;

    int rank() const { return rank_; }
    int size() const { return size_; }
    bool worker() const { return rank_ != 0; }
    /// Whether this dembond was built with MPI.
    static bool mpi_built();

    /// On rank 0: runs the cases and returns their records, in order. A single rank runs
    /// them `options.jobs` at a time (run_batch); several ranks one case per rank at a time,
    /// rank 0 included (its case runs on a thread while it hands out the others).
    std::vector<nlohmann::json> run(const std::vector<BatchCase>& cases, const BatchOptions& options);

    /// On the other ranks: runs the cases rank 0 sends until it says stop.
    void serve(const BatchOptions& options);

private:
    int rank_ = 0, size_ = 1;
    bool mpi_ = false;
};

/// The start of `dembond sweep` and `dembond calibrate` on every rank: starts the ranks into
/// `farm`, reads the command's file (`read()`, which throws on bad input); on the other ranks
/// then serves rank 0's cases until it is done. Returns the exit status when this rank is
/// done (bad input: 2, printed once, by rank 0; a serving rank: 0, 130 once stopped), nothing on rank 0 with
/// the file read.
template <class Read>
std::optional<int> start_farmed_command(std::optional<Farm>& farm, const Read& read, const BatchOptions& options) {
    try {
        farm.emplace();
        read();
    } catch (const std::exception& e) {
        if (!farm || !farm->worker()) fmt::print(stderr, "error: {}\n", e.what());
        return 2;
    }
    if (!farm->worker()) return std::nullopt;
    // SIGTERM (how mpirun ends a job that lost a rank), SIGINT, SIGHUP: the case running
    // here ends "interrupted" with its files complete, and the farm stops (Farm::serve)
    install_interrupt_handler();
    farm->serve(options);
    return stop_requested() ? 130 : 0;
}

}  // namespace dembond
