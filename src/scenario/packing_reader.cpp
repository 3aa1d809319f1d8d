// A scenario's [packing] (docs/scenario.md): which generator, and its keys.
#include "scenario/packing_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "scenario/input_files.hpp"

namespace dembond::scenario_detail {

void read_packing(TableReader& t, Scenario& s, bool bonded) {
    PackingSpec& p = s.packing;
    const std::string kind = t.string("generator", "random", {"random", "hex", "file", "deposition"});
    p.kind = kind == "hex" ? PackingSpec::Kind::hex
             : kind == "file" ? PackingSpec::Kind::file
             : kind == "deposition" ? PackingSpec::Kind::deposition
                                    : PackingSpec::Kind::random;
    p.count = static_cast<int>(t.integer("count", p.count, 0, 100'000'000));
    p.radius = t.distribution("radius", {0.0, 0.0}, Range::positive("m"));
    p.solid_fraction = t.number("solid_fraction", p.solid_fraction, {0.0, 0.54, true, false, ""});
    p.aspect = t.number("aspect", p.aspect, Range::positive(""));
    p.nx = static_cast<int>(t.integer("nx", p.nx, 0, 100'000));
    p.ny = static_cast<int>(t.integer("ny", p.ny, 0, 100'000));
    p.spacing = t.number("spacing", p.spacing, Range::positive("m"));
    p.periodic = t.boolean("periodic", kind != "deposition");
    const std::string file = t.string("file", "");
    p.width = t.number("width", p.width, Range::positive("m"));
    p.gravity = t.number("gravity", p.gravity, Range::positive("m/s^2"));
    p.batch = static_cast<int>(t.integer("batch", p.batch, 0, 1'000'000));
    p.settle_damping = t.number("settle_damping", p.settle_damping, Range::half_open(0.0, 1.0, ""));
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
    // a box narrower than one disk holds none side by side (a width far below one radius was
    // accepted without a word)
    if (kind == "deposition" && p.radius.max > 0.0 && p.width < 2.0 * p.radius.max)
        t.fail("width", fmt::format("expected a box width >= 2 radius = {:g} m (one disk across), got {:g} m",
                                    2.0 * p.radius.max, p.width));
    if (t.has("cell") && kind != "file") t.fail("cell", "only with generator = \"file\" (the other generators make their cell)");
    if (t.has("origin") && kind != "file") t.fail("origin", "only with generator = \"file\"");
    if (t.has("cell")) {
        const Vec2 cell = t.vec2("cell", {0.0, 0.0}, "m");
        if (!(cell.x > 0.0 && cell.y > 0.0) || !std::isfinite(cell.x) || !std::isfinite(cell.y))
            t.fail("cell", fmt::format("expected [Lx, Ly] with both > 0 m, got [{:g}, {:g}]", cell.x, cell.y));
        p.cell = cell;
    }
    p.origin = t.vec2("origin", {0.0, 0.0}, "m");
    if (auto c = t.table("crop")) {
        auto& crop = p.crop;
        crop.line = c->line();
        const std::string shape = c->string("shape", "", {"rectangle", "disk"});
        if (shape == "rectangle") {
            crop.shape = PackingSpec::Crop::Shape::rectangle;
            crop.xmin = c->required_number("xmin", Range::any("m"));
            crop.xmax = c->required_number("xmax", Range::any("m"));
            crop.ymin = c->required_number("ymin", Range::any("m"));
            crop.ymax = c->required_number("ymax", Range::any("m"));
            if (!(crop.xmax > crop.xmin)) c->fail("xmax", "expected xmax > xmin (m)");
            if (!(crop.ymax > crop.ymin)) c->fail("ymax", "expected ymax > ymin (m)");
        } else if (shape == "disk") {
            crop.shape = PackingSpec::Crop::Shape::disk;
            crop.centre = c->vec2("centre", {0.0, 0.0}, "m");
            crop.radius = c->required_number("radius", Range::positive("m"));
            crop.flats = c->number("flats", crop.flats, Range::half_open(0.0, 1.0, "(fraction of the diameter)"));
        } else {
            c->fail("shape", "missing: expected \"rectangle\" (xmin, xmax, ymin, ymax) or \"disk\" (centre, radius)");
        }
        c->finish();
        p.periodic = false;  // a cut specimen has free sides
    }
    // keys of another generator are refused, not silently ignored
    {
        const std::vector<std::pair<const char*, std::vector<std::string>>> owners = {
            {"count", {"random", "deposition"}}, {"radius", {"random", "deposition", "hex"}},
            {"solid_fraction", {"random"}},      {"aspect", {"random"}},
            {"nx", {"hex"}},                     {"ny", {"hex"}},
            {"spacing", {"hex"}},                {"file", {"file"}},
            {"width", {"deposition"}},           {"gravity", {"deposition"}},
            {"batch", {"deposition"}},           {"settle_damping", {"deposition"}},
            {"crop", {"file"}}};
        for (const auto& [key, generators] : owners)
            if (t.has(key) && std::find(generators.begin(), generators.end(), kind) == generators.end()) {
                std::string list;
                for (const auto& g : generators) list += (list.empty() ? "" : ", ") + g;
                t.fail(key, fmt::format("not a key of generator = \"{}\" (it belongs to: {})", kind, list));
            }
    }
    if (kind == "file") {
        p.scenario_file = t.file_of("file");
        if (file.empty()) t.fail("file", "missing: expected the path of a CSV file with columns x, y, r (m)");
        // relative to the file that names it: a variant in another folder that `extends` a
        // test keeps the test's packing (a --set value: relative to the scenario)
        const std::string origin = p.scenario_file;
        const bool from_file = !origin.empty() && !scenario_detail::is_override_origin(origin);
        p.file = (from_file ? std::filesystem::path(origin).parent_path() : s.path.parent_path()) / file;
        if (!std::filesystem::exists(p.file))
            t.fail("file", fmt::format("file not found: {}", p.file.string()));
        if (const std::string why = input::not_a_regular_file(p.file); !why.empty())
            t.fail("file", fmt::format("{}: {}", p.file.string(), why));
    }
    // too many disks for this machine: refused before the packing is built (it once built for
    // 40 s, then failed on an allocation)
    const std::uint64_t disks = kind == "hex" ? std::uint64_t(p.nx) * std::uint64_t(p.ny)
                                : needs_count ? std::uint64_t(p.count)
                                              : 0;
    const std::uint64_t need = input::estimated_set_up_memory(disks, bonded), have = input::machine_memory();
    if (disks > 0 && need > have)
        t.fail(kind == "hex" ? "nx" : "count",
               fmt::format("{} disks need about {:.3g} GB to set up{}, more than the {:.3g} GB of this machine", disks,
                           double(need) * 1e-9, bonded ? " with their bonds" : "", double(have) * 1e-9));
    t.finish();
}

}  // namespace dembond::scenario_detail
