// `dembond sweep` (include/dembond/sweep.hpp, docs/calibration.md).
#include "dembond/sweep.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "dembond/output.hpp"
#include "dembond/run.hpp"
#include "dembond/scenario.hpp"
#include "run/farm/farm.hpp"
#include "run/study/json_file.hpp"
#include "run/study/resumable_batch.hpp"
#include "dembond/output_dir.hpp"
#include "scenario/input_files.hpp"
#include "scenario/table_reader.hpp"

namespace dembond {

namespace fs = std::filesystem;
using scenario_detail::Range;
using scenario_detail::TableReader;

namespace {

/// The most cases a sweep's grid may have (a folder and a run each).
constexpr std::uint64_t kMaxSweepCases = 100'000;
/// The longest name of a case's folder, in bytes (NAME_MAX of Linux's file systems).
constexpr std::size_t kMaxFolderName = 255;

/// A key path as `--set` takes it, and safe in a folder name: letters, digits, '_', '-', '.'.
bool is_key_path(const std::string& key) {
    if (key.empty() || key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos) return false;
    for (const char c : key)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') return false;
    return true;
}

/// The values of one key: an array of numbers, or {min, max, count, scale}.
std::vector<std::string> read_values(TableReader& keys, const toml::table& table, const std::string& key) {
    const toml::node& node = *table.get(key);
    std::vector<std::string> texts;
    if (const toml::array* a = node.as_array()) {
        const std::vector<double> v = keys.numbers(key, Range::any(""));
        if (v.empty()) keys.fail(key, "expected at least one value, got an empty array");
        for (std::size_t k = 0; k < v.size(); ++k)
            texts.push_back(a->get(k)->is_integer() ? std::to_string(*a->get(k)->value<std::int64_t>()) : sweep_value_text(v[k]));
    } else if (node.is_table()) {
        TableReader range = *keys.table(key);
        ValueRange r;
        r.log = range.string("scale", "linear", {"linear", "log"}) == "log";
        r.min = range.required_number("min", r.log ? Range::positive("") : Range::any(""));
        r.max = range.required_number("max", r.log ? Range::positive("") : Range::any(""));
        r.count = static_cast<int>(range.integer("count", 0, 2, 10000));
        if (r.count == 0) range.fail("count", "missing: expected the number of values, an integer in [2, 10000]");
        if (!(r.max > r.min)) range.fail("max", fmt::format("expected a number > min = {:g}, got {:g}", r.min, r.max));
        range.finish();
        for (double v : r.values()) texts.push_back(sweep_value_text(v));
    } else {
        keys.fail(key, "expected an array of values, or a range {min = A, max = B, count = N, scale = \"linear\" or \"log\"}");
    }
    const std::set<std::string> distinct(texts.begin(), texts.end());
    if (distinct.size() != texts.size()) keys.fail(key, "expected distinct values (each case needs its own folder)");
    return texts;
}

std::string csv_cell(const nlohmann::json& record, const std::string& name) {
    const nlohmann::json& numbers = record.at("numbers");
    return numbers.contains(name) ? format_number(numbers[name].get<double>()) : std::string();
}

/// sweep.csv: the keys' values, the case's folder and status, then every number any case
/// left, in the order they first appear (by case, then by name): the same file whichever
/// ranks or threads ran the cases.
void write_sweep_csv(const SweepSpec& spec, const std::vector<SweepCase>& cases, const std::vector<nlohmann::json>& records,
                     const fs::path& path) {
    std::vector<std::string> header, names;
    std::set<std::string> seen;
    for (const SweepKey& k : spec.keys) header.push_back(k.key);
    header.insert(header.end(), {"case", "status"});
    for (const nlohmann::json& r : records)
        for (const auto& [name, value] : r.at("numbers").items())
            if (seen.insert(name).second) names.push_back(name);
    header.insert(header.end(), names.begin(), names.end());
    // written whole to a temporary file, then renamed: a reader never sees half a table
    const fs::path tmp = path.string() + ".tmp";
    {
        CsvWriter csv(tmp, header);
        for (std::size_t k = 0; k < cases.size(); ++k) {
            std::vector<std::string> cells = cases[k].values;
            cells.push_back(cases[k].folder);
            cells.push_back(records[k].at("status").get<std::string>());
            for (const std::string& n : names) cells.push_back(csv_cell(records[k], n));
            csv.row(cells);
        }
    }
    fs::rename(tmp, path);
}

}  // namespace

std::vector<double> ValueRange::values() const {
    std::vector<double> v;
    for (int k = 0; k < count; ++k) {
        const double f = static_cast<double>(k) / (count - 1);
        const double x = log ? std::pow(10.0, std::log10(min) + f * (std::log10(max) - std::log10(min))) : min + f * (max - min);
        // 12 significant digits: 10^(log10 2.5e8) is 2.5e8 in the folder's name, not 249999999.99999994
        v.push_back(k == 0 ? min : k == count - 1 ? max : std::stod(fmt::format("{:.12g}", x)));
    }
    return v;
}

std::string sweep_value_text(double v) {
    std::string s = fmt::format("{}", v);  // the shortest text that reads back as v
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 2 -> 2.0: a float in TOML
    return s;
}

SweepSpec read_sweep(const fs::path& file) {
    SweepSpec spec;
    spec.file = file;
    const std::string fname = file.string();
    const toml::table root = scenario_detail::parse_toml_file(file);
    const toml::table* sweep_table = root["sweep"].as_table();
    if (!sweep_table)
        throw ScenarioError(fname, 0, "sweep",
                            "missing: a [sweep] table with keys.\"KEY\" = [values] or {min, max, count, scale}");
    TableReader sweep(*sweep_table, "sweep", fname);
    const std::string scenario = sweep.string("scenario", "");
    spec.scenario = scenario.empty() ? file : file.parent_path() / scenario;
    if (!scenario.empty())
        if (const std::string why = input::not_a_regular_file(spec.scenario); !why.empty())
            sweep.fail("scenario", fmt::format("expected a scenario file (relative to {}): {}: {}", fname, spec.scenario.string(), why));
    auto keys = sweep.table("keys");
    if (!keys) sweep.fail("keys", "missing: expected keys.\"KEY\" = [values] or {min, max, count, scale}, one per swept key");
    const toml::table& keys_table = *(*sweep_table)["keys"].as_table();
    for (const auto& [k, node] : keys_table) {
        const std::string key(k.str());
        if (!is_key_path(key))
            keys->fail(key, "expected a scenario key path as --set takes it (letters, digits, '_', '-', joined by '.')");
        spec.keys.push_back({key, read_values(*keys, keys_table, key), keys->line_of(key)});
        // the grid's size before it is built: three keys of 10,000 values were built until
        // std::bad_alloc; each case is also a folder and a run, checked by the reader below
        std::uint64_t size = 1;
        for (const SweepKey& s : spec.keys) size *= s.values.size();  // tested after each key: no overflow
        if (size > kMaxSweepCases)
            keys->fail(key, fmt::format("the grid has {} cases with this key ({}): at most {}; sweep fewer values",
                                        size, [&] {
                                            std::string product;
                                            for (const SweepKey& s : spec.keys)
                                                product += (product.empty() ? "" : " x ") + std::to_string(s.values.size());
                                            return product;
                                        }(),
                                        kMaxSweepCases));
        // each case's folder is named KEY=VALUE joined by '_': past 255 bytes (NAME_MAX) no
        // file system takes it, and every case failed when it was to be made
        std::size_t longest = 0;
        for (const SweepKey& s : spec.keys) {
            std::size_t value = 0;
            for (const std::string& v : s.values) value = std::max(value, v.size());
            longest += (longest ? 1 : 0) + s.key.size() + 1 + value;
        }
        if (longest > kMaxFolderName)
            keys->fail(key, fmt::format("a case's folder (KEY=VALUE joined by '_') is {} bytes long with this key: at most {}, "
                                        "the longest name a file system takes; sweep fewer keys",
                                        longest, kMaxFolderName));
    }
    if (spec.keys.empty()) sweep.fail("keys", "expected at least one key to sweep");
    keys->finish();
    sweep.finish();
    // every case's values are checked by the scenario reader now, not when its turn comes
    for (const SweepCase& c : sweep_cases(spec)) {
        try {
            load_scenario(spec.scenario, c.overrides);
        } catch (const ScenarioError& e) {
            std::size_t k = 0;  // the key the scenario refused, if its message names it
            for (std::size_t i = 0; i < spec.keys.size(); ++i)
                if (std::string(e.what()).find(c.overrides[i]) != std::string::npos) k = i;
            throw ScenarioError(fname, spec.keys[k].line, "sweep.keys." + spec.keys[k].key,
                                fmt::format("case {}: {}", c.folder, e.what()));
        }
    }
    return spec;
}

std::vector<SweepCase> sweep_cases(const SweepSpec& spec) {
    std::vector<SweepCase> cases(1);
    for (const SweepKey& key : spec.keys) {
        std::vector<SweepCase> grown;
        for (const SweepCase& c : cases)
            for (const std::string& v : key.values) {
                SweepCase d = c;
                d.values.push_back(v);
                d.overrides.push_back(key.key + "=" + v);
                d.folder += (d.folder.empty() ? "" : "_") + key.key + "=" + v;
                grown.push_back(d);
            }
        cases = std::move(grown);
    }
    return cases;
}

int sweep_command(const fs::path& file, const fs::path& out, const BatchOptions& options) {
    std::optional<Farm> farm;
    SweepSpec spec;
    if (const auto done = start_farmed_command(farm, [&] { spec = read_sweep(file); }, options)) return *done;
    const fs::path dir = out.empty() ? fs::path("out") / ("sweep-" + file.stem().string()) : out;
    std::optional<OutputDirLock> lock;  // a second sweep into this folder is refused
    if (!claim_output_dir(dir, lock)) return 2;
    install_interrupt_handler();
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<SweepCase> cases = sweep_cases(spec);
    std::vector<BatchCase> batch;
    for (const SweepCase& c : cases) batch.push_back({spec.scenario, c.overrides, dir / c.folder, c.folder});
    // a case complete already is not run again: a sweep run again takes up where it stopped
    const ResumableBatch done = run_resumable(*farm, batch, options, true, [&](std::size_t skipped, std::size_t todo) {
        if (skipped) fmt::print(stderr, "sweep: {} of {} cases already complete in {}\n", skipped, cases.size(), dir.string());
        if (farm->size() > 1) fmt::print(stderr, "sweep: {} cases over {} MPI ranks\n", todo, farm->size());
    });
    const std::vector<nlohmann::json>& records = done.records;
    const std::size_t skipped = done.reused_count();
    int failed = 0, interrupted = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
        if (done.reused[k]) continue;
        const std::string status = records[k].at("status");
        failed += status == "failed";
        interrupted += status == "interrupted";
        if (status != "ok" && !records[k].value("not_started", false))
            fmt::print("{}: {}: {}\n", batch[k].label, status, records[k].value("error", ""));
    }
    try {
        write_sweep_csv(spec, cases, records, dir / "sweep.csv");
        nlohmann::json summary = {{"file", fs::absolute(file).string()}, {"scenario", fs::absolute(spec.scenario).string()},
                                  {"keys", nlohmann::json::object()}, {"cases", nlohmann::json::array()},
                                  {"ranks", farm->size()}, {"mpi_built", Farm::mpi_built()}, {"skipped", skipped}};
        for (const SweepKey& k : spec.keys) summary["keys"][k.key] = k.values;
        for (std::size_t k = 0; k < cases.size(); ++k)
            summary["cases"].push_back({{"folder", cases[k].folder}, {"overrides", cases[k].overrides},
                                        {"status", records[k].at("status")}, {"error", records[k].value("error", "")}});
        write_file_atomically(dir / "sweep.json", summary.dump(2) + "\n");
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 1;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("sweep: {} cases ({} run, {} already complete), {} failed, {} interrupted, {:.1f} s; table: {}\n",
               cases.size(), cases.size() - skipped, skipped, failed, interrupted, wall, (dir / "sweep.csv").string());
    if (interrupted || stop_requested()) return 130;
    return failed ? 1 : 0;
}

}  // namespace dembond
