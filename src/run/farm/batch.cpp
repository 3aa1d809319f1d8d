// The scheduler of `dembond paper` and `dembond lab` (include/dembond/batch.hpp).
#include "dembond/batch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "dembond/experiment.hpp"
#include "dembond/run.hpp"

namespace dembond {

std::vector<RunResult> run_batch(const std::vector<BatchCase>& cases, const BatchOptions& options) {
    const int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::mutex mutex;
    std::vector<std::string> status(cases.size(), "waiting");
    std::vector<RunResult> results(cases.size());
    auto show = [&] {  // under the mutex
        if (!options.terminal) return;
        std::string line;
        for (std::size_t k = 0; k < cases.size(); ++k)
            if (status[k] != "waiting" && status[k] != "done") line += fmt::format("{}: {}  ", cases[k].label, status[k]);
        const auto done = std::count(status.begin(), status.end(), "done");
        fmt::print(stderr, "\r\033[K[{}/{}] {}", done, cases.size(), line.substr(0, 200));
    };
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        for (std::size_t k; (k = next++) < cases.size();) {
            // after Ctrl-C no case begins: each one started made its folder and a "set-up
            // interrupted" summary (6,497 of them in a sweep of 10,000, for 10 s)
            if (stop_requested()) {
                results[k].status = "interrupted";
                results[k].error = "not started: stopped by Ctrl-C";
                results[k].not_started = true;
                continue;
            }
            RunOptions o;
            o.out_dir = cases[k].dir;
            o.simulation = options.simulation;
            o.on_progress = [&, k](const Progress& p) {
                std::lock_guard lock(mutex);
                status[k] = fmt::format("{} {:.0f}%", p.stage, p.fraction >= 0 ? 100 * p.fraction : 0.0);
                show();
            };
            {
                std::lock_guard lock(mutex);
                status[k] = "starting";
                show();
            }
            results[k] = run_experiment(cases[k].file, cases[k].overrides, o);
            std::lock_guard lock(mutex);
            status[k] = "done";
            if (!options.terminal)
                fmt::print(stderr, "{}: {} ({:.1f} s){}\n", cases[k].label, results[k].status,
                           results[k].wall_seconds, results[k].error.empty() ? "" : ": " + results[k].error);
            show();
        }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < std::min<int>(jobs, static_cast<int>(cases.size())); ++k) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (options.terminal) fmt::print(stderr, "\r\033[K");
    return results;
}

std::vector<RunResult> run_batch(const std::vector<std::filesystem::path>& files, const std::filesystem::path& dir,
                                 const BatchOptions& options) {
    std::vector<BatchCase> cases;
    for (const auto& f : files) cases.push_back({f, {}, dir / f.stem(), f.stem().string()});
    return run_batch(cases, options);
}

std::vector<std::filesystem::path> experiment_files(const std::filesystem::path& folder, const std::vector<std::string>& order,
                                                    const std::vector<std::string>& skip) {
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(folder))
        for (const auto& e : std::filesystem::directory_iterator(folder))
            if (e.path().extension() == ".toml" &&
                std::find(skip.begin(), skip.end(), e.path().stem().string()) == skip.end())
                files.push_back(e.path());
    auto rank = [&](const std::filesystem::path& p) {
        const auto it = std::find(order.begin(), order.end(), p.stem().string());
        return it == order.end() ? order.size() : static_cast<std::size_t>(it - order.begin());
    };
    std::sort(files.begin(), files.end(), [&](const auto& a, const auto& b) {
        return rank(a) != rank(b) ? rank(a) < rank(b) : a.stem() < b.stem();
    });
    return files;
}

std::vector<std::filesystem::path> pick_experiments(const std::vector<std::filesystem::path>& files, const std::string& only) {
    if (only.empty()) return files;
    std::vector<std::filesystem::path> picked;
    std::stringstream ss(only);
    for (std::string name; std::getline(ss, name, ',');) {
        const auto it = std::find_if(files.begin(), files.end(), [&](const auto& p) { return p.stem() == name; });
        if (it == files.end()) {
            std::string known;
            for (const auto& f : files) known += (known.empty() ? "" : ", ") + f.stem().string();
            throw std::invalid_argument(fmt::format("--only: no experiment \"{}\" (expected one of: {})", name, known));
        }
        picked.push_back(*it);
    }
    return picked;
}

std::vector<BatchCase> shear_study_cases(const std::filesystem::path& source_dir, const std::filesystem::path& dir,
                                         const ShearStudy& study) {
    std::vector<BatchCase> cases;
    for (const int seed : study.seeds)
        for (const char* name : {"shear-nc", "shear-oc", "shear-nc-unbonded", "shear-oc-unbonded"}) {
            const std::string sample = fmt::format("seed{}-n{}", seed, study.disks);
            cases.push_back({source_dir / "experiments" / "paper" / (std::string(name) + ".toml"),
                             {fmt::format("seed={}", seed), fmt::format("packing.count={}", study.disks),
                              "output.snapshots=false", fmt::format("stage.shear.until.above={}", study.gamma)},
                             dir / name / sample,
                             fmt::format("{} {}", name, sample)});
        }
    return cases;
}

std::vector<std::filesystem::path> lab_experiments(const std::filesystem::path& source_dir) {
    return experiment_files(source_dir / "experiments" / "lab", {"biaxial", "ucs", "brazilian", "tension"}, {"prepare"});
}

}  // namespace dembond
