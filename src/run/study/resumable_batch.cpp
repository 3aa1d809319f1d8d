// Cases taken up again from their case.json (src/run/study/resumable_batch.hpp).
#include "run/study/resumable_batch.hpp"

#include <fmt/format.h>

#include <optional>

#include "dembond/output.hpp"
#include "run/farm/farm.hpp"
#include "run/study/json_file.hpp"

namespace dembond {

namespace fs = std::filesystem;

namespace {

/// The record of a case whose folder's case.json says it ran ok with these overrides of this
/// scenario.
std::optional<nlohmann::json> completed_record(const BatchCase& c) {
    const nlohmann::json j = read_json_or_empty(c.dir / "case.json");
    if (j.value("status", "") != "ok" || j.value("scenario", "") != fs::absolute(c.file).string() ||
        !j.contains("overrides") || j["overrides"] != nlohmann::json(c.overrides) || !j.contains("record"))
        return std::nullopt;
    return j["record"];
}

}  // namespace

std::size_t ResumableBatch::reused_count() const {
    std::size_t n = 0;
    for (const bool r : reused) n += r;
    return n;
}

ResumableBatch run_resumable(Farm& farm, const std::vector<BatchCase>& cases, const BatchOptions& options, bool reuse,
                             const std::function<void(std::size_t, std::size_t)>& planned) {
    ResumableBatch out;
    out.records.resize(cases.size());
    out.reused.assign(cases.size(), false);
    std::vector<BatchCase> todo;
    std::vector<std::size_t> todo_index;
    for (std::size_t k = 0; k < cases.size(); ++k) {
        if (const auto done = reuse ? completed_record(cases[k]) : std::nullopt) {
            out.records[k] = *done;
            out.reused[k] = true;
        } else {
            std::error_code ec;
            fs::remove(cases[k].dir / "case.json", ec);
            todo.push_back(cases[k]);
            todo_index.push_back(k);
        }
    }
    if (planned) planned(cases.size() - todo.size(), todo.size());
    const std::vector<nlohmann::json> ran = farm.run(todo, options);
    for (std::size_t i = 0; i < todo.size(); ++i) {
        const nlohmann::json& r = ran[i];
        out.records[todo_index[i]] = r;
        if (r.value("not_started", false)) continue;  // no folder, no case.json: it is run next time
        const nlohmann::json done = {{"scenario", fs::absolute(todo[i].file).string()}, {"overrides", todo[i].overrides},
                                     {"status", r.at("status")}, {"record", r}};
        try {
            fs::create_directories(todo[i].dir);
            write_file_atomically(todo[i].dir / "case.json", done.dump(2) + "\n");
        } catch (const std::exception& e) {
            fmt::print(stderr, "warning: {}: {}\n", todo[i].label, e.what());
        }
    }
    return out;
}

}  // namespace dembond
