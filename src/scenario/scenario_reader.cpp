// Reading a scenario file into a Scenario (docs/scenario.md lists every key).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "dembond/output.hpp"
#include "dembond/scenario.hpp"
#include "dembond/series.hpp"
#include "scenario/table_reader.hpp"

namespace dembond {

using scenario_detail::Range;
using scenario_detail::TableReader;

namespace {

// ---- --set overrides -----------------------------------------------------------------

std::vector<std::string> split_path(const std::string& path) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : path) {
        if (c == '.') { parts.push_back(cur); cur.clear(); }
        else cur += c;
    }
    parts.push_back(cur);
    return parts;
}

/// Applies "a.b.c=value" to the parsed document. A path component that meets an array of
/// tables selects an element by index or by its `name`.
void apply_override(toml::table& root, const std::string& line, const std::string& file) {
    const auto eq = line.find('=');
    auto bad = [&](const std::string& msg) { throw ScenarioError(file, 0, "--set " + line, msg); };
    if (eq == std::string::npos || eq == 0) bad("expected key.path=value");
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    while (!key.empty() && key.back() == ' ') key.pop_back();
    while (!value.empty() && value.front() == ' ') value.erase(value.begin());
    // The value's source is the override itself, so that an error in it names "--set KEY=VALUE"
    // where an error in the file names FILE:LINE (TableReader::file_of, line_of).
    const std::string origin = scenario_detail::override_origin(line);
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + value, origin);
    } catch (const toml::parse_error&) {
        // a bare word is a string: as a literal string if it can be one, else without a source
        if (value.find('\'') == std::string::npos && value.find('\n') == std::string::npos)
            parsed = toml::parse("v = '" + value + "'", origin);
        else
            parsed = toml::table{{"v", value}};
    }
    const auto parts = split_path(key);
    toml::node* node = &root;
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        const std::string& p = parts[k];
        if (toml::table* t = node->as_table()) {
            if (!t->contains(p)) t->insert(p, toml::table{});
            node = t->get(p);
        } else if (toml::array* a = node->as_array()) {
            toml::node* found = nullptr;
            if (!p.empty() && std::all_of(p.begin(), p.end(), ::isdigit)) {
                const std::size_t idx = std::stoul(p);
                if (idx < a->size()) found = a->get(idx);
            } else {
                for (auto& e : *a)
                    if (auto* et = e.as_table(); et && et->get("name") && et->get("name")->value_or(std::string()) == p)
                        found = &e;
            }
            if (!found) bad(fmt::format("no element \"{}\" in {}", p, parts[k - 1]));
            node = found;
        } else {
            bad(fmt::format("\"{}\" is not a table", p));
        }
    }
    toml::table* target = node->as_table();
    if (!target) bad("the parent of the last key is not a table");
    // moved, not copied: a node's move keeps its source (the override), a copy does not
    parsed.get("v")->visit([&](auto&& value_node) { target->insert_or_assign(parts.back(), std::move(value_node)); });
}

// ---- sections ------------------------------------------------------------------------

/// A name that becomes a folder (out/NAME, a sweep's DIR/LABEL): one plain path component.
void require_plain_name(TableReader& t, const std::string& key, const std::string& name) {
    const char* why = name.empty()                            ? "it is empty"
                      : name == "." || name == ".."           ? "it is . or .."
                      : name.find('/') != std::string::npos   ? "it contains /"
                      : name.find('\0') != std::string::npos ? "it contains a NUL character"
                                                              : nullptr;
    if (why)
        t.fail(key, fmt::format("expected a plain name (a folder name: no /, not . or .., not empty), got \"{}\": {}", name,
                                why));
}

/// An array of disk indices: whole numbers in [0, 2^31), checked before the cast to int (a
/// probe of 1e20 once became index -2147483648). Whether they are below the packing's disk
/// count is checked once it is built (build_world).
std::vector<int> disk_indices(TableReader& t, const std::string& key) {
    std::vector<int> out;
    for (double v : t.numbers(key, Range::closed(0.0, 2147483647.0, "(disk index)"))) {
        if (v != std::floor(v)) t.fail(key, fmt::format("expected whole disk indices, got {:g}", v));
        out.push_back(static_cast<int>(v));
    }
    return out;
}

void read_packing(TableReader& t, Scenario& s) {
    PackingSpec& p = s.packing;
    const std::string kind = t.string("generator", "random", {"random", "hex", "file", "deposition"});
    p.kind = kind == "hex" ? PackingSpec::Kind::hex
             : kind == "file" ? PackingSpec::Kind::file
             : kind == "deposition" ? PackingSpec::Kind::deposition
                                    : PackingSpec::Kind::random;
    p.count = static_cast<int>(t.integer("count", 0, 0, 100'000'000));
    p.radius = t.distribution("radius", {0.0, 0.0}, Range::positive("m"));
    p.solid_fraction = t.number("solid_fraction", 0.45, {0.0, 0.54, true, false, ""});
    p.aspect = t.number("aspect", 1.0, Range::positive(""));
    p.nx = static_cast<int>(t.integer("nx", 0, 0, 100'000));
    p.ny = static_cast<int>(t.integer("ny", 0, 0, 100'000));
    p.spacing = t.number("spacing", 0.0, Range::positive("m"));
    p.periodic = t.boolean("periodic", kind != "deposition");
    const std::string file = t.string("file", "");
    p.width = t.number("width", 0.0, Range::positive("m"));
    p.gravity = t.number("gravity", 9.81, Range::positive("m/s^2"));
    p.batch = static_cast<int>(t.integer("batch", 0, 0, 1'000'000));
    p.settle_damping = t.number("settle_damping", 0.7, Range::half_open(0.0, 1.0, ""));
    const bool needs_count = kind == "random" || kind == "deposition";
    if (needs_count && p.count < 1) t.fail("count", "missing: expected an integer >= 1 (number of disks)");
    if ((needs_count || kind == "hex") && p.radius.max <= 0.0)
        t.fail("radius", "missing: expected a number > 0 m, or {min, max} in m");
    if (kind == "hex") {
        if (p.nx < 1) t.fail("nx", "missing: expected an integer >= 1 (disks per row)");
        if (p.ny < 1) t.fail("ny", "missing: expected an integer >= 1 (rows)");
        if (p.spacing <= 0.0) t.fail("spacing", "missing: expected a number > 0 m (centre distance)");
        if (p.spacing < 2.0 * p.radius.max)
            t.fail("spacing", fmt::format("expected a spacing >= 2 radius = {:g} m so that disks do not overlap, got {:g} m",
                                          2.0 * p.radius.max, p.spacing));
        if (p.periodic && p.ny % 2) t.fail("ny", fmt::format("a periodic hexagonal lattice needs an even number of rows, got {}", p.ny));
    }
    if (kind == "deposition" && p.width <= 0.0) t.fail("width", "missing: expected a number > 0 m (box width)");
    if (kind == "file") {
        if (file.empty()) t.fail("file", "missing: expected the path of a CSV file with columns x, y, r (m)");
        p.file = s.path.parent_path() / file;
        if (!std::filesystem::exists(p.file))
            t.fail("file", fmt::format("file not found: {}", p.file.string()));
    }
    t.finish();
}

void read_material(TableReader& t, DiskMaterial& m) {
    m.density = t.number("density", m.density, Range::positive("kg/m^3"));
    m.kn = t.number("kn", m.kn, Range::positive("N/m^2"));
    m.ks = t.number("ks", m.kn * 0.5, Range::non_negative("N/m^2"));
    m.friction = t.number("friction", m.friction, Range::non_negative(""));
    m.damping_ratio = t.number("damping_ratio", 0.0, Range::half_open(0.0, 1.0, "(fraction of critical)"));
    m.shear_damping_ratio = t.number("shear_damping_ratio", 0.0, Range::half_open(0.0, 1.0, "(fraction of critical)"));
    m.wall_kn = t.number("wall_kn", 0.0, Range::non_negative("N/m^2"));
    t.finish();
}

void read_bonding(TableReader& t, BondingSpec& b) {
    b.enabled = t.boolean("enabled", true);
    BondMaterial& m = b.material;
    const std::string model = t.string("model", "trent", {"trent", "linear"});
    m.model = model == "linear" ? BondModel::linear : BondModel::trent;
    b.gap_ratio = t.number("gap_ratio", 0.5, Range::non_negative("(fraction of R)"));
    b.min_delta = t.number("min_delta", 0.005, Range::positive("(fraction of R)"));
    b.alpha = t.distribution("alpha", {0.5, 0.5}, {0.0, 1.0, true, false, "(fraction of R)"});
    b.initial_crack = t.distribution("initial_crack", {0.0, 0.0}, Range::half_open(0.0, 1.0, "(fraction of alpha)"));
    m.E = t.number("E", m.E, Range::positive("Pa"));
    m.nu = t.number("nu", m.nu, Range::half_open(0.0, 0.5, ""));
    m.T = t.number("T", m.T, Range::positive("J/m^2"));
    m.crack_speed = t.number("crack_speed", m.crack_speed, Range::positive("m/s"));
    const std::string law = t.string("damage_law", "linear", {"linear", "exact"});
    m.damage_law = law == "exact" ? DamageLaw::exact : DamageLaw::linear;
    const std::string measure = t.string("stress_measure", "nominal", {"nominal", "ligament"});
    m.stress_measure = measure == "ligament" ? BondStressMeasure::ligament : BondStressMeasure::nominal;
    m.residual_ligament = t.number("residual_ligament", 0.01, Range::half_open(0.0, 0.5, "(fraction of alpha)"));
    m.breakable = t.boolean("breakable", true);
    m.damping_ratio = t.number("damping_ratio", 0.0, Range::half_open(0.0, 1.0, "(fraction of critical)"));
    m.kn = t.number("kn", m.kn, Range::positive("N/m^2"));
    m.ks = t.number("ks", m.kn * 0.5, Range::non_negative("N/m^2"));
    m.kr = t.number("kr", 0.0, Range::non_negative("N/rad"));
    m.tensile_strength = t.number("tensile_strength", INFINITY, Range::positive("N/m"));
    t.finish();
}

Region read_box(TableReader& t) {
    Region r;
    r.xmin = t.number("xmin", -INFINITY, Range::unbounded("m"));
    r.xmax = t.number("xmax", INFINITY, Range::unbounded("m"));
    r.ymin = t.number("ymin", -INFINITY, Range::unbounded("m"));
    r.ymax = t.number("ymax", INFINITY, Range::unbounded("m"));
    if (r.xmax <= r.xmin) t.fail("xmax", fmt::format("expected xmax > xmin = {:g} m", r.xmin));
    if (r.ymax <= r.ymin) t.fail("ymax", fmt::format("expected ymax > ymin = {:g} m", r.ymin));
    return r;
}

StrainControl read_strain(TableReader& t, const std::string& axis) {
    StrainControl c;
    const auto rate = t.optional_number("rate_" + axis, Range::any("1/s"));
    const auto stress = t.optional_number("stress_" + axis, Range::any("Pa (tension positive)"));
    if (rate && stress) t.fail("stress_" + axis, fmt::format("give either rate_{0} or stress_{0}, not both", axis));
    if (rate) { c.mode = StrainControl::Mode::rate; c.rate = *rate; }
    if (stress) { c.mode = StrainControl::Mode::stress; c.stress = *stress; }
    return c;
}

/// `columns`: the measured quantities a stage end may name (SeriesSampler::column_names), so
/// that a misspelt one is reported with the file, not when the stage starts running.
void read_stage(TableReader& t, StageSpec& st, const std::vector<std::string>& columns) {
    st.line = t.line();
    st.name = t.string("name", "");
    if (st.name.empty()) t.fail("name", "missing: every stage needs a name (a string)");
    Controls& c = st.controls;
    c.gravity = t.vec2("gravity", {0.0, 0.0}, "m/s^2");
    c.local_damping = t.number("local_damping", 0.0, Range::half_open(0.0, 1.0, ""));
    c.viscous_damping = t.optional_number("viscous_damping", Range::half_open(0.0, 1.0, "(fraction of critical)"));
    st.end.duration = t.optional_number("duration", Range::positive("s"));
    st.end.steps = t.optional_integer("steps", 1, INT64_MAX);
    // until = {quantity, above|below}, or an array of them: the first one met ends the stage
    std::vector<TableReader> untils;
    if (t.is_array("until")) untils = t.array_of_tables("until");
    else if (auto u = t.table("until")) untils.push_back(*u);
    for (auto& u : untils) {
        Crossing c;
        c.quantity = u.string("quantity", "");
        if (c.quantity.empty()) u.fail("quantity", "missing: expected a series column name, e.g. \"ev\"");
        if (std::find(columns.begin(), columns.end(), c.quantity) == columns.end())
            u.fail("quantity", fmt::format("no measured quantity \"{}\": expected a series.csv column (docs/output-format.md), "
                                           "e.g. \"ev\", \"p\", \"ke\"", c.quantity));
        const auto above = u.optional_number("above", Range::any(""));
        const auto below = u.optional_number("below", Range::any(""));
        if (above.has_value() == below.has_value()) u.fail("above", "expected exactly one of above or below");
        c.above = above.has_value();
        c.value = above ? *above : *below;
        u.finish();
        st.end.crossings.push_back(c);
    }
    if (!st.end.duration && !st.end.steps && st.end.crossings.empty())
        t.fail("duration", "a stage must end: give duration (s), steps, or until = {quantity, above|below}");
    if (auto cell = t.table("cell")) {
        CellControl& cc = c.cell;
        cc.xx = read_strain(*cell, "xx");
        cc.yy = read_strain(*cell, "yy");
        cc.xy = read_strain(*cell, "xy");
        cc.pressure = cell->optional_number("pressure", Range::any("Pa"));
        cc.servo_gain = cell->number("servo_gain", 0.0, Range::non_negative("1/(Pa s)"));
        cc.servo_relax_steps = cell->number("servo_relax_steps", 2000.0, Range::positive("steps"));
        cc.max_rate = cell->number("max_rate", 0.0, Range::non_negative("1/s"));
        const bool servo = cc.pressure || cc.xx.mode == StrainControl::Mode::stress ||
                           cc.yy.mode == StrainControl::Mode::stress || cc.xy.mode == StrainControl::Mode::stress;
        if (servo && cc.max_rate <= 0.0 && cc.servo_gain <= 0.0)
            cell->fail("max_rate", "a stress servo needs max_rate > 0 1/s (the cap on its strain rate)");
        if (cc.pressure && (cc.xx.mode == StrainControl::Mode::stress || cc.yy.mode == StrainControl::Mode::stress))
            cell->fail("pressure", "pressure servo and a normal stress servo cannot both act");
        cell->finish();
    }
    for (auto& w : t.array_of_tables("wall")) {
        WallControl wc;
        st.wall_names.push_back(w.string("name", ""));
        if (st.wall_names.back().empty()) w.fail("name", "missing: the name of a [[wall]]");
        wc.velocity = w.vec2("velocity", {0.0, 0.0}, "m/s");
        wc.active = w.boolean("active", true);
        c.walls.push_back(wc);
        w.finish();
    }
    for (auto& p : t.array_of_tables("prescribed")) {
        PrescribedVelocity pv;
        st.prescribed_groups.push_back(p.string("group", ""));
        if (st.prescribed_groups.back().empty()) p.fail("group", "missing: the name of a [[group]]");
        pv.velocity = p.vec2("velocity", {0.0, 0.0}, "m/s");
        pv.omega = p.number("omega", 0.0, Range::any("rad/s"));
        c.prescribed.push_back(pv);
        p.finish();
    }
    t.finish();
}

/// `regions`: the scenario's regions, whose columns `columns` may name (checked here, with the
/// file and line, rather than when the run opens series.csv).
void read_output(TableReader& t, OutputSpec& o, const std::vector<Region>& regions) {
    o.series_every = t.integer("every", 100, 1, INT64_MAX);
    o.snapshot_every = t.integer("snapshot_every", 0, 0, INT64_MAX);
    o.snapshots = t.boolean("snapshots", true);
    const auto probe = disk_indices(t, "probe");
    if (!probe.empty()) {
        if (probe.size() != 2) t.fail("probe", "expected two disk indices [i, j]");
        o.probe = std::pair<int, int>{probe[0], probe[1]};
        o.probe_file = t.file_of("probe");
        o.probe_line = t.line_of("probe");
    }
    o.columns = t.strings("columns");
    const auto known = SeriesSampler::column_names(regions, o.probe.has_value());
    for (const std::string& sel : o.columns)
        if (const std::string in = SeriesWriter::source_of_selection(sel); !SeriesWriter::has_column(known, in))
            t.fail("columns", fmt::format("no column named \"{}\": expected a series.csv column (docs/output-format.md), "
                                          "e.g. \"p\", \"ev\", \"ke\", or HEADER=COLUMN to rename one", in));
    o.record_from = t.string("record_from", "");
    o.cluster_report = t.string("cluster_report", "");
    o.cluster_file = t.string("cluster_file", o.cluster_file);
    if (o.cluster_file.empty() || o.cluster_file.find('/') != std::string::npos)
        t.fail("cluster_file", "expected a plain file name, e.g. \"clusters_before_shear.csv\"");
    t.finish();
}

void read_experiment(TableReader& t, ExperimentSpec& e) {
    const std::string kind = t.string("kind", "run", {"run", "bond-stiffness", "sweep"});
    e.kind = kind == "bond-stiffness" ? ExperimentSpec::Kind::bond_stiffness
             : kind == "sweep"        ? ExperimentSpec::Kind::sweep
                                      : ExperimentSpec::Kind::run;
    e.title = t.string("title", "");
    e.figure = t.string("figure", "");
    e.alphas = t.numbers("alphas", {0.0, 1.0, true, false, ""});
    e.deltas = t.numbers("deltas", Range::positive(""));
    e.points = static_cast<int>(t.integer("points", 51, 2, 100000));
    e.sweep_key = t.string("key", "");
    e.sweep_scale = t.string("scale", "", {"", "bonding.crack_speed", "bonding.E", "bonding.T"});
    e.sweep_column = t.string("column", "");
    e.sweep_values = t.numbers("values", Range::any(""));
    e.sweep_labels = t.strings("labels");
    for (const std::string& label : e.sweep_labels) require_plain_name(t, "labels", label);
    e.join = t.string("join", "stack", {"stack", "columns"}) == "columns" ? ExperimentSpec::Join::columns
                                                                          : ExperimentSpec::Join::stack;
    e.join_columns = t.strings("join_columns");
    e.join_key = t.string("join_key", "time");
    e.wave_group = t.string("wave_group", "");
    e.wave_direction = t.vec2("wave_direction", {0.0, 1.0}, "");
    if (!(norm(e.wave_direction) > 0.0)) t.fail("wave_direction", "expected a non-zero vector (direction of propagation)");
    e.wave_direction = e.wave_direction / norm(e.wave_direction);
    if (e.kind == ExperimentSpec::Kind::bond_stiffness && (e.alphas.empty() || e.deltas.empty()))
        t.fail("deltas", "a bond-stiffness experiment needs alphas and deltas (arrays of numbers)");
    if (e.kind == ExperimentSpec::Kind::sweep) {
        if (e.sweep_key.empty()) t.fail("key", "missing: the scenario key the sweep sets, e.g. \"bonding.T\"");
        if (e.sweep_values.empty()) t.fail("values", "missing: the values of the sweep (array of numbers)");
        if (!e.sweep_labels.empty() && e.sweep_labels.size() != e.sweep_values.size())
            t.fail("labels", fmt::format("expected {} labels, one per value", e.sweep_values.size()));
        if (e.join == ExperimentSpec::Join::columns && e.join_columns.empty())
            t.fail("join_columns", "join = \"columns\" needs join_columns (the columns to keep per value)");
    }
    t.finish();
}

/// Deep merge: tables merge key by key, anything else (values, arrays) replaces.
void merge_into(toml::table& base, const toml::table& top) {
    for (const auto& [k, v] : top) {
        toml::node* existing = base.get(k);
        if (existing && existing->is_table() && v.is_table())
            merge_into(*existing->as_table(), *v.as_table());
        else
            base.insert_or_assign(k, v);
    }
}

/// Parses a scenario file; `extends = "other.toml"` (relative to the file) starts from that
/// file and merges this one on top, so that variants of an experiment state only what differs.
toml::table parse_with_extends(const std::filesystem::path& file, int depth) {
    const std::string fname = file.string();
    if (!std::filesystem::exists(file)) throw ScenarioError(fname, 0, "", "file not found");
    toml::table root;
    try {
        root = toml::parse_file(fname);
    } catch (const toml::parse_error& e) {
        throw ScenarioError(fname, static_cast<int>(e.source().begin.line), "",
                            fmt::format("not valid TOML: {}", e.description()));
    }
    const toml::node* ext = root.get("extends");
    if (!ext) return root;
    const int line = static_cast<int>(ext->source().begin.line);
    if (!ext->is_string()) throw ScenarioError(fname, line, "extends", "expected the path of a scenario file (a string)");
    if (depth > 8) throw ScenarioError(fname, line, "extends", "more than 8 levels of extends (a cycle?)");
    toml::table base = parse_with_extends(file.parent_path() / *ext->value<std::string>(), depth + 1);
    root.erase("extends");
    base.erase("name");  // a variant is its own experiment
    merge_into(base, root);
    return base;
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
    Scenario s;
    s.path = file;
    s.overrides = overrides;
    const std::string fname = file.string();
    toml::table root = parse_with_extends(file, 0);
    for (const auto& o : overrides) apply_override(root, o, fname);

    TableReader top(root, "", fname);
    s.name = top.string("name", file.stem().string());
    if (top.has("name")) require_plain_name(top, "name", s.name);
    s.seed = static_cast<std::uint64_t>(top.integer("seed", 1, 0, INT64_MAX));
    if (auto t = top.table("time")) {
        s.dt = t->number("dt", 0.0, Range::non_negative("s"));
        if (t->has("dt")) {  // where it is set, for the run's refusal of a dt above the stable one
            s.dt_file = t->file_of("dt");
            s.dt_line = t->line_of("dt");
        }
        s.dt_safety = t->number("safety", 0.2, {0.0, 1.0, true, false, ""});
        s.dt_force = t->boolean("force", false);
        t->finish();
    }
    if (auto t = top.table("experiment")) read_experiment(*t, s.experiment);
    if (auto t = top.table("packing")) read_packing(*t, s);
    else if (s.experiment.kind != ExperimentSpec::Kind::bond_stiffness)
        top.fail("packing", "missing: a [packing] table (generator = random, hex, file or deposition)");
    if (auto t = top.table("material")) read_material(*t, s.material);
    if (auto t = top.table("bonding")) read_bonding(*t, s.bonding);
    for (auto& g : top.array_of_tables("group")) {
        GroupSpec gs;
        gs.name = g.string("name", "");
        if (gs.name.empty()) g.fail("name", "missing: every [[group]] needs a name");
        gs.has_box = g.has("xmin") || g.has("xmax") || g.has("ymin") || g.has("ymax");
        gs.box = read_box(g);
        gs.disks = disk_indices(g, "disks");
        gs.disks_file = g.file_of("disks");
        gs.disks_line = g.line_of("disks");
        g.finish();
        s.groups.push_back(gs);
    }
    for (auto& w : top.array_of_tables("wall")) {
        WallSpec ws;
        ws.name = w.string("name", "");
        if (ws.name.empty()) w.fail("name", "missing: every [[wall]] needs a name");
        ws.point = w.vec2("point", {0.0, 0.0}, "m");
        ws.normal = w.vec2("normal", {0.0, 1.0}, "");
        const double len = norm(ws.normal);
        if (len <= 0.0) w.fail("normal", "expected a non-zero vector into the domain");
        ws.normal = ws.normal / len;
        w.finish();
        s.walls.push_back(ws);
    }
    for (auto& r : top.array_of_tables("region")) {
        std::string name = r.string("name", "");
        if (name.empty()) r.fail("name", "missing: every [[region]] needs a name");
        Region reg = read_box(r);
        reg.name = name;
        r.finish();
        s.regions.push_back(reg);
    }
    if (auto t = top.table("output")) read_output(*t, s.output, s.regions);
    for (auto& st : top.array_of_tables("stage")) {
        StageSpec spec;
        read_stage(st, spec, SeriesSampler::column_names(s.regions, s.output.probe.has_value()));
        s.stages.push_back(spec);
    }
    top.finish();

    // cross-references
    auto find_line = [&](const std::string& key) { return top.line_of(key); };
    for (std::size_t k = 0; k < s.stages.size(); ++k) {
        StageSpec& st = s.stages[k];
        for (std::size_t w = 0; w < st.wall_names.size(); ++w) {
            // walls made by the generator come first in the World, then the [[wall]]s
            std::vector<std::string> names;
            if (s.packing.kind == PackingSpec::Kind::deposition) names = {"floor", "left", "right"};
            for (const auto& ws : s.walls) names.push_back(ws.name);
            int idx = -1;
            for (std::size_t q = 0; q < names.size(); ++q)
                if (names[q] == st.wall_names[w]) idx = static_cast<int>(q);
            if (idx < 0)
                throw ScenarioError(fname, st.line, fmt::format("stage[{}].wall.name", k),
                                    fmt::format("no [[wall]] named \"{}\"", st.wall_names[w]));
            st.controls.walls[w].wall = idx;
        }
        for (std::size_t p = 0; p < st.prescribed_groups.size(); ++p) {
            int idx = -1;
            for (std::size_t q = 0; q < s.groups.size(); ++q)
                if (s.groups[q].name == st.prescribed_groups[p]) idx = static_cast<int>(q);
            if (idx < 0)
                throw ScenarioError(fname, st.line, fmt::format("stage[{}].prescribed.group", k),
                                    fmt::format("no [[group]] named \"{}\"", st.prescribed_groups[p]));
            st.controls.prescribed[p].group = idx;
        }
        for (std::size_t q = 0; q < k; ++q)
            if (s.stages[q].name == st.name)
                throw ScenarioError(fname, st.line, fmt::format("stage[{}].name", k),
                                    fmt::format("two stages are named \"{}\"", st.name));
    }
    if (!s.output.cluster_report.empty() &&
        std::none_of(s.stages.begin(), s.stages.end(), [&](const StageSpec& st) { return st.name == s.output.cluster_report; }))
        throw ScenarioError(fname, find_line("output"), "output.cluster_report",
                            fmt::format("no [[stage]] named \"{}\"", s.output.cluster_report));
    if (!s.output.record_from.empty() &&
        std::none_of(s.stages.begin(), s.stages.end(), [&](const StageSpec& st) { return st.name == s.output.record_from; }))
        throw ScenarioError(fname, find_line("output"), "output.record_from",
                            fmt::format("no [[stage]] named \"{}\"", s.output.record_from));
    if (!s.experiment.wave_group.empty() &&
        std::none_of(s.groups.begin(), s.groups.end(), [&](const GroupSpec& g) { return g.name == s.experiment.wave_group; }))
        throw ScenarioError(fname, find_line("experiment"), "experiment.wave_group",
                            fmt::format("no [[group]] named \"{}\"", s.experiment.wave_group));
    if (s.stages.empty() && s.experiment.kind != ExperimentSpec::Kind::bond_stiffness)
        throw ScenarioError(fname, find_line("stage"), "stage", "missing: at least one [[stage]] with a name and an end");
    return s;
}

}  // namespace dembond
