// The documentation agrees with the code: every literal default in docs/scenario.md's key
// tables is the value the structs default to and the value the reader gives a key left out;
// every series column of docs/output-format.md's table has the unit of the column table
// (include/dembond/columns.hpp), and every column of that table is documented.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "dembond/columns.hpp"
#include "dembond/laws.hpp"
#include "dembond/scenario.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

/// A row of a markdown key table: the backquoted names of its first cell and its cells.
struct DocRow {
    std::string section;  ///< "time", "material", ...; "" at the top level
    std::vector<std::string> keys;
    std::vector<std::string> cells;
    int line = 0;
};

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(' '), b = s.find_last_not_of(' ');
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& s, const std::string& by) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t at; (at = s.find(by, start)) != std::string::npos; start = at + by.size())
        parts.push_back(trim(s.substr(start, at - start)));
    parts.push_back(trim(s.substr(start)));
    return parts;
}

// (plain string scanning, not <regex>: libstdc++'s regex warns under the sanitizer build)
std::vector<std::string> backquoted(const std::string& cell) {
    std::vector<std::string> names;
    for (std::size_t open = cell.find('`'); open != std::string::npos;) {
        const std::size_t close = cell.find('`', open + 1);
        if (close == std::string::npos) break;
        if (close > open + 1) names.push_back(cell.substr(open + 1, close - open - 1));
        open = cell.find('`', close + 1);
    }
    return names;
}

/// The table name of a heading "## `[name]` ..." or "## `[[name]]` ...", else "".
std::string section_of(const std::string& line) {
    std::size_t k = 4;
    if (line.rfind("## `", 0) != 0 || k >= line.size() || line[k] != '[') return "";
    while (k < line.size() && line[k] == '[') ++k;
    const std::size_t start = k;
    while (k < line.size() && ((line[k] >= 'a' && line[k] <= 'z') || line[k] == '_')) ++k;
    if (k == start || k >= line.size() || line[k] != ']') return "";
    const std::string name = line.substr(start, k - start);
    while (k < line.size() && line[k] == ']') ++k;
    return k < line.size() && line[k] == '`' ? name : "";
}

/// The rows of every table whose header's first two cells are `first` and `second`.
std::vector<DocRow> table_rows(const std::string& doc, const std::string& first, const std::string& second) {
    std::vector<DocRow> rows;
    std::istringstream in(testing::read_text(std::filesystem::path(DEMBOND_SOURCE_DIR) / "docs" / doc));
    std::string line, section;
    bool in_table = false;
    for (int number = 1; std::getline(in, line); ++number) {
        if (line.rfind("## ", 0) == 0) section = section_of(line);
        if (line.rfind("|", 0) != 0) {
            in_table = false;
            continue;
        }
        std::vector<std::string> cells = split(line.substr(1, line.size() - 2), "|");
        if (cells.size() >= 2 && cells[0] == first && cells[1] == second) {
            in_table = true;
            continue;
        }
        if (!in_table || cells[0].rfind("---", 0) == 0) continue;
        rows.push_back({section, backquoted(cells[0]), cells, number});
    }
    return rows;
}

/// A literal default: a number, true/false or inf; nothing for a formula ("kn/2"), a name or "-".
std::optional<double> literal(const std::string& text) {
    if (text == "true") return 1.0;
    if (text == "false") return 0.0;
    if (text == "inf") return INFINITY;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0') return std::nullopt;
    return v;
}

using Accessor = std::function<double(const Scenario&)>;

/// The number (or flag) `p` of `owner`, as a double.
template <class Owner>
double value_of(const ParameterSpec<Owner>& p, const Owner& owner) {
    return p.number ? owner.*p.number : double(owner.*p.flag);
}

/// The declared parameters of `specs` that are numbers or flags with a literal default (not
/// "kn/2"), under SECTION.KEY.
template <class Owner, class Get>
void add_declared(std::map<std::string, Accessor>& a, const char* section, std::span<const ParameterSpec<Owner>> specs,
                  Get owner_of) {
    for (const ParameterSpec<Owner>& p : specs)
        if ((p.number || p.flag) && !p.default_doc)
            a[std::string(section) + "." + p.key] = [&p, owner_of](const Scenario& s) { return value_of(p, owner_of(s)); };
}

/// The scenario value behind each documented key with a literal default: the laws' parameters
/// from their declarations (include/dembond/laws.hpp), the other keys by hand.
const std::map<std::string, Accessor>& accessors() {
    static const std::map<std::string, Accessor> a = [] {
        std::map<std::string, Accessor> a = {
            {"seed", [](const Scenario& s) { return double(s.seed); }},
            {"time.dt", [](const Scenario& s) { return s.dt; }},
            {"time.safety", [](const Scenario& s) { return s.dt_safety; }},
            {"time.force", [](const Scenario& s) { return double(s.dt_force); }},
            {"lab.residual_strain", [](const Scenario& s) { return s.lab.residual_strain; }},
            {"bonding.gap_ratio", [](const Scenario& s) { return s.bonding.gap_ratio; }},
            {"bonding.min_delta", [](const Scenario& s) { return s.bonding.min_delta; }},
            {"bonding.alpha", [](const Scenario& s) { return s.bonding.alpha.min; }},
            {"bonding.initial_crack", [](const Scenario& s) { return s.bonding.initial_crack.min; }},
            {"output.every", [](const Scenario& s) { return double(s.output.series_every); }},
            {"output.snapshots", [](const Scenario& s) { return double(s.output.snapshots); }},
            {"output.snapshot_every", [](const Scenario& s) { return double(s.output.snapshot_every); }},
            {"output.checkpoint_every", [](const Scenario& s) { return double(s.output.checkpoint_every); }},
        };
        for (const MaterialParameters& table : material_parameters())
            add_declared(a, "material", table.parameters, [](const Scenario& s) -> const DiskMaterial& { return s.material; });
        for_each_bond_law([&]<class Law>(std::type_identity<Law>) {
            add_declared(a, "bonding", Law::parameters(),
                         [](const Scenario& s) { return law_or_defaults<Law>(s.bonding.material); });
        });
        add_declared(a, "bonding", BondMaterial::parameters(),
                     [](const Scenario& s) -> const BondMaterial& { return s.bonding.material; });
        return a;
    }();
    return a;
}

// Documented defaults that depend on the rest of the file, so that no single struct value
// can hold them (the reason for each).
const std::set<std::string> kConditional = {
    "bonding.enabled",  // true inside a [bonding] table unless a stage cements (`bond = true`); no table: no bonds
};

TEST(DocumentedDefaults, ScenarioKeyTablesMatchTheStructsAndTheReader) {
    // the fewest keys a scenario needs, with a [bonding] table that sets nothing else
    const auto dir = testing::fresh_dir("documented-defaults");
    const auto file = dir / "minimal.toml";
    testing::write_text(file, "[packing]\ngenerator = \"hex\"\nnx = 4\nny = 4\nspacing = 2e-3\nradius = 1e-3\n"
                              "[bonding]\nmodel = \"trent\"\n[[stage]]\nname = \"a\"\nsteps = 1\n");
    const Scenario read = load_scenario(file);
    // the same with the linear bond, whose keys the Trent material above does not keep
    const auto linear_file = dir / "minimal-linear.toml";
    testing::write_text(linear_file, "[packing]\ngenerator = \"hex\"\nnx = 4\nny = 4\nspacing = 2e-3\nradius = 1e-3\n"
                                     "[bonding]\nmodel = \"linear\"\n[[stage]]\nname = \"a\"\nsteps = 1\n");
    const Scenario read_linear = load_scenario(linear_file);
    const Scenario constructed;
    std::set<std::string> documented;
    for (const DocRow& row : table_rows("scenario.md", "key", "default")) {
        const std::vector<std::string> defaults =
            row.keys.size() > 1 ? split(row.cells[1], ", ") : std::vector<std::string>{row.cells[1]};
        ASSERT_EQ(defaults.size(), row.keys.size()) << "docs/scenario.md:" << row.line;
        for (std::size_t k = 0; k < row.keys.size(); ++k) {
            const std::string key = row.section.empty() ? row.keys[k] : row.section + "." + row.keys[k];
            const std::optional<double> value = literal(defaults[k]);
            if (!value || kConditional.count(key)) continue;
            documented.insert(key);
            const auto it = accessors().find(key);
            ASSERT_NE(it, accessors().end()) << "docs/scenario.md:" << row.line << ": " << key
                                             << " has a literal default; add it to accessors()";
            EXPECT_EQ(it->second(constructed), *value) << "docs/scenario.md:" << row.line << ": " << key
                                                        << ": the struct's default differs from the documented one";
            EXPECT_EQ(it->second(read), *value) << "docs/scenario.md:" << row.line << ": " << key
                                                 << ": the reader's default differs from the documented one";
            EXPECT_EQ(it->second(read_linear), *value) << "docs/scenario.md:" << row.line << ": " << key
                                                        << ": the reader's default (linear bond) differs from the documented one";
        }
    }
    for (const auto& [key, accessor] : accessors())
        EXPECT_TRUE(documented.count(key)) << key << " is checked here but has no literal default in docs/scenario.md";
    std::filesystem::remove_all(dir);
}

TEST(DocumentedDefaults, EverySeriesColumnIsDocumentedWithItsUnit) {
    // the documented name pattern of the per-region and per-wall columns is NAME
    std::map<std::string, std::string> unit_of;
    for (const DocRow& row : table_rows("output-format.md", "column", "unit")) {
        const std::vector<std::string> units =
            row.keys.size() > 1 && split(row.cells[1], ", ").size() == row.keys.size()
                ? split(row.cells[1], ", ")
                : std::vector<std::string>(row.keys.size(), row.cells[1]);
        for (std::size_t k = 0; k < row.keys.size(); ++k) unit_of[row.keys[k]] = units[k];
    }
    Region region;
    region.name = "NAME";
    for (LabSpec::Test lab : {LabSpec::Test::none, LabSpec::Test::biaxial, LabSpec::Test::ucs, LabSpec::Test::brazilian,
                              LabSpec::Test::direct_tension}) {
        const std::vector<SeriesColumn> columns = series_columns({{region}, true, {"NAME"}, lab});
        for (const SeriesColumn& c : columns) {
            const auto it = unit_of.find(c.name);
            ASSERT_NE(it, unit_of.end()) << c.name << " is not in docs/output-format.md's column table";
            EXPECT_EQ(it->second, c.unit) << c.name;
        }
    }
}

}  // namespace
}  // namespace dembond
