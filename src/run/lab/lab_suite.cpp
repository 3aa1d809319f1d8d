// `dembond lab` as one suite on one cement (include/dembond/lab_suite.hpp, docs/lab.md §6).
#include "dembond/lab_suite.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <regex>
#include <toml++/toml.h>

#include "dembond/lab_card.hpp"
#include "dembond/output.hpp"
#include "output/json_text.hpp"
#include "run/study/json_file.hpp"
#include "scenario/input_files.hpp"

namespace dembond {

namespace fs = std::filesystem;

namespace {

bool bare_key(const std::string& k) {
    return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; });
}

/// A TOML value written on one line, as `--set` reads it.
std::string inline_toml(const toml::node& n) {
    if (const toml::table* t = n.as_table()) {
        std::string s = "{";
        for (const auto& [key, value] : *t) {
            const std::string k(key.str());
            s += (s.size() > 1 ? ", " : "") + (bare_key(k) ? k : nlohmann::json(k).dump()) + " = " + inline_toml(value);
        }
        return s + "}";
    }
    if (const toml::array* a = n.as_array()) {
        std::string s = "[";
        for (const toml::node& v : *a) s += (s.size() > 1 ? ", " : "") + inline_toml(v);
        return s + "]";
    }
    if (const auto* v = n.as_string()) return nlohmann::json(v->get()).dump();  // JSON's escapes are TOML's
    if (const auto* v = n.as_integer()) return std::to_string(v->get());
    if (const auto* v = n.as_floating_point()) {
        const double x = v->get();
        return std::isnan(x) ? "nan" : std::isinf(x) ? (x > 0 ? "inf" : "-inf") : fmt::format("{:.17g}", x);
    }
    if (const auto* v = n.as_boolean()) return v->get() ? "true" : "false";
    throw std::invalid_argument("a date or time is no scenario value");
}

/// The periodic cell [Lx, Ly] a run's final_packing.csv names in its notes.
std::optional<Vec2> cell_of(const fs::path& packing) {
    std::ifstream in(packing);
    static const std::regex note(R"(^# periodic cell \[([^,\]]+), ([^\]]+)\])");
    std::smatch m;
    for (std::string line; std::getline(in, line) && line.rfind('#', 0) == 0;)
        if (std::regex_search(line, m, note)) return Vec2{std::stod(m[1].str()), std::stod(m[2].str())};
    return std::nullopt;
}

std::string number(double v) { return fmt::format("{:.17g}", v); }

}  // namespace

std::vector<std::string> LabSuite::card_overrides(const fs::path& card, const std::vector<std::string>& tables) {
    const std::string text = input::read_regular_file(card, 1 << 20);
    input::require_utf8(text, card.string());
    toml::table root;
    try {
        root = toml::parse(text, card.string());
    } catch (const toml::parse_error& e) {
        throw ScenarioError(card.string(), static_cast<int>(e.source().begin.line), "", std::string(e.description()));
    }
    std::vector<std::string> sets;
    for (const std::string& name : tables)
        if (const toml::table* t = root[name].as_table())
            for (const auto& [key, value] : *t) sets.push_back(name + "." + std::string(key.str()) + "=" + inline_toml(value));
    return sets;
}

namespace {

/// Those of `sets` ("table.key=value") whose table is one of `tables`.
std::vector<std::string> of_tables(const std::vector<std::string>& sets, const std::vector<std::string>& tables) {
    std::vector<std::string> picked;
    for (const std::string& s : sets)
        for (const std::string& t : tables)
            if (s.rfind(t + ".", 0) == 0) picked.push_back(s);
    return picked;
}

}  // namespace

LabSuite::LabSuite(LabSuiteOptions options, fs::path out) : options_(std::move(options)), out_(std::move(out)) {
    const bool card = !options_.material.empty();
    if (card) prepare_overrides_ = card_overrides(options_.material, {"packing", "material"});
    for (const std::string& s : of_tables(options_.overrides, {"packing", "material"})) prepare_overrides_.push_back(s);
    for (const fs::path& file : options_.tests) {
        Test t;
        t.file = file;
        // a cut specimen is cut from the stored sample's twin: the card's [packing] makes that
        // sample, not the specimen
        const Scenario plain = load_scenario(file);
        t.cut = plain.packing.kind == PackingSpec::Kind::file;
        const std::vector<std::string> tables = t.cut ? std::vector<std::string>{"material", "bonding"}
                                                      : std::vector<std::string>{"packing", "material", "bonding"};
        if (card) t.overrides = card_overrides(options_.material, tables);
        for (const std::string& s : of_tables(options_.overrides, tables)) t.overrides.push_back(s);
        t.scenario = load_scenario(file, t.overrides);
        if (t.scenario.lab.test == LabSpec::Test::none)
            throw ScenarioError(file.string(), 0, "lab", "not a laboratory test: give it a [lab] table (test, loading_stage)");
        if (t.cut) {
            const std::optional<Vec2> cell = cell_of(t.scenario.packing.file);
            if (!cell)
                throw ScenarioError(file.string(), t.scenario.packing.crop.line, "packing.file",
                                    fmt::format("{} names no periodic cell in its notes: the suite prepares a sample of the "
                                                "same shape for every seed (a run's final_packing.csv has the note)",
                                                t.scenario.packing.file.string()));
            t.stored_cell = *cell;
            t.aspect = cell->x / cell->y;
        }
        for (int seed : seeds_of(t))
            if (std::find(seeds_.begin(), seeds_.end(), seed) == seeds_.end()) seeds_.push_back(seed);
        tests_.push_back(std::move(t));
    }
    // the preparation as the cut tests will run it (a bad card fails here, before anything runs)
    if (std::any_of(tests_.begin(), tests_.end(), [](const Test& t) { return t.cut; })) load_scenario(options_.prepare, prepare_overrides_);
}

std::vector<int> LabSuite::seeds_of(const Test& t) const {
    if (!options_.seeds.empty()) return options_.seeds;
    if (!t.scenario.lab.seeds.empty()) return t.scenario.lab.seeds;
    return {static_cast<int>(t.scenario.seed)};
}

std::size_t LabSuite::run_count() const {
    std::size_t n = sample_cases().size();
    for (const Test& t : tests_) n += seeds_of(t).size();
    return n;
}

std::string LabSuite::shape_name(double aspect) const { return fmt::format("aspect-{:g}", aspect); }

fs::path LabSuite::sample_dir(double aspect, int seed) const {
    return out_ / "samples" / fmt::format("{}-seed{}", shape_name(aspect), seed);
}

std::vector<BatchCase> LabSuite::sample_cases() const {
    std::vector<BatchCase> cases;
    for (const Test& t : tests_) {
        if (!t.cut) continue;
        for (int seed : seeds_of(t)) {
            const fs::path dir = sample_dir(t.aspect, seed);
            if (std::any_of(cases.begin(), cases.end(), [&](const BatchCase& c) { return c.dir == dir; })) continue;
            std::vector<std::string> sets = prepare_overrides_;
            sets.push_back(fmt::format("seed={}", seed));
            sets.push_back("packing.aspect=" + number(t.aspect));
            cases.push_back({options_.prepare, sets, dir, fmt::format("sample-{}-seed{}", shape_name(t.aspect), seed)});
        }
    }
    return cases;
}

std::vector<BatchCase> LabSuite::test_cases() const {
    std::vector<BatchCase> cases;
    for (const Test& t : tests_) {
        const std::string name = t.file.stem().string();
        for (int seed : seeds_of(t)) {
            std::vector<std::string> sets = t.overrides;
            sets.push_back(fmt::format("seed={}", seed));
            if (t.cut) {
                // the seed's sample, cut with the stored test's margins from its edges
                const fs::path packing = sample_dir(t.aspect, seed) / "final_packing.csv";
                const std::optional<Vec2> cell = cell_of(packing);
                if (!cell) throw std::runtime_error(fmt::format("the sample {} was not made", packing.string()));
                const PackingSpec::Crop& c = t.scenario.packing.crop;
                const Vec2 grow = *cell - t.stored_cell;
                std::string crop;
                if (c.shape == PackingSpec::Crop::Shape::none)  // the whole periodic sample, in its own cell
                    sets.push_back(fmt::format("packing.cell=[{}, {}]", number(cell->x), number(cell->y)));
                else if (c.shape == PackingSpec::Crop::Shape::rectangle)
                    crop = fmt::format("{{shape = \"rectangle\", xmin = {}, xmax = {}, ymin = {}, ymax = {}}}", number(c.xmin),
                                       number(c.xmax + grow.x), number(c.ymin), number(c.ymax + grow.y));
                else
                    crop = fmt::format("{{shape = \"disk\", centre = [{}, {}], radius = {}, flats = {}}}", number(c.centre.x + 0.5 * grow.x),
                                       number(c.centre.y + 0.5 * grow.y), number(c.radius + 0.5 * std::min(grow.x, grow.y)),
                                       number(c.flats));
                sets.push_back("packing.file=" + nlohmann::json(fs::absolute(packing).string()).dump());
                if (!crop.empty()) sets.push_back("packing.crop=" + crop);
            }
            cases.push_back({t.file, sets, out_ / fmt::format("seed-{}", seed) / name, fmt::format("{}-seed{}", name, seed)});
        }
    }
    return cases;
}

nlohmann::json LabSuite::write_card() const {
    std::vector<lab::SuiteSeed> seeds;
    for (int seed : seeds_) {
        lab::SuiteSeed s;
        s.seed = seed;
        for (const Test& t : tests_) {
            const std::vector<int> own = seeds_of(t);
            if (std::find(own.begin(), own.end(), seed) == own.end()) continue;
            const nlohmann::json p = read_json_or_empty(out_ / fmt::format("seed-{}", seed) / t.file.stem() / "properties.json");
            nlohmann::json* slot = nullptr;
            switch (t.scenario.lab.test) {
                case LabSpec::Test::biaxial: slot = &s.biaxial; break;
                case LabSpec::Test::ucs: slot = &s.ucs; break;
                case LabSpec::Test::brazilian: slot = &s.brazilian; break;
                case LabSpec::Test::direct_tension: slot = &s.tension; break;
                case LabSpec::Test::none: break;
            }
            if (slot && slot->is_null()) *slot = p;  // the first test of each kind
        }
        seeds.push_back(s);
    }
    nlohmann::json card = lab::material_card(seeds);
    // the files as seen from where the suite ran (the shipped ones: experiments/lab/...), and
    // absolute when they lie outside it (a path climbing out with ../ named another folder's tree)
    auto shown = [](const fs::path& p) {
        const fs::path absolute = fs::absolute(p).lexically_normal();
        const fs::path relative = absolute.lexically_proximate(fs::current_path());
        const bool inside = !relative.empty() && relative.is_relative() && *relative.begin() != "..";
        return (inside ? relative : absolute).generic_string();
    };
    card["files"] = nlohmann::json::array();
    for (const Test& t : tests_) card["files"].push_back(shown(t.file));
    if (!options_.material.empty()) card["material"] = shown(options_.material);
    // the micro-parameters, as the first test ran them
    if (!tests_.empty() && !seeds_.empty()) {
        const nlohmann::json summary = read_json_or_empty(out_ / fmt::format("seed-{}", seeds_.front()) / tests_.front().file.stem() / "summary.json");
        if (summary.contains("parameters")) card["micro_parameters"] = summary["parameters"];
    }
    write_file_atomically(out_ / "lab.json", json_text(card));
    return card;
}

}  // namespace dembond
