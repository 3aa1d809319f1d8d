// Reading a scenario file into a Scenario (docs/scenario.md lists every key).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "dembond/output.hpp"
#include "dembond/scenario.hpp"
#include "dembond/columns.hpp"
#include "scenario/input_files.hpp"
#include "scenario/law_reader.hpp"
#include "scenario/overrides.hpp"
#include "scenario/packing_reader.hpp"
#include "scenario/table_reader.hpp"

namespace dembond {

using scenario_detail::apply_override;
using scenario_detail::Range;
using scenario_detail::read_bonding;
using scenario_detail::read_material;
using scenario_detail::read_packing;
using scenario_detail::TableReader;

namespace {

// ---- sections ------------------------------------------------------------------------

/// `text` with each control character written as \xNN, for a message.
std::string printable(const std::string& text) {
    std::string out;
    for (const char c : text) {
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) out += fmt::format("\\x{:02X}", static_cast<unsigned char>(c));
        else out += c;
    }
    return out;
}

/// A name that becomes a folder (out/NAME, a sweep's DIR/LABEL): one plain path component.
void require_plain_name(TableReader& t, const std::string& key, const std::string& name) {
    // control characters (TOML's escapes allow them, NUL included) reached folder names and
    // cut the messages that printed them
    const bool control = std::any_of(name.begin(), name.end(), [](char c) {
        return static_cast<unsigned char>(c) < 0x20 || c == 0x7F;
    });
    const char* why = name.empty()                            ? "it is empty"
                      : name == "." || name == ".."           ? "it is . or .."
                      : name.find('/') != std::string::npos   ? "it contains /"
                      : control                               ? "it contains a control character"
                                                              : nullptr;
    if (why)
        t.fail(key, fmt::format("expected a plain name (a folder name: no /, not . or .., not empty, no control "
                                "characters), got \"{}\": {}",
                                control ? printable(name) : name, why));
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

Region read_box(TableReader& t) {
    Region r;
    r.xmin = t.number("xmin", r.xmin, Range::unbounded("m"));
    r.xmax = t.number("xmax", r.xmax, Range::unbounded("m"));
    r.ymin = t.number("ymin", r.ymin, Range::unbounded("m"));
    r.ymax = t.number("ymax", r.ymax, Range::unbounded("m"));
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
    c.local_damping = t.number("local_damping", c.local_damping, Range::half_open(0.0, 1.0, ""));
    c.viscous_damping = t.optional_number("viscous_damping", Range::half_open(0.0, 1.0, "(fraction of critical)"));
    st.end.duration = t.optional_number("duration", Range::positive("s"));
    st.end.steps = t.optional_integer("steps", 1, INT64_MAX);
    // until = a condition or an array of them, the first one met ending the stage; a condition
    // is {quantity, above | below | below_fraction_of_peak, relative, min_peak}, or
    // {all = [conditions]}: every one at the same step
    auto read_crossing = [&](TableReader& u) {
        Crossing c;
        c.quantity = u.string("quantity", "");
        if (c.quantity.empty()) u.fail("quantity", "missing: expected a series column name, e.g. \"ev\"");
        if (std::find(columns.begin(), columns.end(), c.quantity) == columns.end())
            u.fail("quantity", fmt::format("no measured quantity \"{}\": expected a series.csv column (docs/output-format.md), "
                                           "e.g. \"ev\", \"p\", \"ke\"", c.quantity));
        const auto above = u.optional_number("above", Range::any(""));
        const auto below = u.optional_number("below", Range::any(""));
        const auto fraction = u.optional_number("below_fraction_of_peak", Range::half_open(0.0, 1.0, "(fraction of the peak)"));
        if (above.has_value() + below.has_value() + fraction.has_value() != 1)
            u.fail("above", "expected exactly one of above, below or below_fraction_of_peak");
        c.test = above ? Crossing::Test::above : below ? Crossing::Test::below : Crossing::Test::below_fraction_of_peak;
        c.value = above ? *above : below ? *below : *fraction;
        c.relative = u.boolean("relative", c.relative);
        if (u.has("min_peak") && !fraction) u.fail("min_peak", "only with below_fraction_of_peak");
        c.min_peak = u.number("min_peak", c.min_peak, Range::any("(the quantity's unit)"));
        u.finish();
        return c;
    };
    std::vector<TableReader> untils;
    if (t.is_array("until")) untils = t.array_of_tables("until");
    else if (auto u = t.table("until")) untils.push_back(*u);
    for (auto& u : untils) {
        StopCondition condition;
        if (u.has("all")) {
            for (auto& part : u.array_of_tables("all")) condition.all.push_back(read_crossing(part));
            if (condition.all.empty()) u.fail("all", "expected a non-empty array of {quantity, above|below} tables");
            u.finish();
        } else {
            condition.all.push_back(read_crossing(u));
        }
        st.end.conditions.push_back(condition);
    }
    if (!st.end.duration && !st.end.steps && st.end.conditions.empty())
        t.fail("duration", "a stage must end: give duration (s), steps, or until = {quantity, above|below}");
    // cement the sample as it is when this stage begins, with the [bonding] rule
    st.bond = t.boolean("bond", st.bond);
    if (auto cell = t.table("cell")) {
        CellControl& cc = c.cell;
        cc.xx = read_strain(*cell, "xx");
        cc.yy = read_strain(*cell, "yy");
        cc.xy = read_strain(*cell, "xy");
        cc.pressure = cell->optional_number("pressure", Range::any("Pa"));
        cc.servo_gain = cell->number("servo_gain", cc.servo_gain, Range::non_negative("1/(Pa s)"));
        cc.servo_relax_steps = cell->number("servo_relax_steps", cc.servo_relax_steps, Range::positive("steps"));
        cc.servo_integral = cell->number("servo_integral", cc.servo_integral, Range::non_negative("(units of servo_relax_steps)"));
        cc.max_rate = cell->number("max_rate", cc.max_rate, Range::non_negative("1/s"));
        if (const auto problem = cell_control_problem(cc)) cell->fail(problem->key, problem->message);
        cell->finish();
    }
    for (auto& w : t.array_of_tables("wall")) {
        WallControl wc;
        st.wall_names.push_back(w.string("name", ""));
        if (st.wall_names.back().empty()) w.fail("name", "missing: the name of a [[wall]]");
        wc.velocity = w.vec2("velocity", {0.0, 0.0}, "m/s");
        wc.active = w.boolean("active", wc.active);
        wc.force = w.optional_number("force", Range::any("N/m (compression on the disks positive)"));
        wc.stress = w.optional_number("stress", Range::any("Pa (compression on the disks positive)"));
        if (wc.force && wc.stress) w.fail("stress", "give either force or stress, not both");
        wc.max_speed = w.number("max_speed", wc.max_speed, Range::non_negative("m/s"));
        if (wc.servo() && !(wc.max_speed > 0.0))
            w.fail("max_speed", "a wall servo needs max_speed > 0 m/s (the cap on its normal speed)");
        wc.servo_relax_steps = w.number("servo_relax_steps", wc.servo_relax_steps, Range::positive("steps"));
        wc.servo_integral = w.number("servo_integral", wc.servo_integral, Range::non_negative("(units of servo_relax_steps)"));
        c.walls.push_back(wc);
        w.finish();
    }
    for (auto& p : t.array_of_tables("prescribed")) {
        PrescribedVelocity pv;
        st.prescribed_groups.push_back(p.string("group", ""));
        if (st.prescribed_groups.back().empty()) p.fail("group", "missing: the name of a [[group]]");
        pv.velocity = p.vec2("velocity", {0.0, 0.0}, "m/s");
        pv.omega = p.number("omega", pv.omega, Range::any("rad/s"));
        c.prescribed.push_back(pv);
        p.finish();
    }
    for (auto& f : t.array_of_tables("force")) {
        GroupForce gf;
        st.force_groups.push_back(f.string("group", ""));
        if (st.force_groups.back().empty()) f.fail("group", "missing: the name of a [[group]]");
        if (!f.has("force")) f.fail("force", "missing: [fx, fy] in N/m, the total force on the group");
        gf.force = f.vec2("force", {0.0, 0.0}, "N/m");
        c.forces.push_back(gf);
        f.finish();
    }
    t.finish();
}

/// `regions`: the scenario's regions, whose columns `columns` may name (checked here, with the
/// file and line, rather than when the run opens series.csv).
void read_output(TableReader& t, OutputSpec& o, ColumnSet columns) {
    o.series_every = t.integer("every", o.series_every, 1, INT64_MAX);
    o.snapshot_every = t.integer("snapshot_every", o.snapshot_every, 0, INT64_MAX);
    o.snapshots = t.boolean("snapshots", o.snapshots);
    o.vtk_format = t.string("vtk_format", o.vtk_format, {"binary", "ascii"});
    o.checkpoint_every = t.integer("checkpoint_every", o.checkpoint_every, 0, INT64_MAX);
    const auto probe = disk_indices(t, "probe");
    if (!probe.empty()) {
        if (probe.size() != 2) t.fail("probe", "expected two disk indices [i, j]");
        // the probe measures the force between two disks: one disk with itself has none
        if (probe[0] == probe[1])
            t.fail("probe", fmt::format("expected two different disk indices [i, j], got [{}, {}]", probe[0], probe[1]));
        o.probe = std::pair<int, int>{probe[0], probe[1]};
        o.probe_file = t.file_of("probe");
        o.probe_line = t.line_of("probe");
    }
    o.columns = t.strings("columns");
    columns.probe = o.probe.has_value();
    const auto known = series_column_names(columns);
    std::vector<std::string> headers;
    for (const std::string& sel : o.columns) {
        if (const std::string in = SeriesWriter::source_of_selection(sel); !SeriesWriter::has_column(known, in))
            t.fail("columns", fmt::format("no column named \"{}\": expected a series.csv column (docs/output-format.md), "
                                          "e.g. \"p\", \"ev\", \"ke\", or HEADER=COLUMN to rename one", in));
        // the header a selection gives must keep series.csv a CSV file with one name per
        // column: "a,b=p" made two header cells over one column, "=p" an empty one
        const std::string header = sel.substr(0, sel.find('='));
        const bool plain = !header.empty() && std::all_of(header.begin(), header.end(), [](char c) {
            return static_cast<unsigned char>(c) > 0x20 && c != ',' && c != '"' && c != 0x7F;
        });
        if (!plain)
            t.fail("columns", fmt::format("\"{}\": expected a column header without commas, quotes, spaces or control "
                                          "characters, not empty (HEADER=COLUMN)", sel));
        if (std::find(headers.begin(), headers.end(), header) != headers.end())
            t.fail("columns", fmt::format("\"{}\": the header \"{}\" is given twice; each column needs a name of its own",
                                          sel, header));
        headers.push_back(header);
    }
    o.record_from = t.string("record_from", "");
    o.cluster_report = t.string("cluster_report", "");
    o.cluster_file = t.string("cluster_file", o.cluster_file);
    if (o.cluster_file.empty() || o.cluster_file == "." || o.cluster_file == ".." ||
        o.cluster_file.find('/') != std::string::npos || o.cluster_file.find('\0') != std::string::npos)
        t.fail("cluster_file", "expected a plain file name, e.g. \"clusters_before_shear.csv\"");
    // the run's own files are not the scenario's to name (one of them was replaced, exit 0)
    if (is_reserved_output_name(o.cluster_file))
        t.fail("cluster_file", fmt::format("\"{}\" is one of the files dembond writes into the output folder: "
                                           "give the cluster table a name of its own, e.g. \"clusters.csv\"",
                                           o.cluster_file));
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
    e.points = static_cast<int>(t.integer("points", e.points, 2, 100000));
    // one key, or several set to the same value (e.g. a confining stress in two stages)
    if (t.is_array("key")) {
        const std::vector<std::string> keys = t.strings("key");
        if (!keys.empty()) e.sweep_key = keys[0];
        e.sweep_more_keys.assign(keys.begin() + std::min<std::size_t>(1, keys.size()), keys.end());
    } else {
        e.sweep_key = t.string("key", "");
    }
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
    toml::table root = scenario_detail::parse_toml_file(file);
    const toml::node* ext = root.get("extends");
    if (!ext) return root;
    const int line = static_cast<int>(ext->source().begin.line);
    if (!ext->is_string()) throw ScenarioError(fname, line, "extends", "expected the path of a scenario file (a string)");
    if (depth > 8) throw ScenarioError(fname, line, "extends", "more than 8 levels of extends (a cycle?)");
    const std::filesystem::path base_file = file.parent_path() / *ext->value<std::string>();
    if (const std::string why = input::not_a_regular_file(base_file); !why.empty())
        throw ScenarioError(fname, line, "extends", fmt::format("{}: {}", base_file.string(), why));
    toml::table base = parse_with_extends(base_file, depth + 1);
    root.erase("extends");
    base.erase("name");  // a variant is its own experiment
    merge_into(base, root);
    return base;
}

}  // namespace

std::optional<CellControlProblem> cell_control_problem(const CellControl& cc) {
    const std::pair<const char*, const StrainControl*> components[] = {{"xx", &cc.xx}, {"yy", &cc.yy}, {"xy", &cc.xy}};
    for (const auto& [axis, sc] : components) {
        if (sc->mode == StrainControl::Mode::rate && !std::isfinite(sc->rate))
            return CellControlProblem{fmt::format("rate_{}", axis), fmt::format("expected a finite number in 1/s, got {}", sc->rate)};
        if (sc->mode == StrainControl::Mode::stress && !std::isfinite(sc->stress))
            return CellControlProblem{fmt::format("stress_{}", axis),
                                      fmt::format("expected a finite number in Pa (tension positive), got {}", sc->stress)};
    }
    if (cc.pressure && !std::isfinite(*cc.pressure))
        return CellControlProblem{"pressure", fmt::format("expected a finite number in Pa, got {}", *cc.pressure)};
    if (!(cc.max_rate >= 0.0) || !std::isfinite(cc.max_rate))
        return CellControlProblem{"max_rate", fmt::format("expected a finite number >= 0 1/s, got {}", cc.max_rate)};
    // the servo's tuning (the reader's ranges): a NaN gain passed the cap's test below
    if (!(cc.servo_gain >= 0.0) || !std::isfinite(cc.servo_gain))
        return CellControlProblem{"servo_gain", fmt::format("expected a finite number >= 0 1/(Pa s), got {}", cc.servo_gain)};
    if (!(cc.servo_relax_steps > 0.0) || !std::isfinite(cc.servo_relax_steps))
        return CellControlProblem{"servo_relax_steps",
                                  fmt::format("expected a finite number > 0 steps, got {}", cc.servo_relax_steps)};
    if (!(cc.servo_integral >= 0.0) || !std::isfinite(cc.servo_integral))
        return CellControlProblem{"servo_integral", fmt::format("expected a finite number >= 0 (units of servo_relax_steps), got {}",
                                                                cc.servo_integral)};
    const bool servo = cc.pressure || cc.xx.mode == StrainControl::Mode::stress || cc.yy.mode == StrainControl::Mode::stress ||
                       cc.xy.mode == StrainControl::Mode::stress;
    if (servo && cc.max_rate <= 0.0 && cc.servo_gain <= 0.0)
        return CellControlProblem{"max_rate", "a stress servo needs max_rate > 0 1/s (the cap on its strain rate)"};
    if (cc.pressure && (cc.xx.mode == StrainControl::Mode::stress || cc.yy.mode == StrainControl::Mode::stress))
        return CellControlProblem{"pressure", "pressure servo and a normal stress servo cannot both act"};
    return std::nullopt;
}

namespace {

void read_time(TableReader& t, Scenario& s) {
    s.dt = t.number("dt", s.dt, Range::non_negative("s"));
    if (t.has("dt")) {  // where it is set, for the run's refusal of a dt above the stable one
        s.dt_file = t.file_of("dt");
        s.dt_line = t.line_of("dt");
    }
    s.dt_safety = t.number("safety", s.dt_safety, {0.0, 1.0, true, false, ""});
    s.dt_force = t.boolean("force", s.dt_force);
    t.finish();
}

GroupSpec read_group(TableReader& g) {
    GroupSpec gs;
    gs.name = g.string("name", "");
    if (gs.name.empty()) g.fail("name", "missing: every [[group]] needs a name");
    gs.has_box = g.has("xmin") || g.has("xmax") || g.has("ymin") || g.has("ymax");
    gs.box = read_box(g);
    gs.disks = disk_indices(g, "disks");
    gs.bottom_layer = g.number("bottom_layer", 0.0, Range::non_negative("m"));
    gs.top_layer = g.number("top_layer", 0.0, Range::non_negative("m"));
    gs.disks_file = g.file_of("disks");
    gs.disks_line = g.line_of("disks");
    g.finish();
    return gs;
}

WallSpec read_wall(TableReader& w) {
    WallSpec ws;
    ws.name = w.string("name", "");
    if (ws.name.empty()) w.fail("name", "missing: every [[wall]] needs a name");
    ws.point = w.vec2("point", {0.0, 0.0}, "m");
    ws.normal = w.vec2("normal", {0.0, 1.0}, "");
    const double len = norm(ws.normal);
    if (len <= 0.0) w.fail("normal", "expected a non-zero vector into the domain");
    ws.normal = ws.normal / len;
    ws.snap = w.boolean("snap", ws.snap);
    ws.line = w.line();
    w.finish();
    return ws;
}

Region read_region(TableReader& r) {
    std::string name = r.string("name", "");
    if (name.empty()) r.fail("name", "missing: every [[region]] needs a name");
    Region reg = read_box(r);
    reg.name = name;
    r.finish();
    return reg;
}

bool has_group(const Scenario& s, const std::string& name) {
    return std::any_of(s.groups.begin(), s.groups.end(), [&](const GroupSpec& g) { return g.name == name; });
}

bool has_stage(const Scenario& s, const std::string& name) {
    return std::any_of(s.stages.begin(), s.stages.end(), [&](const StageSpec& st) { return st.name == name; });
}

/// [lab], after the groups and walls that its grips and platens name.
void read_lab(TableReader& t, Scenario& s) {
    LabSpec& lab = s.lab;
    lab.line = t.line();
    const std::string test = t.string("test", "", {"biaxial", "ucs", "brazilian", "direct_tension"});
    if (test.empty()) t.fail("test", "missing: expected \"biaxial\", \"ucs\", \"brazilian\" or \"direct_tension\"");
    lab.test = test == "biaxial"     ? LabSpec::Test::biaxial
               : test == "ucs"       ? LabSpec::Test::ucs
               : test == "brazilian" ? LabSpec::Test::brazilian
                                     : LabSpec::Test::direct_tension;
    lab.loading_stage = t.string("loading_stage", "");
    if (lab.loading_stage.empty()) t.fail("loading_stage", "missing: the name of the [[stage]] that loads the specimen");
    lab.top = t.string("top", lab.test == LabSpec::Test::direct_tension ? "cap_top" : "top");
    lab.bottom = t.string("bottom", lab.test == LabSpec::Test::direct_tension ? "cap_bottom" : "bottom");
    // a ucs specimen is loaded by platens (walls) or by its capped ends (groups)
    lab.grips = lab.test == LabSpec::Test::direct_tension ||
                (lab.test == LabSpec::Test::ucs && has_group(s, lab.top) && has_group(s, lab.bottom));
    const bool grips = lab.grips;
    for (double seed : t.numbers("seeds", Range::closed(0.0, 2147483647.0, "(seed)"))) {
        if (seed != std::floor(seed)) t.fail("seeds", fmt::format("expected whole seeds, got {:g}", seed));
        if (std::find(lab.seeds.begin(), lab.seeds.end(), static_cast<int>(seed)) != lab.seeds.end())
            t.fail("seeds", fmt::format("seed {:g} is given twice: each seed is one independent sample", seed));
        lab.seeds.push_back(static_cast<int>(seed));
    }
    lab.residual_strain = t.number("residual_strain", lab.residual_strain, Range::half_open(0.0, 1.0, "(axial strain)"));
    if (!(lab.residual_strain > 0.0)) t.fail("residual_strain", "expected an axial strain > 0");
    if (grips)
        for (const std::string& grip : {lab.top, lab.bottom})
            if (!has_group(s, grip))
                t.fail(grip == lab.top ? "top" : "bottom",
                       fmt::format("no [[group]] named \"{}\": a {} test moves two grips, the groups "
                                   "of the specimen's end layers (top_layer, bottom_layer)", grip, test));
    if (lab.test != LabSpec::Test::biaxial && !grips)
        for (const std::string& platen : {lab.top, lab.bottom})
            if (std::none_of(s.walls.begin(), s.walls.end(), [&](const WallSpec& w) { return w.name == platen; }))
                t.fail(platen == lab.top ? "top" : "bottom",
                       fmt::format("no [[wall]] named \"{}\": a {} test needs two platens, top and bottom{}", platen, test,
                                   lab.test == LabSpec::Test::ucs ? " (or two grips: [[group]]s of its end layers)" : ""));
    if (lab.test == LabSpec::Test::biaxial && !s.packing.periodic)
        t.fail("test", "a biaxial test runs in a periodic cell (the lateral stress held by the cell's servo)");
    t.finish();
}

/// The walls and groups a stage names, as indices; two stages of one name are refused.
void resolve_stage_references(Scenario& s, std::size_t k, const std::string& fname) {
    StageSpec& st = s.stages[k];
    for (std::size_t w = 0; w < st.wall_names.size(); ++w) {
        const std::vector<std::string> names = scenario_wall_names(s.packing, s.walls);
        int idx = -1;
        for (std::size_t q = 0; q < names.size(); ++q)
            if (names[q] == st.wall_names[w]) idx = static_cast<int>(q);
        if (idx < 0)
            throw ScenarioError(fname, st.line, fmt::format("stage[{}].wall.name", k),
                                fmt::format("no [[wall]] named \"{}\"", st.wall_names[w]));
        st.controls.walls[w].wall = idx;
    }
    const auto group_index = [&](const std::string& name, const char* key) {
        for (std::size_t q = 0; q < s.groups.size(); ++q)
            if (s.groups[q].name == name) return static_cast<int>(q);
        throw ScenarioError(fname, st.line, fmt::format("stage[{}].{}.group", k, key),
                            fmt::format("no [[group]] named \"{}\"", name));
    };
    for (std::size_t p = 0; p < st.prescribed_groups.size(); ++p)
        st.controls.prescribed[p].group = group_index(st.prescribed_groups[p], "prescribed");
    for (std::size_t p = 0; p < st.force_groups.size(); ++p)
        st.controls.forces[p].group = group_index(st.force_groups[p], "force");
    for (std::size_t q = 0; q < k; ++q)
        if (s.stages[q].name == st.name)
            throw ScenarioError(fname, st.line, fmt::format("stage[{}].name", k), fmt::format("two stages are named \"{}\"", st.name));
}

/// The lab's loading stage: it exists, confines a biaxial test in compression, and is recorded.
void resolve_lab_references(const Scenario& s, const std::string& fname) {
    const auto loading = std::find_if(s.stages.begin(), s.stages.end(),
                                      [&](const StageSpec& st) { return st.name == s.lab.loading_stage; });
    if (loading == s.stages.end())
        throw ScenarioError(fname, s.lab.line, "lab.loading_stage", fmt::format("no [[stage]] named \"{}\"", s.lab.loading_stage));
    const CellControl& cell = loading->controls.cell;
    if (s.lab.test == LabSpec::Test::biaxial && cell.xx.mode == StrainControl::Mode::stress && !(cell.xx.stress <= 0.0))
        throw ScenarioError(fname, loading->line, fmt::format("stage.{}.cell.stress_xx", loading->name),
                            fmt::format("the confining stress of a biaxial test is compressive or zero (the "
                                        "unconfined periodic cell): expected stress_xx <= 0 Pa (tension positive), got {:g} Pa",
                                        cell.xx.stress));
    const auto recorded = std::find_if(s.stages.begin(), s.stages.end(),
                                       [&](const StageSpec& st) { return st.name == s.output.record_from; });
    if (!s.output.record_from.empty() && recorded > loading)
        throw ScenarioError(fname, s.lab.line, "lab.loading_stage",
                            fmt::format("the loading stage \"{}\" must be recorded: output.record_from = \"{}\" comes after it",
                                        s.lab.loading_stage, s.output.record_from));
}

/// The names one table gives another (stages, groups, walls), checked once every table is read.
void resolve_references(Scenario& s, const TableReader& top) {
    const std::string fname = top.file();
    for (std::size_t k = 0; k < s.stages.size(); ++k) resolve_stage_references(s, k, fname);
    if (!s.output.cluster_report.empty() && !has_stage(s, s.output.cluster_report))
        throw ScenarioError(fname, top.line_of("output"), "output.cluster_report",
                            fmt::format("no [[stage]] named \"{}\"", s.output.cluster_report));
    if (!s.output.record_from.empty() && !has_stage(s, s.output.record_from))
        throw ScenarioError(fname, top.line_of("output"), "output.record_from",
                            fmt::format("no [[stage]] named \"{}\"", s.output.record_from));
    if (s.lab.test != LabSpec::Test::none) resolve_lab_references(s, fname);
    if (!s.experiment.wave_group.empty() && !has_group(s, s.experiment.wave_group))
        throw ScenarioError(fname, top.line_of("experiment"), "experiment.wave_group",
                            fmt::format("no [[group]] named \"{}\"", s.experiment.wave_group));
    for (const std::string& name : s.bonding.unbreakable_groups)
        if (!has_group(s, name))
            throw ScenarioError(fname, top.line_of("bonding"), "bonding.unbreakable_groups",
                                fmt::format("no [[group]] named \"{}\"", name));
    if (s.stages.empty() && s.experiment.kind != ExperimentSpec::Kind::bond_stiffness)
        throw ScenarioError(fname, top.line_of("stage"), "stage", "missing: at least one [[stage]] with a name and an end");
}

/// Whether some stage has `bond = true` (read before [bonding], whose `enabled` defaults on it).
bool cements_later(const toml::table& root) {
    bool later = false;
    if (const toml::array* stages = root["stage"].as_array())
        for (const toml::node& st : *stages)
            if (const toml::table* tt = st.as_table()) later = later || (*tt)["bond"].value_or(false);
    return later;
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
    Scenario s;
    s.path = file;
    s.overrides = overrides;
    const std::string fname = file.string();
    toml::table root = parse_with_extends(file, 0);
    for (const auto& o : overrides) apply_override(root, o, fname);
    {
        std::ostringstream text;
        text << root;
        s.definition = text.str();
    }

    TableReader top(root, "", fname);
    s.name = top.string("name", file.stem().string());
    if (top.has("name")) require_plain_name(top, "name", s.name);
    s.seed = static_cast<std::uint64_t>(top.integer("seed", s.seed, 0, INT64_MAX));
    if (auto t = top.table("time")) read_time(*t, s);
    if (auto t = top.table("experiment")) read_experiment(*t, s.experiment);
    if (auto t = top.table("packing")) read_packing(*t, s, root["bonding"].is_table());
    else if (s.experiment.kind != ExperimentSpec::Kind::bond_stiffness)
        top.fail("packing", "missing: a [packing] table (generator = random, hex, file or deposition)");
    if (auto t = top.table("material")) read_material(*t, s.material);
    const bool cement_later = cements_later(root);
    if (auto t = top.table("bonding")) read_bonding(*t, s.bonding, cement_later);
    else if (cement_later)
        top.fail("stage", "a stage with bond = true needs a [bonding] table (the rule and the cement applied then)");
    for (auto& g : top.array_of_tables("group")) s.groups.push_back(read_group(g));
    for (auto& w : top.array_of_tables("wall")) s.walls.push_back(read_wall(w));
    for (auto& r : top.array_of_tables("region")) s.regions.push_back(read_region(r));
    if (auto t = top.table("lab")) read_lab(*t, s);
    ColumnSet columns{s.regions, false, scenario_wall_names(s.packing, s.walls), s.lab.test};
    if (auto t = top.table("output")) read_output(*t, s.output, columns);
    top.table("sweep");  // a sweep's own table, read by `dembond sweep` (include/dembond/sweep.hpp)
    columns.probe = s.output.probe.has_value();
    const std::vector<std::string> column_names = series_column_names(columns);
    for (auto& st : top.array_of_tables("stage")) {
        StageSpec spec;
        read_stage(st, spec, column_names);
        s.stages.push_back(spec);
    }
    top.finish();
    resolve_references(s, top);
    return s;
}

}  // namespace dembond
