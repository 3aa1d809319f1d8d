// Farming cases over this process's threads or over the ranks of mpirun (src/run/farm/farm.hpp).
#include "run/farm/farm.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <future>
#include <stdexcept>
#include <thread>

#include "dembond/run.hpp"
#include "run/study/json_file.hpp"

#ifdef DEMBOND_HAVE_MPI
#include <mpi.h>
#endif

namespace dembond {

namespace fs = std::filesystem;

namespace {

void flatten(const nlohmann::json& j, const std::string& prefix, std::vector<std::pair<std::string, double>>& out) {
    auto name = [&](const std::string& key) { return prefix.empty() ? key : prefix + "." + key; };
    if (j.is_object()) {
        for (const auto& [key, value] : j.items()) flatten(value, name(key), out);
    } else if (j.is_array()) {
        for (std::size_t k = 0; k < j.size(); ++k) flatten(j[k], name(std::to_string(k)), out);
    } else if (j.is_number()) {
        out.emplace_back(prefix, j.get<double>());
    }
}

/// The number of ranks mpirun (OpenMPI, or a PMI launcher such as MPICH's or Slurm's) started,
/// 0 when this process was not started by one. Read before MPI_Init: without MPI built there
/// is nothing else to ask.
int launched_ranks() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
        if (const char* v = std::getenv(name)) {
            const int n = std::atoi(v);
            if (n > 0) return n;
        }
    return 0;
}

/// The record of a case that never started (Ctrl-C before its turn).
nlohmann::json not_started(const BatchCase& c) {
    return {{"label", c.label}, {"status", "interrupted"}, {"error", "not started: stopped by Ctrl-C"},
            {"numbers", nlohmann::json::object()}, {"not_started", true}};
}

#ifdef DEMBOND_HAVE_MPI
/// A case as a rank receives it: its paths absolute (a rank may start in another folder).
nlohmann::json case_message(const BatchCase& c, std::size_t index) {
    return {{"index", index}, {"file", fs::absolute(c.file).string()}, {"overrides", c.overrides},
            {"dir", fs::absolute(c.dir).string()}, {"label", c.label}};
}

BatchCase case_from_message(const nlohmann::json& j) {
    return {j.at("file").get<std::string>(), j.at("overrides").get<std::vector<std::string>>(), j.at("dir").get<std::string>(),
            j.at("label").get<std::string>()};
}

/// One case on this rank, alone (its progress as one line on stderr when it ends).
nlohmann::json run_one(const BatchCase& c, BatchOptions options) {
    options.jobs = 1;
    options.terminal = false;
    return case_record(c, run_batch({c}, options).front());
}

constexpr int kTagCase = 1;    // rank 0 -> rank: a case_message; an empty message: stop
constexpr int kTagRecord = 2;  // rank -> rank 0: the case's record with its "index"
constexpr int kTagStop = 3;    // rank 0 -> rank: stop the case running now (Ctrl-C, SIGTERM on any rank)
// Once stopped, how long rank 0 waits for the records of cases running on other ranks before
// it writes what it has: each stops at the end of its step and reports within milliseconds,
// but a rank that was killed never does, and mpirun (OpenMPI) kills every rank 1 s
// (odls_base_sigkill_timeout) after the SIGTERM with which it ends a job that lost a rank.
constexpr auto kGrace = std::chrono::milliseconds(500);
// Waiting by polling with a sleep, not in MPI_Recv: OpenMPI's blocking calls spin a core,
// and an idle rank would take it from the case running beside it.
constexpr auto kPoll = std::chrono::milliseconds(5);

void send_text(const std::string& text, int to, int tag) {
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

/// A message with `tag` from `from` (MPI_ANY_SOURCE: anyone) if one has arrived.
std::optional<std::pair<int, std::string>> poll_text(int from, int tag) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, &status);
    if (!flag) return std::nullopt;
    int count = 0;
    MPI_Get_count(&status, MPI_CHAR, &count);
    std::string text(static_cast<std::size_t>(count), '\0');
    MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return std::make_pair(status.MPI_SOURCE, std::move(text));
}

/// The record of a case whose rank never sent one (killed, or stopped too late).
nlohmann::json lost(const BatchCase& c, int rank) {
    return {{"label", c.label}, {"status", "interrupted"},
            {"error", fmt::format("stopped: rank {} sent no record (it was lost, or did not stop in time)", rank)},
            {"numbers", nlohmann::json::object()}};
}
#endif

}  // namespace

std::vector<std::pair<std::string, double>> json_numbers(const nlohmann::json& j) {
    std::vector<std::pair<std::string, double>> out;
    flatten(j, "", out);
    return out;
}

nlohmann::json case_record(const BatchCase& c, const RunResult& r) {
    if (r.not_started) return not_started(c);  // its folder is not read, nor made
    nlohmann::json doc = read_json_or_empty(c.dir / "properties.json");
    if (doc.empty()) doc = read_json_or_empty(c.dir / "summary.json").value("final", nlohmann::json::object());
    nlohmann::json numbers = nlohmann::json::object();
    for (const auto& [name, value] : json_numbers(doc)) numbers[name] = value;
    return {{"label", c.label}, {"status", r.status}, {"error", r.error}, {"numbers", numbers}};
}

bool Farm::mpi_built() {
#ifdef DEMBOND_HAVE_MPI
    return true;
#else
    return false;
#endif
}

Farm::Farm() {
    const int launched = launched_ranks();
    if (launched == 0) return;  // not under mpirun: one rank, no MPI_Init (a singleton start is slow)
#ifdef DEMBOND_HAVE_MPI
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);  // only the main thread calls MPI
    mpi_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    // a send to a rank that was lost is an error to ignore, not the end of this rank: rank 0
    // still has sweep.csv to write
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
#else
    if (launched > 1)
        throw std::runtime_error(fmt::format(
            "mpirun started {} ranks, but this dembond was built without MPI (libopenmpi-dev was not installed when "
            "it was configured), so each rank would run every case: run it without mpirun (cases run side by side, "
            "--jobs N), or install libopenmpi-dev and build again",
            launched));
#endif
}

Farm::~Farm() {
#ifdef DEMBOND_HAVE_MPI
    if (!mpi_) return;
    if (rank_ == 0)
        for (int r = 1; r < size_; ++r) send_text("", r, kTagCase);
    MPI_Finalize();
#endif
}

std::vector<nlohmann::json> Farm::run(const std::vector<BatchCase>& cases, const BatchOptions& options) {
    std::vector<nlohmann::json> records;
    if (size_ == 1) {
        const std::vector<RunResult> results = run_batch(cases, options);
        for (std::size_t k = 0; k < cases.size(); ++k) records.push_back(case_record(cases[k], results[k]));
        return records;
    }
    for (const BatchCase& c : cases) records.push_back(not_started(c));
#ifdef DEMBOND_HAVE_MPI
    std::size_t next = 0;
    int outstanding = 0;
    std::vector<int> rank_of(cases.size(), 0);  // the rank a case was sent to (0: not sent)
    auto more = [&] { return next < cases.size() && !stop_requested(); };
    auto send_next = [&](int rank) {
        send_text(case_message(cases[next], next).dump(), rank, kTagCase);
        rank_of[next] = rank;
        ++next;
        ++outstanding;
    };
    for (int r = 1; r < size_ && more(); ++r) send_next(r);
    // rank 0's own case, on a thread: this one keeps answering the others meanwhile
    std::future<nlohmann::json> local;
    std::size_t local_index = 0;
    auto start_local = [&] {
        if (!more()) return;
        local_index = next++;
        local = std::async(std::launch::async, [&cases, &options, k = local_index] { return run_one(cases[k], options); });
    };
    start_local();
    // a stop (a signal here, or on a rank that reported it) goes to every rank once; then the
    // records still out are awaited kGrace at most (a killed rank sends none)
    std::optional<std::chrono::steady_clock::time_point> stopped_at;
    while (outstanding > 0 || local.valid()) {
        if (stop_requested() && !stopped_at) {
            stopped_at = std::chrono::steady_clock::now();
            for (int r = 1; r < size_; ++r) send_text("", r, kTagStop);
        }
        if (stopped_at && !local.valid() && std::chrono::steady_clock::now() - *stopped_at > kGrace) {
            for (std::size_t k = 0; k < cases.size(); ++k)
                if (rank_of[k] > 0 && records[k].value("not_started", false)) records[k] = lost(cases[k], rank_of[k]);
            break;
        }
        if (auto message = poll_text(MPI_ANY_SOURCE, kTagRecord)) {
            nlohmann::json record = nlohmann::json::parse(message->second);
            const auto k = record.at("index").get<std::size_t>();
            if (record.value("stopped", false)) request_stop();  // a signal on that rank stops the farm
            record.erase("index");
            record.erase("stopped");
            records.at(k) = std::move(record);
            --outstanding;
            if (more()) send_next(message->first);
        } else if (local.valid() && local.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
            records[local_index] = local.get();
            start_local();
        } else {
            std::this_thread::sleep_for(kPoll);
        }
    }
#else
    (void)options;
#endif
    return records;
}

void Farm::serve(const BatchOptions& options) {
#ifdef DEMBOND_HAVE_MPI
    // the case runs on a thread while this one listens for rank 0's stop (Ctrl-C there)
    auto listen_for_stop = [] {
        if (poll_text(0, kTagStop)) request_stop();
    };
    for (;;) {
        listen_for_stop();
        const auto message = poll_text(0, kTagCase);
        if (!message) {
            std::this_thread::sleep_for(kPoll);
            continue;
        }
        if (message->second.empty()) return;  // the farm is done
        const nlohmann::json j = nlohmann::json::parse(message->second);
        const BatchCase c = case_from_message(j);
        auto running = std::async(std::launch::async, [&] { return run_one(c, options); });
        while (running.wait_for(kPoll) != std::future_status::ready) listen_for_stop();
        nlohmann::json record = running.get();
        record["index"] = j.at("index");
        // a signal here (SIGTERM from mpirun, or to this rank alone) stops the others too
        if (stop_requested()) record["stopped"] = true;
        send_text(record.dump(), 0, kTagRecord);
    }
#else
    (void)options;
#endif
}

}  // namespace dembond
