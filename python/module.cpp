// The compiled part of `import dembond` (docs/python.md): the run layer of the CLI
// (include/dembond/run.hpp, ScenarioRun) and numpy views of its World. The Pythonic surface
// (keyword arguments, run(until, every, callback), series as numpy columns) is in
// python/dembond/__init__.py; this file only exposes what needs C++.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "dembond/experiment.hpp"
#include "dembond/generate.hpp"
#include "dembond/laws.hpp"
#include "dembond/run.hpp"
#include "dembond/scenario.hpp"
#include "dembond/series.hpp"
#include "dembond/simulation.hpp"
#include "dembond/sweep.hpp"

namespace py = pybind11;
using namespace dembond;

namespace {

static_assert(sizeof(Vec2) == 2 * sizeof(double) && std::is_standard_layout_v<Vec2>,
              "numpy views of Vec2 arrays as (N, 2) doubles need two packed doubles");

/// A writable (N, 2) view of a Vec2 array, kept alive by `owner` (the run).
py::array vec2_view(std::vector<Vec2>& v, py::handle owner) {
    return py::array_t<double>({static_cast<py::ssize_t>(v.size()), py::ssize_t(2)},
                               {static_cast<py::ssize_t>(sizeof(Vec2)), static_cast<py::ssize_t>(sizeof(double))},
                               reinterpret_cast<double*>(v.data()), owner);
}
template <class T>
py::array view(std::vector<T>& v, py::handle owner) {
    return py::array_t<T>({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, v.data(), owner);
}
/// `a`, no longer writable: the views of what the engine derives or owns (radius, theta,
/// force, moment) and the copy of the masses, which docs/python.md lists as read-only (a
/// radius changed through its view ended up in final_packing.csv without its mass).
py::array read_only(py::array a) {
    a.attr("setflags")(py::arg("write") = false);
    return a;
}
template <class T>
py::array copy(const std::vector<T>& v) {
    return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}
py::array matrix(const Mat2& m) {
    py::array_t<double> a({2, 2});
    auto r = a.mutable_unchecked<2>();
    r(0, 0) = m.xx, r(0, 1) = m.xy, r(1, 0) = m.yx, r(1, 1) = m.yy;
    return a;
}

/// Copies `values` ((N, 2) or (N,) as the array) into the World's array: a shape or length
/// other than the disks' is a ValueError, never a write past the end.
void assign_vec2(std::vector<Vec2>& into, const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                 const char* name) {
    if (a.ndim() != 2 || a.shape(1) != 2 || static_cast<std::size_t>(a.shape(0)) != into.size())
        throw py::value_error(fmt::format("{}: expected an array of shape ({}, 2), got shape {}", name, into.size(),
                                          py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))).cast<std::string>()));
    auto r = a.unchecked<2>();
    for (std::size_t k = 0; k < into.size(); ++k) into[k] = {r(k, 0), r(k, 1)};
}
void assign(std::vector<double>& into, const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* name) {
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != into.size())
        throw py::value_error(fmt::format("{}: expected an array of shape ({},), got {} dimension(s) of length {}", name,
                                          into.size(), a.ndim(), a.ndim() ? a.shape(0) : 0));
    auto r = a.unchecked<1>();
    for (std::size_t k = 0; k < into.size(); ++k) into[k] = r(k);
}

/// Drives the run while `more` holds, with the GIL released; between passes the GIL is taken
/// now and then to run Python's signal handlers. Ctrl-C (KeyboardInterrupt) stops the run as the CLI's
/// Ctrl-C does (the stage ends "interrupted", files complete), then the exception is raised.
/// Returns the steps taken.
template <class More>
std::int64_t drive(ScenarioRun& run, More&& more) {
    bool interrupted = false;
    std::int64_t taken = 0;
    {
        py::gil_scoped_release free_gil;
        // the GIL is taken to look for signals every 20 ms, not every step: taking it costs
        // about as much as a step of a small sample
        using Clock = std::chrono::steady_clock;
        auto last_look = Clock::now();
        while (more(taken)) {
            if (run.advance()) ++taken;
            if (Clock::now() - last_look < std::chrono::milliseconds(20)) continue;
            last_look = Clock::now();
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() != 0) {  // KeyboardInterrupt is now pending
                interrupted = true;
                break;
            }
        }
        if (interrupted) {
            request_stop();  // the CLI's flag: the next pass ends the stage "interrupted"
            try {
                while (!run.done()) run.advance();
            } catch (...) {
                clear_stop_request();
                throw;
            }
            clear_stop_request();
        }
    }
    if (interrupted) throw py::error_already_set();
    return taken;
}

// ---- the parameters a run may change (ParameterSpec::settable) --------------------------

/// The field of `owner` that the settable number `key` of `specs` names, or null.
template <class Owner>
double* settable_field(std::span<const ParameterSpec<Owner>> specs, std::string_view key, Owner& owner) {
    const ParameterSpec<Owner>* p = find_parameter(specs, key);
    return p && p->settable && p->number ? &(owner.*p->number) : nullptr;
}

template <class Owner>
void add_settable_keys(std::vector<std::string>& keys, std::span<const ParameterSpec<Owner>> specs) {
    for (const ParameterSpec<Owner>& p : specs)
        if (p.settable) keys.push_back(p.key);
}

/// set_material's keys, in the order of the declaration.
std::vector<std::string> settable_material_keys() {
    std::vector<std::string> keys;
    for (const MaterialParameters& table : material_parameters()) add_settable_keys(keys, table.parameters);
    return keys;
}

/// set_bond_material's keys: every law's, then the shared ones.
std::vector<std::string> settable_bond_keys() {
    std::vector<std::string> keys;
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) { add_settable_keys(keys, Law::parameters()); });
    add_settable_keys(keys, BondMaterial::parameters());
    return keys;
}

/// "a, b or c".
std::string one_of(const std::vector<std::string>& keys) {
    std::string out;
    for (std::size_t k = 0; k < keys.size(); ++k) out += (k == 0 ? "" : k + 1 == keys.size() ? " or " : ", ") + keys[k];
    return out;
}

void check_disk(const ScenarioRun& run, std::int64_t k, const char* what) {
    const auto n = static_cast<std::int64_t>(const_cast<ScenarioRun&>(run).simulation().world().disks.size());
    if (k < 0 || k >= n) throw py::index_error(fmt::format("{}: disk {} is not in 0..{}", what, k, n - 1));
}

py::dict run_result(const RunResult& r) {
    py::dict d;
    d["status"] = r.status;
    d["error"] = r.error;
    d["warnings"] = r.warnings;
    d["wall_seconds"] = r.wall_seconds;
    return d;
}

/// _Run: the run: made, stepped, interrupted, finished; where it is.
void bind_run_control(py::class_<ScenarioRun>& run) {
    run
        .def(py::init([](const Scenario& s, const std::string& out, int threads, bool resume) {
                 if (s.experiment.kind != ExperimentSpec::Kind::run)
                     throw py::value_error(
                         s.experiment.kind == ExperimentSpec::Kind::sweep
                             ? fmt::format("{}: a sweep is not a single run: dembond.load_sweep(path) opens its runs, "
                                           "each a Scenario for a Simulation", s.path.string())
                             : fmt::format("{}: a bond-stiffness table is not a run: use `dembond run`", s.path.string()));
                 if (threads < 1 || threads > 256) throw py::value_error(fmt::format("threads: expected 1..256, got {}", threads));
                 RunOptions o;
                 o.out_dir = out;
                 SimulationOptions base;
                 base.threads = threads;
                 o.simulation = SimulationOptions::from_environment(base);  // the CLI's test hooks too
                 o.resume = resume;
                 py::gil_scoped_release free_gil;  // building a packing may take a while
                 return std::make_unique<ScenarioRun>(s, o);
             }),
             py::arg("scenario"), py::arg("out"), py::arg("threads") = 1, py::arg("resume") = false)
        // up to n steps; within_stage: also stop where the present stage ends
        .def("step", [](ScenarioRun& r, std::int64_t n, bool within_stage) {
                 if (n < 0) throw py::value_error(fmt::format("step: expected n >= 0, got {}", n));
                 const std::size_t stage = r.stage_index();
                 return drive(r, [&](std::int64_t taken) {
                     return taken < n && !r.done() && (!within_stage || r.stage_index() == stage);
                 });
             }, py::arg("n") = 1, py::arg("within_stage") = false)
        .def("run_stage", [](ScenarioRun& r) {
                 const std::size_t stage = r.stage_index();
                 drive(r, [&](std::int64_t) { return !r.done() && r.stage_index() == stage; });
             })
        .def("run_to_end", [](ScenarioRun& r) { drive(r, [&](std::int64_t) { return !r.done(); }); })
        .def("interrupt", [](ScenarioRun& r) {
                 request_stop();
                 while (!r.done()) r.advance();
                 clear_stop_request();
             })
        .def("finish", [](ScenarioRun& r) { return run_result(r.finish()); })
        .def("checkpoint", &ScenarioRun::checkpoint)
        .def_property_readonly("result", [](const ScenarioRun& r) { return run_result(r.result()); })
        .def_property_readonly("done", &ScenarioRun::done)
        .def_property_readonly("stage_index", &ScenarioRun::stage_index)
        .def_property_readonly("stage", [](const ScenarioRun& r) -> py::object {
            const auto& stages = r.scenario().stages;
            if (r.stage_index() >= stages.size()) return py::none();
            return py::str(stages[r.stage_index()].name);
        })
        .def_property_readonly("time", [](ScenarioRun& r) { return r.simulation().world().time; })
        .def_property_readonly("step_count", [](ScenarioRun& r) { return r.simulation().world().step; })
        .def_property_readonly("dt", [](ScenarioRun& r) { return r.simulation().world().dt; });
}

/// _Run: the World as numpy views and copies: disks, groups, bonds, contacts, the cell, the stress, the series columns.
void bind_run_state(py::class_<ScenarioRun>& run) {
    run
        // the disks: views into the World's arrays (no copies; writable where a script may edit)
        .def_property("x", [](py::object self) { return vec2_view(self.cast<ScenarioRun&>().simulation().world().disks.position, self); },
                      [](ScenarioRun& r, py::array_t<double, py::array::c_style | py::array::forcecast> a) {
                          assign_vec2(r.simulation().world().disks.position, a, "x");
                      })
        .def_property("v", [](py::object self) { return vec2_view(self.cast<ScenarioRun&>().simulation().world().disks.velocity, self); },
                      [](ScenarioRun& r, py::array_t<double, py::array::c_style | py::array::forcecast> a) {
                          assign_vec2(r.simulation().world().disks.velocity, a, "v");
                      })
        .def_property("omega", [](py::object self) { return view(self.cast<ScenarioRun&>().simulation().world().disks.omega, self); },
                      [](ScenarioRun& r, py::array_t<double, py::array::c_style | py::array::forcecast> a) {
                          assign(r.simulation().world().disks.omega, a, "omega");
                      })
        .def_property_readonly("theta", [](py::object self) { return read_only(view(self.cast<ScenarioRun&>().simulation().world().disks.theta, self)); })
        .def_property_readonly("radius", [](py::object self) { return read_only(view(self.cast<ScenarioRun&>().simulation().world().disks.radius, self)); })
        .def_property_readonly("force", [](py::object self) { return read_only(vec2_view(self.cast<ScenarioRun&>().simulation().world().disks.force, self)); })
        .def_property_readonly("moment", [](py::object self) { return read_only(view(self.cast<ScenarioRun&>().simulation().world().disks.moment, self)); })
        .def_property_readonly("mass", [](ScenarioRun& r) {  // the World keeps 1/m: a copy
            const auto& inv = r.simulation().world().disks.inv_mass;
            py::array_t<double> a(static_cast<py::ssize_t>(inv.size()));
            auto w = a.mutable_unchecked<1>();
            for (std::size_t k = 0; k < inv.size(); ++k) w(k) = 1.0 / inv[k];
            return read_only(a);  // a copy: writing it would change nothing in the run
        })
        .def_property_readonly("groups", [](ScenarioRun& r) { return r.simulation().world().group_names; })
        .def("group_mask", [](ScenarioRun& r, const std::string& name) {
            const World& w = r.simulation().world();
            const int g = w.group_index(name);
            if (g < 0) throw py::key_error(fmt::format("no group \"{}\" (groups: {})", name, fmt::join(w.group_names, ", ")));
            py::array_t<bool> a(static_cast<py::ssize_t>(w.disks.size()));
            auto m = a.mutable_unchecked<1>();
            for (std::size_t k = 0; k < w.disks.size(); ++k) m(k) = (w.disks.groups[k] >> g) & 1u;
            return a;
        })
        // bonds and contacts: copies (bonds are erased as they break, pairs change on rebuilds)
        .def("bonds", [](ScenarioRun& r) {
            const World& w = r.simulation().world();
            const BondArrays& b = w.bonds;
            std::vector<double> ratio(b.size());
            std::vector<std::uint8_t> intact(b.size());
            for (std::size_t k = 0; k < b.size(); ++k) {
                ratio[k] = b.beta[k] / b.alpha[k];
                intact[k] = b.beta[k] <= b.beta0[k];  // the crack has not grown past its initial length
            }
            py::dict d;
            d["i"] = copy(b.i), d["j"] = copy(b.j), d["beta_over_alpha"] = copy(ratio);
            d["intact"] = copy(intact).attr("astype")("bool");
            d["fn"] = copy(b.fn), d["fs"] = copy(b.fs), d["moment"] = copy(b.moment);
            d["alpha"] = copy(b.alpha), d["beta"] = copy(b.beta), d["radius"] = copy(b.radius);
            return d;
        })
        .def("contacts", [](ScenarioRun& r) {
            const World& w = r.simulation().world();
            std::vector<std::int32_t> ci, cj;
            std::vector<double> overlap, fs;
            for (std::size_t k = 0; k < w.pairs.size(); ++k) {
                const int i = w.pairs.i[k], j = w.pairs.j[k];
                const double gap = norm(w.cell.minimum_image(w.disks.position[j] - w.disks.position[i])) -
                                   w.disks.radius[i] - w.disks.radius[j];
                if (gap >= 0.0) continue;
                ci.push_back(i), cj.push_back(j), overlap.push_back(-gap), fs.push_back(w.pairs.shear_force[k]);
            }
            py::dict d;
            d["i"] = copy(ci), d["j"] = copy(cj), d["overlap"] = copy(overlap), d["fs"] = copy(fs);
            return d;
        })
        .def_property_readonly("cell", [](ScenarioRun& r) { return matrix(r.simulation().world().cell.h()); })
        .def("stress", [](ScenarioRun& r) {
            const Simulation& s = r.simulation();
            py::dict d;
            d["total"] = matrix(s.average_stress());
            d["contact"] = matrix(s.average_contact_stress());
            d["bond"] = matrix(s.average_bond_stress());
            return d;
        })
        .def("sample", [](ScenarioRun& r) {  // the series columns now, as a dict
            const auto values = r.sampler().sample(r.simulation());
            py::dict d;
            for (std::size_t k = 0; k < values.size(); ++k) d[py::str(r.sampler().names()[k])] = values[k];
            return d;
        });
}

/// _Run: what a run may change between steps: the cell, the walls, the groups' motion and forces, the damping.
void bind_run_loading(py::class_<ScenarioRun>& run) {
    run
        // changes between steps
        // all the changes of one Simulation.set_cell call, applied to a copy of the controls and
        // checked as the reader checks [stage.cell] (cell_control_problem) before any is kept:
        // a call that raised applied part of its change, and NaN and inf went through
        .def("set_cell", [](ScenarioRun& r, const std::vector<std::tuple<std::string, std::string, double>>& changes) {
            Controls c = r.simulation().controls();
            for (const auto& [component, mode, value] : changes) {
                StrainControl* sc = component == "xx" ? &c.cell.xx : component == "yy" ? &c.cell.yy : component == "xy" ? &c.cell.xy : nullptr;
                if (component == "max_rate") {  // the cap of every cell servo, 1/s
                    c.cell.max_rate = value;
                } else if (component == "pressure") {
                    if (mode == "none") c.cell.pressure.reset();
                    else if (mode == "stress") c.cell.pressure = value;
                    else throw py::value_error("set_cell: pressure takes mode \"stress\" or \"none\"");
                } else if (!sc) {
                    throw py::value_error(fmt::format("set_cell: component \"{}\": expected xx, yy, xy or pressure", component));
                } else if (mode == "rate") {
                    *sc = {StrainControl::Mode::rate, value, 0.0};
                } else if (mode == "stress") {
                    *sc = {StrainControl::Mode::stress, 0.0, value};
                } else if (mode == "none") {
                    *sc = {};
                } else {
                    throw py::value_error(fmt::format("set_cell: mode \"{}\": expected rate (1/s), stress (Pa) or none", mode));
                }
            }
            if (const auto problem = cell_control_problem(c.cell))
                throw py::value_error(fmt::format("set_cell: {}: {} (nothing was changed; set_cell merges: it changes the "
                                                  "components named and keeps the others' controls)",
                                                  problem->key, problem->message));
            r.simulation().set_controls(c);
        })
        .def("set_wall", [](ScenarioRun& r, const std::string& name, std::optional<std::pair<double, double>> velocity,
                            std::optional<double> force, std::optional<double> stress, std::optional<double> max_speed) {
            Simulation& sim = r.simulation();
            const World& w = sim.world();
            int wall = -1;
            for (std::size_t k = 0; k < w.walls.size(); ++k)
                if (w.walls[k].name == name) wall = static_cast<int>(k);
            if (wall < 0) throw py::key_error(fmt::format("set_wall: no wall \"{}\"", name));
            if ((force || stress) && !(max_speed && *max_speed > 0.0))
                throw py::value_error("set_wall: a force or stress servo needs max_speed > 0 (m/s) (nothing was changed; "
                                 "set_wall replaces the wall's whole control: give max_speed with force or stress)");
            Controls c = sim.controls();
            WallControl wc;
            wc.wall = wall;
            if (velocity) wc.velocity = {velocity->first, velocity->second};
            wc.force = force, wc.stress = stress;
            if (max_speed) wc.max_speed = *max_speed;
            std::erase_if(c.walls, [&](const WallControl& x) { return x.wall == wall; });
            c.walls.push_back(wc);
            sim.set_controls(c);
        }, py::arg("name"), py::arg("velocity") = py::none(), py::arg("force") = py::none(), py::arg("stress") = py::none(),
           py::arg("max_speed") = py::none())
        .def("fix", [](ScenarioRun& r, const std::string& group, std::pair<double, double> velocity, double omega) {
            Simulation& sim = r.simulation();
            const int g = sim.world().group_index(group);
            if (g < 0) throw py::key_error(fmt::format("fix: no group \"{}\"", group));
            Controls c = sim.controls();
            std::erase_if(c.prescribed, [&](const PrescribedVelocity& p) { return p.group == g; });
            c.prescribed.push_back({g, {velocity.first, velocity.second}, omega});
            sim.set_controls(c);
        }, py::arg("group"), py::arg("velocity") = std::pair<double, double>{0.0, 0.0}, py::arg("omega") = 0.0)
        .def("free", [](ScenarioRun& r, const std::string& group) {
            Simulation& sim = r.simulation();
            const int g = sim.world().group_index(group);
            if (g < 0) throw py::key_error(fmt::format("free: no group \"{}\"", group));
            Controls c = sim.controls();
            std::erase_if(c.prescribed, [&](const PrescribedVelocity& p) { return p.group == g; });
            sim.set_controls(c);
        })
        .def("push", [](ScenarioRun& r, const std::string& group, std::optional<std::pair<double, double>> force) {
            Simulation& sim = r.simulation();
            const int g = sim.world().group_index(group);
            if (g < 0) throw py::key_error(fmt::format("push: no group \"{}\"", group));
            if (force && !(std::isfinite(force->first) && std::isfinite(force->second)))
                throw py::value_error(fmt::format("push: force: expected two finite numbers (N/m), got ({}, {}) (nothing was "
                                                  "changed; push replaces the group's force)",
                                                  force->first, force->second));
            Controls c = sim.controls();
            std::erase_if(c.forces, [&](const GroupForce& f) { return f.group == g; });
            if (force) c.forces.push_back({g, {force->first, force->second}});
            sim.set_controls(c);
        }, py::arg("group"), py::arg("force") = py::none())
        .def("set_damping", [](ScenarioRun& r, double local) {
            if (!(local >= 0.0 && local < 1.0)) throw py::value_error(fmt::format("local_damping: expected [0, 1), got {}", local));
            Controls c = r.simulation().controls();
            c.local_damping = local;
            r.simulation().set_controls(c);
        });
}

/// _Run: the contacts' and bonds' parameters (ParameterSpec::settable), and the bonds themselves.
void bind_run_materials(py::class_<ScenarioRun>& run) {
    run
        // all the keys of one call applied to a copy of the material, kept only when every one
        // is good: a bad key raises with nothing changed (it used to leave the keys before it set)
        .def("set_material", [](ScenarioRun& r, const std::vector<std::pair<std::string, double>>& values) {
            DiskMaterial m = r.simulation().world().disk_material;
            for (const auto& [key, value] : values) {
                double* field = nullptr;
                for (const MaterialParameters& table : material_parameters())
                    if (!field) field = settable_field(table.parameters, key, m);
                if (!field)
                    throw py::key_error(fmt::format("set_material: \"{}\": expected {} (nothing was changed)", key,
                                                    one_of(settable_material_keys())));
                if (!std::isfinite(value) || value < 0.0 || ((key == "kn") && value <= 0.0))
                    throw py::value_error(fmt::format("set_material: {} = {}: expected a finite number >= 0 (kn > 0) (nothing "
                                                      "was changed; set_material merges: the keys named change, the others "
                                                      "keep their values)", key, value));
                *field = value;
            }
            r.simulation().world().disk_material = m;
            r.simulation().refresh_forces();
        })
        .def("set_bond_material", [](ScenarioRun& r, const std::vector<std::pair<std::string, double>>& values, int material) {
            auto& mats = r.simulation().world().bond_materials;
            if (material < 0 || static_cast<std::size_t>(material) >= mats.size())
                throw py::index_error(fmt::format("set_bond_material: no bond material {} ({} defined)", material, mats.size()));
            BondMaterial m = mats[material];
            for (const auto& [key, value] : values) {
                if (const auto keys = settable_bond_keys(); std::find(keys.begin(), keys.end(), key) == keys.end())
                    throw py::key_error(fmt::format("set_bond_material: \"{}\": expected {} (nothing was changed)", key,
                                                    one_of(keys)));
                // a shared field, or one of the law the material holds (T and crack_speed belong to the
                // Trent bond, tensile_strength to the linear one)
                double* field = settable_field(BondMaterial::parameters(), key, m);
                if (!field) field = std::visit([&]<class Law>(Law& law) { return settable_field(Law::parameters(), key, law); }, m.law);
                if (!field)
                    throw py::key_error(fmt::format("set_bond_material: \"{}\" is not a parameter of bond material {}, a {} bond "
                                                    "(nothing was changed)", key, material, bond_model_name(m)));
                if (!(value >= 0.0) || std::isnan(value))
                    throw py::value_error(fmt::format("set_bond_material: {} = {}: expected a number >= 0 (nothing was changed; "
                                                      "set_bond_material merges: the keys named change, the others keep their "
                                                      "values)", key, value));
                *field = value;
            }
            mats[material] = m;
        }, py::arg("values"), py::arg("material") = 0)
        .def("break_bond", [](ScenarioRun& r, std::int64_t k) {
            BondArrays& b = r.simulation().world().bonds;
            if (k < 0 || static_cast<std::size_t>(k) >= b.size())
                throw py::index_error(fmt::format("break_bond: bond {} is not in 0..{}", k, std::int64_t(b.size()) - 1));
            std::vector<std::uint8_t> flag(b.size(), 0);
            flag[static_cast<std::size_t>(k)] = 1;
            b.erase_flagged(flag);
            r.simulation().refresh_forces();
        })
        .def("add_bond", [](ScenarioRun& r, std::int64_t i, std::int64_t j, double alpha, double crack_fraction, int material) {
            check_disk(r, i, "add_bond");
            check_disk(r, j, "add_bond");
            World& w = r.simulation().world();
            if (i == j) throw py::value_error("add_bond: a bond needs two different disks");
            // one bond per pair, as the bonding rule makes them: a second one doubled the
            // cement's stiffness without a word
            for (std::size_t k = 0; k < w.bonds.size(); ++k)
                if ((w.bonds.i[k] == i && w.bonds.j[k] == j) || (w.bonds.i[k] == j && w.bonds.j[k] == i))
                    throw py::value_error(fmt::format("add_bond: disks {} and {} are already bonded (bond {})", i, j, k));
            if (material < 0 || static_cast<std::size_t>(material) >= w.bond_materials.size())
                throw py::index_error(fmt::format("add_bond: no bond material {} ({} defined; the scenario's [bonding] makes one)",
                                                  material, w.bond_materials.size()));
            if (!(alpha > 0.0 && alpha <= 1.0)) throw py::value_error(fmt::format("add_bond: alpha = {}: expected (0, 1]", alpha));
            if (!(crack_fraction >= 0.0 && crack_fraction < 1.0))
                throw py::value_error(fmt::format("add_bond: crack_fraction = {}: expected [0, 1)", crack_fraction));
            const std::size_t k = add_bond(w, material, int(i), int(j), alpha, crack_fraction, r.scenario().bonding.min_delta);
            r.simulation().refresh_forces();
            return k;
        }, py::arg("i"), py::arg("j"), py::arg("alpha") = 0.5, py::arg("crack_fraction") = 0.0, py::arg("material") = 0);
}

}  // namespace

PYBIND11_MODULE(_dembond, m) {
    m.doc() = "dembond's run layer (see the dembond package and docs/python.md)";

    // ScenarioError: a ValueError with the file, line and key of include/dembond/scenario.hpp
    static py::handle scenario_error = py::exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError).release();
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ScenarioError& e) {
            py::object err = py::reinterpret_borrow<py::object>(scenario_error)(e.what());
            err.attr("file") = e.file();
            err.attr("line") = e.line();
            err.attr("key") = e.key();
            PyErr_SetObject(scenario_error.ptr(), err.ptr());
        }
    });

    py::class_<Scenario>(m, "Scenario")
        .def_property_readonly("name", [](const Scenario& s) { return s.name; })
        .def_property_readonly("path", [](const Scenario& s) { return s.path.string(); })
        .def_property_readonly("seed", [](const Scenario& s) { return s.seed; })
        .def_property_readonly("overrides", [](const Scenario& s) { return s.overrides; })
        .def_property_readonly("stages", [](const Scenario& s) {
            std::vector<std::string> names;
            for (const StageSpec& st : s.stages) names.push_back(st.name);
            return names;
        })
        .def_property_readonly("is_plain_run", [](const Scenario& s) { return s.experiment.kind == ExperimentSpec::Kind::run; })
        .def_property_readonly("kind", [](const Scenario& s) {  // [experiment] kind, as the file names it
            switch (s.experiment.kind) {
                case ExperimentSpec::Kind::run: return "run";
                case ExperimentSpec::Kind::bond_stiffness: return "bond-stiffness";
                case ExperimentSpec::Kind::sweep: return "sweep";
            }
            return "run";
        })
        .def("__repr__", [](const Scenario& s) { return fmt::format("<dembond.Scenario {} ({})>", s.name, s.path.string()); });

    m.attr("__version__") = DEMBOND_VERSION;  // the project's version (CMakeLists.txt)

    m.def("_load", [](const std::string& path, const std::vector<std::string>& sets) { return load_scenario(path, sets); },
          py::arg("path"), py::arg("sets"));
    // the runs of a sweep experiment ([experiment] kind = "sweep"), each a plain run, as
    // `dembond run` of the file runs them: (label, value, overrides, scenario)
    m.def("_experiment_sweep_cases", [](const Scenario& base) {
        std::vector<std::tuple<std::string, double, std::vector<std::string>, Scenario>> out;
        for (const ExperimentSweepCase& c : experiment_sweep_cases(base, base.overrides)) {
            Scenario sc = load_scenario(base.path, c.overrides);
            sc.experiment.kind = ExperimentSpec::Kind::run;  // one run of the sweep (src/run/study/experiment.cpp)
            out.emplace_back(c.label, c.value, c.overrides, std::move(sc));
        }
        return out;
    });
    // a `dembond sweep` file's [sweep] table, read and checked as the CLI reads it:
    // (scenario file, keys, [(folder, values as TOML text, overrides)])
    m.def("_sweep_file", [](const std::string& path) {
        const SweepSpec spec = read_sweep(path);
        std::vector<std::string> keys;
        for (const SweepKey& k : spec.keys) keys.push_back(k.key);
        std::vector<std::tuple<std::string, std::vector<std::string>, std::vector<std::string>>> cases;
        for (const SweepCase& c : sweep_cases(spec)) cases.emplace_back(c.folder, c.values, c.overrides);
        return std::make_tuple(spec.scenario.string(), keys, cases);
    });

    py::class_<ScenarioRun> run(m, "_Run");
    bind_run_control(run);
    bind_run_state(run);
    bind_run_loading(run);
    bind_run_materials(run);
}
