// `dembond calibrate` (include/dembond/calibrate.hpp, docs/calibration.md).
//
// Design: an evaluation is one point of the parameters: every test run with every seed, those
// runs side by side (--jobs) or over the MPI ranks (src/run/farm/farm.hpp), as one batch. NLopt's
// BOBYQA asks for one point at a time, so the parallelism is within an evaluation. Every
// evaluation uses the same seeds (common random numbers): the objective is a deterministic
// function of the parameters, which a model-based optimiser needs, and the spread of a
// property over the seeds is the sample noise the result reports.
#include "dembond/calibrate.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "dembond/lab_suite.hpp"
#include "dembond/output.hpp"
#include "dembond/run.hpp"
#include "dembond/scenario.hpp"
#include "dembond/sweep.hpp"
#include "run/farm/farm.hpp"
#include "run/study/json_file.hpp"
#include "run/study/resumable_batch.hpp"
#include "run/study/target_conflicts.hpp"
#include "dembond/output_dir.hpp"
#include "dembond/spawn.hpp"
#include "scenario/input_files.hpp"
#include "scenario/overrides.hpp"
#include "scenario/table_reader.hpp"

namespace dembond {

namespace fs = std::filesystem;
using scenario_detail::Range;
using scenario_detail::TableReader;

double CalibrationParameter::value(double u) const {
    return log ? std::pow(10.0, std::log10(min) + u * (std::log10(max) - std::log10(min))) : min + u * (max - min);
}

double CalibrationParameter::unit(double v) const {
    return log ? (std::log10(v) - std::log10(min)) / (std::log10(max) - std::log10(min)) : (v - min) / (max - min);
}

namespace {

const std::vector<std::string> kMethods = {"bobyqa", "cobyla", "neldermead", "sbplx"};

nlopt::algorithm algorithm_of(const std::string& method) {
    if (method == "cobyla") return nlopt::LN_COBYLA;
    if (method == "neldermead") return nlopt::LN_NELDERMEAD;
    if (method == "sbplx") return nlopt::LN_SBPLX;
    return nlopt::LN_BOBYQA;
}

/// The --set overrides of a point's parameters: each one's value.
std::vector<std::string> parameter_overrides(const CalibrationSpec& spec, const std::vector<double>& values) {
    std::vector<std::string> o;
    for (std::size_t i = 0; i < spec.parameters.size(); ++i)
        o.push_back(spec.parameters[i].key + "=" + sweep_value_text(values[i]));
    return o;
}

/// The same, then the seed.
std::vector<std::string> point_overrides(const CalibrationSpec& spec, const std::vector<double>& values, std::int64_t seed) {
    std::vector<std::string> o = parameter_overrides(spec, values);
    o.push_back(fmt::format("seed={}", seed));
    return o;
}

/// A target's relative error, (achieved - target) / |target|.
double relative_error(double achieved, double target) { return (achieved - target) / std::abs(target); }

/// A number of one test's record: which test, and the number's name there.
struct TestNumber {
    std::size_t test = 0;
    std::string number;
};

/// The laboratory suite of a point: the card, the tests, the seeds, the parameters' values.
LabSuiteOptions lab_options(const CalibrationSpec& spec, const std::vector<double>& values) {
    LabSuiteOptions o;
    o.tests = spec.lab->tests;
    o.material = spec.lab->material;
    for (const std::int64_t s : spec.seeds) o.seeds.push_back(static_cast<int>(s));
    o.prepare = spec.lab->prepare;
    o.overrides = parameter_overrides(spec, values);  // no seed: the suite gives each run its own
    return o;
}

/// A target found in the tests' records: one number, or for a ratio A_over_B that no test
/// gives itself, the two numbers of the ratio (each seed's A over the same seed's B).
struct Resolved {
    TestNumber number;
    std::optional<TestNumber> denominator;
};

/// One evaluation of the objective, as history records it.
struct Evaluation {
    std::vector<double> values;      ///< the parameters
    std::vector<double> achieved;    ///< per target: the mean over the seeds (NaN when missing)
    std::vector<double> spread;      ///< per target: the standard deviation over the seeds
    double objective = 0.0;
    double max_relative_error = 0.0;
    std::string status = "ok", error;
};

/// The search: its state between NLopt's calls of the objective.
class Calibration {
public:
    Calibration(const CalibrationSpec& spec, const fs::path& dir, Farm& farm, const BatchOptions& options, bool resume)
        : spec_(spec), dir_(dir), farm_(farm), options_(options), resume_(resume) {
        for (const CalibrationParameter& p : spec_.parameters) start_unit_.push_back(p.unit(p.start));
    }

    /// Where the search starts, on [0, 1] (NLopt is handed these).
    const std::vector<double>& start_unit() const { return start_unit_; }

    /// The weighted mean of the squared relative errors at u (the parameters on [0, 1]).
    double objective(const std::vector<double>& u) {
        Evaluation e;
        for (std::size_t i = 0; i < u.size(); ++i) {
            // the start is run at the value given, not at its round trip through [0, 1] (10^log10
            // of 5e8 is 499999999.99999994: the first evaluation would not be the stated start)
            const double ui = std::clamp(u[i], 0.0, 1.0);
            e.values.push_back(ui == start_unit_[i] ? spec_.parameters[i].start : spec_.parameters[i].value(ui));
        }
        const int k = static_cast<int>(history_.size()) + 1;
        const EvaluationRuns made = spec_.lab ? run_lab(k, e.values) : run_tests(k, e.values);
        const std::vector<nlohmann::json>& records = made.records;
        runs_ += made.runs;
        reused_runs_ += made.reused;
        for (const nlohmann::json& r : records)
            if (r.at("status") != "ok" && e.status == "ok") {
                e.status = r.at("status");
                e.error = fmt::format("{}: {}", r.value("label", ""), r.value("error", ""));
            }
        if (resolved_.empty() && e.status == "ok") try {
                resolve(records);
            } catch (const ScenarioError& err) {  // NLopt would turn it into "nlopt failure": kept here
                error_ = err.what();
                stop_reason_ = "a target no test gives";
                throw nlopt::forced_stop();
            }
        double sum = 0.0, weights = 0.0;
        for (std::size_t t = 0; t < spec_.targets.size(); ++t) {
            const CalibrationTarget& target = spec_.targets[t];
            std::vector<double> v;
            if (!resolved_.empty())
                for (std::size_t s = 0; s < spec_.seeds.size(); ++s)
                    if (const auto x = seed_value(records, resolved_[t], s)) v.push_back(*x);
            double mean = NAN, sd = NAN;
            if (v.size() == spec_.seeds.size()) {
                mean = 0.0;
                for (double x : v) mean += x / static_cast<double>(v.size());
                double var = 0.0;
                for (double x : v) var += (x - mean) * (x - mean);
                sd = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0;
            }
            e.achieved.push_back(mean);
            e.spread.push_back(sd);
            const double rel = relative_error(mean, target.value);
            // a run that failed, or a property it did not give: far from any target, but finite
            // (the optimiser's model stays defined): as if 10 times off
            const double r = std::isfinite(rel) ? rel : 10.0;
            sum += target.weight * r * r;
            weights += target.weight;
            e.max_relative_error = std::max(e.max_relative_error, std::abs(r));
        }
        e.objective = sum / weights;
        history_.push_back(e);
        if (best_ < 0 || e.objective < history_[best_].objective) best_ = static_cast<int>(history_.size()) - 1;
        fmt::print(stderr, "calibrate: evaluation {} ({} runs{}): objective {:.4g}, largest relative error {:.3g}{}\n", k, runs_,
                   made.reused == made.runs ? ", read back" : made.reused ? fmt::format(", {} read back", made.reused) : "",
                   e.objective, e.max_relative_error, e.status == "ok" ? "" : " (" + e.status + ": " + e.error + ")");
        write_json();
        if (e.status == "ok" && e.max_relative_error <= spec_.tolerance) {
            stop_reason_ = "every target within the tolerance";
            throw nlopt::forced_stop();
        }
        if (stop_requested()) {
            stop_reason_ = "interrupted (Ctrl-C)";
            throw nlopt::forced_stop();
        }
        if (runs_ + spec_.runs_per_evaluation() > spec_.budget) {
            stop_reason_ = fmt::format("budget of {} runs spent", spec_.budget);
            throw nlopt::forced_stop();
        }
        return e.objective;
    }

    /// One evaluation's records: per test, per seed (as `numbers` of a test's properties.json).
    struct EvaluationRuns {
        std::vector<nlohmann::json> records;
        int runs = 0, reused = 0;
    };

    /// Every test with every seed, into eval-NNN/TEST-seed-S. --resume: the runs of an
    /// evaluation made before are read back, not run again. The search is deterministic (the
    /// same seeds, NLopt's steps a function of the values it is given), so it asks again for
    /// the points it asked for before, in the same order.
    EvaluationRuns run_tests(int k, const std::vector<double>& values) {
        std::vector<BatchCase> cases;
        for (const fs::path& test : spec_.tests)
            for (const std::int64_t seed : spec_.seeds) {
                const std::string folder = fmt::format("eval-{:03d}/{}-seed-{}", k, test.stem().string(), seed);
                cases.push_back({test, point_overrides(spec_, values, seed), dir_ / folder, folder});
            }
        const ResumableBatch batch = run_resumable(farm_, cases, options_, resume_);
        return {batch.records, static_cast<int>(cases.size()), static_cast<int>(batch.reused_count())};
    }

    /// The laboratory suite into eval-NNN/ (its samples, then its tests, then lab.json), as one
    /// test "lab" whose record for seed s holds that seed's properties of lab.json (per_seed).
    EvaluationRuns run_lab(int k, const std::vector<double>& values) {
        const fs::path out = dir_ / fmt::format("eval-{:03d}", k);
        LabSuite suite(lab_options(spec_, values), out);
        EvaluationRuns made;
        auto run = [&](const std::vector<BatchCase>& cases) {
            const ResumableBatch batch = run_resumable(farm_, cases, options_, resume_);
            made.runs += static_cast<int>(cases.size());
            made.reused += static_cast<int>(batch.reused_count());
            for (std::size_t i = 0; i < cases.size(); ++i)
                if (batch.records[i].at("status") != "ok") return nlohmann::json(batch.records[i]);
            return nlohmann::json();
        };
        nlohmann::json failed = run(suite.sample_cases());
        if (failed.is_null()) failed = run(suite.test_cases());
        nlohmann::json card;
        if (failed.is_null() && !stop_requested()) card = suite.write_card();
        for (const std::int64_t seed : spec_.seeds) {
            nlohmann::json r = {{"label", fmt::format("eval-{:03d} seed {}", k, seed)}, {"status", "ok"},
                                {"numbers", nlohmann::json::object()}};
            if (!failed.is_null()) {
                r["status"] = failed.at("status");
                r["error"] = fmt::format("{}: {}", failed.value("label", ""), failed.value("error", ""));
            } else if (card.is_null()) {
                r["status"] = "interrupted";
            } else {
                for (const nlohmann::json& p : card.value("per_seed", nlohmann::json::array()))
                    if (p.value("seed", -1) == seed)
                        for (const auto& [name, v] : p.items())
                            if (name != "seed" && v.is_number()) r["numbers"][name] = v;
            }
            made.records.push_back(r);
        }
        return made;
    }

    bool converged() const { return best_ >= 0 && history_[best_].status == "ok" && history_[best_].max_relative_error <= spec_.tolerance; }
    const std::string& error() const { return error_; }
    int reused_runs() const { return reused_runs_; }
    void set_stop_reason(const std::string& why) {
        if (stop_reason_.empty()) stop_reason_ = why;
    }
    /// The optimiser ended on its own (its steps fell below the threshold): what it did not
    /// meet together, it could not, near where it searched.
    void set_settled() { settled_ = true; }

    /// calibration.json: best, achieved, targets, runs, history, and how sure the result is.
    void write_json() const {
        nlohmann::json j = {{"file", fs::absolute(spec_.file).string()}, {"method", spec_.method},
                            {"tolerance", spec_.tolerance}, {"budget", spec_.budget}, {"runs", runs_},
                            {"evaluations", history_.size()}, {"seeds", spec_.seeds}, {"stop_reason", stop_reason_},
                            {"converged", converged()}, {"overrides", spec_.overrides},
                            {"resumed", resume_}, {"runs_read_back", reused_runs_}, {"targets", nlohmann::json::object()},
                            {"weights", nlohmann::json::object()}, {"bounds", nlohmann::json::object()},
                            {"history", nlohmann::json::array()}};
        for (const fs::path& t : spec_.tests) j["tests"].push_back(fs::absolute(t).string());
        if (spec_.lab) {
            j["lab"] = {{"material", spec_.lab->material.empty() ? nlohmann::json(nullptr)
                                                                  : nlohmann::json(fs::absolute(spec_.lab->material).string())},
                        {"tests", nlohmann::json::array()}, {"runs_per_evaluation", spec_.lab->runs}};
            for (const fs::path& t : spec_.lab->tests) j["lab"]["tests"].push_back(fs::absolute(t).string());
        }
        for (const CalibrationTarget& t : spec_.targets) {
            j["targets"][t.name] = t.value;
            j["weights"][t.name] = t.weight;
        }
        for (const CalibrationParameter& p : spec_.parameters)
            j["bounds"][p.key] = {{"min", p.min}, {"max", p.max}, {"scale", p.log ? "log" : "linear"}, {"start", p.start}};
        auto point = [&](const Evaluation& e, std::size_t k) {
            nlohmann::json h = {{"evaluation", k + 1}, {"parameters", nlohmann::json::object()},
                                {"achieved", nlohmann::json::object()}, {"spread", nlohmann::json::object()},
                                {"objective", e.objective}, {"max_relative_error", e.max_relative_error},
                                {"status", e.status}, {"error", e.error}};
            for (std::size_t i = 0; i < spec_.parameters.size(); ++i) h["parameters"][spec_.parameters[i].key] = e.values[i];
            for (std::size_t t = 0; t < spec_.targets.size(); ++t) {
                h["achieved"][spec_.targets[t].name] = std::isfinite(e.achieved[t]) ? nlohmann::json(e.achieved[t]) : nullptr;
                h["spread"][spec_.targets[t].name] = std::isfinite(e.spread[t]) ? nlohmann::json(e.spread[t]) : nullptr;
            }
            return h;
        };
        for (std::size_t k = 0; k < history_.size(); ++k) j["history"].push_back(point(history_[k], k));
        if (best_ >= 0) {
            const nlohmann::json b = point(history_[best_], static_cast<std::size_t>(best_));
            j["best"] = b["parameters"];
            j["achieved"] = b["achieved"];
            j["best_evaluation"] = best_ + 1;
            j["certainty"] = certainty(history_[best_]);
        }
        j["conflicts"] = conflicts();
        if (!error_.empty()) j["error"] = error_;
        write_file_atomically(dir_ / "calibration.json", j.dump(2) + "\n");
    }

private:
    /// Each target's test and number, from the first evaluation that ran: a bare name must be
    /// a number of exactly one test's record; TEST.NAME picks the test.
    void resolve(const std::vector<nlohmann::json>& records) {
        std::vector<Resolved> found;
        for (const CalibrationTarget& target : spec_.targets) {
            const std::vector<TestNumber> hits = numbers_named(records, target.name);
            auto fail = [&](const std::string& why) {
                throw ScenarioError(spec_.file.string(), target.line, "calibrate.targets." + target.name, why);
            };
            if (hits.size() > 1) fail(fmt::format("given by several tests: name one as TEST.{}", target.name));
            if (hits.size() == 1) {
                found.push_back({hits.front(), std::nullopt});
                continue;
            }
            if (auto ratio = resolve_ratio(records, target.name)) {
                found.push_back(*ratio);
                continue;
            }
            std::string known;
            for (std::size_t t = 0; t < test_count(); ++t)
                for (const auto& [name, value] : records[t * spec_.seeds.size()].at("numbers").items())
                    if (name.find('.') == std::string::npos) known += (known.empty() ? "" : ", ") + test_name(t) + "." + name;
            fail(fmt::format("no test gives this property, nor both numbers of a ratio A_over_B (they give: {})", known));
        }
        resolved_ = found;
    }

    /// The tests whose records an evaluation gives: the laboratory suite is one, "lab".
    std::size_t test_count() const { return spec_.lab ? 1 : spec_.tests.size(); }
    std::string test_name(std::size_t t) const { return spec_.lab ? "lab" : spec_.tests[t].stem().string(); }

    /// The tests' numbers that `name` names (NAME, or TEST.NAME), from the first seed's records.
    std::vector<TestNumber> numbers_named(const std::vector<nlohmann::json>& records, const std::string& name) const {
        std::vector<TestNumber> hits;
        for (std::size_t t = 0; t < test_count(); ++t) {
            const std::string stem = test_name(t);
            for (const auto& [n, value] : records[t * spec_.seeds.size()].at("numbers").items())
                if (n == name || stem + "." + n == name) hits.push_back({t, n});
        }
        return hits;
    }

    /// The one test that gives `name`, if exactly one does.
    std::optional<TestNumber> find_number(const std::vector<nlohmann::json>& records, const std::string& name) const {
        const std::vector<TestNumber> hits = numbers_named(records, name);
        return hits.size() == 1 ? std::optional(hits.front()) : std::nullopt;
    }

    /// A_over_B (ucs_over_tensile_strength, brazilian.tensile_strength_over_ucs.E50 ...): the
    /// first split at an "_over_" whose two sides each one test gives.
    std::optional<Resolved> resolve_ratio(const std::vector<nlohmann::json>& records, const std::string& name) const {
        const std::string over = "_over_";
        for (std::size_t at = name.find(over); at != std::string::npos; at = name.find(over, at + 1)) {
            const auto a = find_number(records, name.substr(0, at));
            const auto b = find_number(records, name.substr(at + over.size()));
            if (a && b) return Resolved{*a, *b};
        }
        return std::nullopt;
    }

    /// A target's value in seed s's runs: the number, or the ratio of its two; none where a
    /// number is missing.
    std::optional<double> seed_value(const std::vector<nlohmann::json>& records, const Resolved& r, std::size_t s) const {
        auto get = [&](const TestNumber& n) -> std::optional<double> {
            const nlohmann::json& numbers = records[n.test * spec_.seeds.size() + s].at("numbers");
            if (!numbers.contains(n.number) || !numbers[n.number].is_number()) return std::nullopt;
            return numbers[n.number].get<double>();
        };
        const auto a = get(r.number);
        if (!a || !r.denominator) return a;
        const auto b = get(*r.denominator);
        if (!b) return std::nullopt;
        return *a / *b;
    }

    /// Targets out of reach and pairs that fight, over the evaluations made (target_conflicts).
    nlohmann::json conflicts() const {
        std::vector<std::string> names;
        for (const CalibrationTarget& t : spec_.targets) names.push_back(t.name);
        std::vector<EvaluatedErrors> errors;
        for (std::size_t k = 0; k < history_.size(); ++k) {
            EvaluatedErrors e{static_cast<int>(k) + 1, {}};
            for (std::size_t t = 0; t < spec_.targets.size(); ++t)
                e.relative.push_back(history_[k].status == "ok" ? relative_error(history_[k].achieved[t], spec_.targets[t].value)
                                                                : NAN);
            errors.push_back(e);
        }
        return target_conflicts(names, spec_.tolerance, errors, settled_);
    }

    /// How sure the best point is, per target: the relative error, the sample noise (the
    /// spread over the seeds, relative) and whether the target lies within the tolerance by
    /// more than twice the standard error of the mean.
    nlohmann::json certainty(const Evaluation& e) const {
        nlohmann::json c = nlohmann::json::object();
        const double n = static_cast<double>(spec_.seeds.size());
        bool sure = e.status == "ok", noisy = false;
        for (std::size_t t = 0; t < spec_.targets.size(); ++t) {
            const double target = spec_.targets[t].value;
            const double rel = relative_error(e.achieved[t], target);
            const double noise = e.spread[t] / std::abs(target);
            const double standard_error = noise / std::sqrt(n);
            const bool within = std::abs(rel) <= spec_.tolerance;
            const bool beyond_noise = std::abs(rel) + 2.0 * standard_error <= spec_.tolerance;
            sure = sure && beyond_noise;
            noisy = noisy || noise > spec_.tolerance;
            c[spec_.targets[t].name] = {{"relative_error", std::isfinite(rel) ? nlohmann::json(rel) : nullptr},
                                        {"relative_noise", std::isfinite(noise) ? nlohmann::json(noise) : nullptr},
                                        {"within_tolerance", within}, {"within_tolerance_beyond_noise", beyond_noise}};
        }
        std::string summary;
        if (spec_.seeds.size() < 2)
            summary = "one seed per evaluation: the sample noise was not measured; the result holds for this sample "
                      "(add seeds = [1, 2, 3] to measure it)";
        else if (sure)
            summary = fmt::format("every target within the tolerance by more than twice the standard error of the mean "
                                  "over {} seeds", spec_.seeds.size());
        else
            summary = fmt::format("not every target is within the tolerance beyond twice the standard error over {} seeds",
                                  spec_.seeds.size());
        if (noisy) summary += "; the sample noise of some property exceeds the tolerance: a tighter fit is not meaningful";
        return {{"summary", summary}, {"targets", c}, {"sure", sure && spec_.seeds.size() >= 2}};
    }

    const CalibrationSpec& spec_;
    fs::path dir_;
    Farm& farm_;
    BatchOptions options_;
    std::vector<double> start_unit_;
    bool resume_ = false;
    bool settled_ = false;
    int reused_runs_ = 0;
    std::vector<Evaluation> history_;
    std::vector<Resolved> resolved_;
    int best_ = -1;
    int runs_ = 0;
    std::string stop_reason_, error_;
};

/// The entries of a table of tables or numbers, in name order, with the reader of each.
std::vector<std::string> table_keys(const toml::table& root, const std::string& key) {
    std::vector<std::string> keys;
    if (const toml::table* t = root["calibrate"][key].as_table())
        for (const auto& [k, v] : *t) keys.emplace_back(k.str());
    return keys;
}

/// `lab = {material = "CARD", tests = ["ucs", "brazilian", ...]}`: a test is a name of the
/// shipped suite (experiments/lab/NAME.toml under source_dir) or a file relative to `file`.
CalibrationLab read_lab(TableReader& cal, const fs::path& file, const fs::path& source_dir) {
    auto lab = cal.table("lab");
    if (!lab) cal.fail("lab", "expected a table: lab = {material = \"materials/CARD.toml\", tests = [\"ucs\", \"brazilian\"]}");
    if (source_dir.empty()) cal.fail("lab", "the laboratory suite's folder is not known here (experiments/lab/)");
    CalibrationLab out;
    const std::vector<fs::path> shipped = lab_experiments(source_dir);
    out.prepare = source_dir / "experiments" / "lab" / "prepare.toml";
    if (lab->has("material")) {
        out.material = file.parent_path() / lab->string("material", "");
        if (const std::string why = input::not_a_regular_file(out.material); !why.empty())
            lab->fail("material", fmt::format("expected a material card relative to {}: {}: {}", file.string(), out.material.string(), why));
    }
    std::vector<std::string> names;
    if (lab->has("tests")) names = lab->strings("tests");
    if (names.empty() && lab->has("tests")) lab->fail("tests", "expected at least one test");
    if (names.empty()) out.tests = shipped;
    for (const std::string& name : names) {
        if (name.size() > 5 && name.substr(name.size() - 5) == ".toml") {
            const fs::path p = file.parent_path() / name;
            if (const std::string why = input::not_a_regular_file(p); !why.empty())
                lab->fail("tests", fmt::format("expected a test file relative to {}: {}: {}", file.string(), p.string(), why));
            out.tests.push_back(p);
            continue;
        }
        try {
            out.tests.push_back(pick_experiments(shipped, name).front());
        } catch (const std::invalid_argument& e) {
            lab->fail("tests", fmt::format("{}, or a file NAME.toml", std::string(e.what()).substr(std::string("--only: ").size())));
        }
    }
    lab->finish();
    return out;
}

}  // namespace

CalibrationSpec read_calibration(const fs::path& file, const std::vector<std::string>& overrides, const fs::path& source_dir) {
    CalibrationSpec spec;
    spec.file = file;
    spec.overrides = overrides;
    const std::string fname = file.string();
    toml::table root = scenario_detail::parse_toml_file(file);
    // --set calibrate.KEY=VALUE: a key of this file's table only (a key of a test is set in the
    // test, or fitted as a parameter); anything else would be read by no one, silently
    for (const std::string& o : overrides) {
        if (o.rfind("calibrate.", 0) != 0)
            throw ScenarioError(fname, 0, "--set " + o,
                                "expected calibrate.KEY=VALUE (e.g. calibrate.targets.ucs=2.0e6): a calibration's --set "
                                "changes its [calibrate] table");
        scenario_detail::apply_override(root, o, fname);
    }
    const toml::table* table = root["calibrate"].as_table();
    if (!table) throw ScenarioError(fname, 0, "calibrate", "missing: a [calibrate] table with tests, parameters and targets");
    TableReader cal(*table, "calibrate", fname);
    if (cal.has("lab")) {
        if (cal.has("tests")) cal.fail("tests", "expected tests or lab, not both: lab runs the laboratory suite's own tests");
        spec.lab = read_lab(cal, file, source_dir);
    }
    for (const std::string& t : cal.has("lab") ? std::vector<std::string>{} : cal.strings("tests")) {
        const fs::path p = file.parent_path() / t;
        if (const std::string why = input::not_a_regular_file(p); !why.empty())
            cal.fail("tests", fmt::format("expected scenario files relative to {}: {}: {}", fname, p.string(), why));
        spec.tests.push_back(p);
    }
    if (spec.tests.empty() && !spec.lab)
        cal.fail("tests", "missing: expected an array of test scenario files, e.g. [\"ucs.toml\"], or lab = {material = \"CARD\"}");
    for (std::size_t i = 0; i < spec.tests.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (spec.tests[i].stem() == spec.tests[j].stem())
                cal.fail("tests", fmt::format("two tests named {}: each needs its own name (its folder)", spec.tests[i].stem().string()));

    auto parameters = cal.table("parameters");
    if (!parameters) cal.fail("parameters", "missing: expected parameters.\"KEY\" = {min = A, max = B, scale = \"log\"}");
    for (const std::string& key : table_keys(root, "parameters")) {
        auto p = parameters->table(key);
        CalibrationParameter c;
        c.key = key;
        c.line = parameters->line_of(key);
        c.log = p->string("scale", "linear", {"linear", "log"}) == "log";
        const Range range = c.log ? Range::positive("") : Range::any("");
        c.min = p->required_number("min", range);
        c.max = p->required_number("max", range);
        if (!(c.max > c.min)) p->fail("max", fmt::format("expected a number > min = {:g}, got {:g}", c.min, c.max));
        c.start = p->number("start", c.value(0.5), Range::closed(c.min, c.max, ""));
        p->finish();
        spec.parameters.push_back(c);
    }
    if (spec.parameters.empty()) cal.fail("parameters", "expected at least one parameter to fit");
    parameters->finish();

    auto targets = cal.table("targets");
    if (!targets) cal.fail("targets", "missing: expected targets = {NAME = value, ...} with names of properties.json");
    for (const std::string& name : table_keys(root, "targets")) {
        CalibrationTarget t;
        t.name = name;
        t.line = targets->line_of(name);
        t.value = targets->required_number(name, Range::any(""));
        if (t.value == 0.0) targets->fail(name, "expected a non-zero number (errors are relative to it)");
        spec.targets.push_back(t);
    }
    if (spec.targets.empty()) cal.fail("targets", "expected at least one target");
    targets->finish();
    if (auto weights = cal.table("weights")) {
        double total = 0.0;
        for (CalibrationTarget& t : spec.targets) {
            t.weight = weights->number(t.name, 1.0, Range::non_negative(""));
            total += t.weight;
        }
        weights->finish();  // a weight for no target is an unknown key
        if (!(total > 0.0)) cal.fail("weights", "expected weights that are not all zero");
    }
    spec.tolerance = cal.number("tolerance", 0.03, {0.0, 1.0, true, true, "(relative)"});
    if (cal.has("seeds")) {
        spec.seeds.clear();
        for (const double s : cal.numbers("seeds", Range::closed(0.0, 9.0e15, "")))
            if (s != std::floor(s)) cal.fail("seeds", "expected an array of integers (the scenario's seed)");
            else spec.seeds.push_back(static_cast<std::int64_t>(s));
        if (spec.seeds.empty()) cal.fail("seeds", "expected at least one seed");
        // a seed twice ran both copies into one folder at once and reported their spread,
        // zero, as the certainty over two seeds
        for (std::size_t k = 0; k < spec.seeds.size(); ++k)
            for (std::size_t j = 0; j < k; ++j)
                if (spec.seeds[j] == spec.seeds[k])
                    cal.fail("seeds", fmt::format("expected distinct seeds, got {} twice", spec.seeds[k]));
    }
    if (spec.lab)
        for (const std::int64_t s : spec.seeds)
            if (s > 2147483647) cal.fail("seeds", fmt::format("expected seeds up to 2147483647 with lab (a sample's seed), got {}", s));
    std::vector<double> start;
    for (const CalibrationParameter& p : spec.parameters) start.push_back(p.start);
    if (spec.lab) try {  // the suite at the start: a bad card or a key no test has is found now
            spec.lab->runs = static_cast<int>(LabSuite(lab_options(spec, start), fs::path("unused")).run_count());
        } catch (const ScenarioError& e) {
            cal.fail("lab", fmt::format("the laboratory suite with the parameters at their start: {}", e.what()));
        }
    spec.budget = static_cast<int>(cal.integer("budget", 100, spec.runs_per_evaluation(), 1000000));
    spec.method = cal.string("method", "bobyqa", kMethods);
    cal.finish();
    // the tests with the parameters at their start: a key a test lacks is found now
    for (const fs::path& test : spec.tests) try {
            load_scenario(test, point_overrides(spec, start, spec.seeds.front()));
        } catch (const ScenarioError& e) {
            cal.fail("tests", fmt::format("{} with the parameters at their start: {}", test.string(), e.what()));
        }
    return spec;
}

int calibrate_command(const CalibrateRequest& request, const BatchOptions& options, const fs::path& source_dir) {
    const fs::path& file = request.file;
    std::optional<Farm> farm;
    CalibrationSpec spec;
    if (const auto done = start_farmed_command(farm, [&] { spec = read_calibration(file, request.overrides, source_dir); }, options))
        return *done;
    const fs::path dir = request.out.empty() ? fs::path("out") / ("calibrate-" + file.stem().string()) : request.out;
    if (request.resume && !fs::is_regular_file(dir / "calibration.json")) {
        fmt::print(stderr, "error: --resume {}: no calibration.json there to resume (run without --resume to start one)\n",
                   dir.string());
        return 2;
    }
    std::optional<OutputDirLock> lock;  // a second calibration into this folder is refused
    if (!claim_output_dir(dir, lock)) return 2;
    install_interrupt_handler();
    const auto t0 = std::chrono::steady_clock::now();
    Calibration search(spec, dir, *farm, options, request.resume);
    std::vector<double> u = search.start_unit();
    nlopt::opt opt(algorithm_of(spec.method), static_cast<unsigned>(u.size()));
    opt.set_lower_bounds(0.0);
    opt.set_upper_bounds(1.0);
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) { return static_cast<Calibration*>(data)->objective(x); },
        &search);
    opt.set_maxeval(spec.budget / spec.runs_per_evaluation());
    opt.set_initial_step(0.25);  // a quarter of each range (on its scale): the first moves are bold
    opt.set_xtol_abs(1e-4);      // a step of 1e-4 of a range no longer changes a property measurably
    int status = 0;
    try {
        double f = 0.0;
        const nlopt::result r = opt.optimize(u, f);
        search.set_stop_reason(r == nlopt::MAXEVAL_REACHED ? "budget spent" : "the optimiser converged (steps below 1e-4 of each range)");
        if (r != nlopt::MAXEVAL_REACHED) search.set_settled();
    } catch (const nlopt::forced_stop&) {
        if (!search.error().empty()) {  // a target no test gives: bad input
            fmt::print(stderr, "error: {}\n", search.error());
            status = 2;
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: the optimiser stopped: {}\n", e.what());
        search.set_stop_reason(std::string("optimiser: ") + e.what());
        status = 1;
    }
    try {
        search.write_json();
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 1;
    }
    if (status == 2) return 2;
    // the report: convergence and the achieved-against-target table (no shell: src/run/farm/spawn.cpp)
    const fs::path script = source_dir / "report" / "make_calibration_report.py";
    try {
        if (const int rc = run_program({python_program(), script.string(), dir.string()}); rc != 0) {
            fmt::print(stderr, "error: the report could not be made ({} exited with {})\n", script.string(), rc);
            status = 1;
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: the report could not be made ({})\n", e.what());
        status = 1;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!search.converged() && status == 0) {
        // the targets that cannot be met together, said where the user looks first
        const nlohmann::json conflicts = read_json_or_empty(dir / "calibration.json").value("conflicts", nlohmann::json::object());
        if (conflicts.contains("summary")) fmt::print(stderr, "calibrate: {}\n", conflicts["summary"].get<std::string>());
    }
    fmt::print("calibrate: {}{}; {:.1f} s; results: {}, report: {}\n", search.converged() ? "every target reached" : "not converged",
               search.reused_runs() ? fmt::format(" ({} runs read back)", search.reused_runs()) : "", wall,
               (dir / "calibration.json").string(), (dir / "index.html").string());
    if (stop_requested()) return 130;
    return status ? status : search.converged() ? 0 : 1;
}

}  // namespace dembond
