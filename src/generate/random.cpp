// Packing generators that need no dynamics: random sequential addition, lattice, file.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dembond/generate.hpp"
#include "dembond/stop.hpp"
#include "scenario/input_files.hpp"

namespace dembond {

std::uint64_t Random::next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void check_set_up_interrupt() {
    if (stop_requested()) throw SetUpInterrupted("interrupted while the packing was being set up");
}

void generate_random(World& world, const PackingSpec& spec, double density, Random& rng) {
    // without disks there is no cell to size (radii.front() below would read past the end)
    if (spec.count < 1)
        throw std::runtime_error(fmt::format("random packing: expected a count >= 1 of disks, got {}", spec.count));
    std::vector<double> radii(spec.count);
    for (double& r : radii) r = rng.draw(spec.radius);
    // place the largest first: random sequential addition jams later for big disks
    std::sort(radii.begin(), radii.end(), std::greater<>());
    double solid = 0.0;
    for (double r : radii) solid += std::numbers::pi * r * r;
    const double area = solid / spec.solid_fraction;
    const double width = std::sqrt(area * spec.aspect), height = area / width;
    world.cell = Cell::rectangle(width, height, spec.periodic, spec.periodic);
    const double rmax = radii.front();

    // a grid of buckets of side >= 2 rmax for the overlap test
    const int nx = std::max(1, static_cast<int>(width / (2.0 * rmax)));
    const int ny = std::max(1, static_cast<int>(height / (2.0 * rmax)));
    std::vector<std::vector<int>> bucket(static_cast<std::size_t>(nx) * ny);
    auto bucket_of = [&](Vec2 p) {
        const int bx = std::clamp(static_cast<int>(p.x / width * nx), 0, nx - 1);
        const int by = std::clamp(static_cast<int>(p.y / height * ny), 0, ny - 1);
        return std::pair{bx, by};
    };
    const int attempts = 20000;
    for (std::size_t k = 0; k < radii.size(); ++k) {
        if (k % 1024 == 0) check_set_up_interrupt();
        const double r = radii[k];
        bool placed = false;
        for (int a = 0; a < attempts && !placed; ++a) {
            Vec2 p{rng.uniform(0.0, width), rng.uniform(0.0, height)};
            if (!spec.periodic) {  // keep disks inside an open box
                p.x = r + (width - 2 * r) * (p.x / width);
                p.y = r + (height - 2 * r) * (p.y / height);
            }
            const auto [bx, by] = bucket_of(p);
            bool free = true;
            for (int dy = -1; dy <= 1 && free; ++dy)
                for (int dx = -1; dx <= 1 && free; ++dx) {
                    int x = bx + dx, y = by + dy;
                    if (spec.periodic) { x = (x + nx) % nx; y = (y + ny) % ny; }
                    else if (x < 0 || y < 0 || x >= nx || y >= ny) continue;
                    for (int q : bucket[static_cast<std::size_t>(x) + static_cast<std::size_t>(nx) * y]) {
                        const double reach = r + world.disks.radius[q];
                        if (norm2(world.cell.minimum_image(world.disks.position[q] - p)) < reach * reach) {
                            free = false;
                            break;
                        }
                    }
                }
            if (!free) continue;
            const std::size_t id = world.add_disk(p, r, density);
            bucket[static_cast<std::size_t>(bx) + static_cast<std::size_t>(nx) * by].push_back(static_cast<int>(id));
            placed = true;
        }
        if (!placed)
            throw std::runtime_error(fmt::format(
                "random packing: could not place disk {} of {} at solid fraction {:g} after {} attempts; "
                "random sequential addition jams near 0.54, use a lower solid_fraction and compact",
                k + 1, radii.size(), spec.solid_fraction, attempts));
    }
}

void generate_hex(World& world, const PackingSpec& spec, double density) {
    const double a = spec.spacing, row = a * std::sqrt(3.0) / 2.0;
    const double width = spec.nx * a, height = spec.ny * row;
    world.cell = Cell::rectangle(width, height, spec.periodic, spec.periodic);
    Random rng(12345);
    for (int j = 0; j < spec.ny; ++j)
        for (int i = 0; i < spec.nx; ++i) {
            if (i == 0) check_set_up_interrupt();
            const Vec2 p{(i + 0.5 * (j % 2) + 0.25) * a, (j + 0.5) * row};
            world.add_disk(p, spec.radius.constant() ? spec.radius.min : rng.draw(spec.radius), density);
        }
}

namespace {
/// packing.crop: a disk is kept when its centre lies inside the shape.
bool crop_keeps(const PackingSpec::Crop& c, Vec2 p) {
    switch (c.shape) {
        case PackingSpec::Crop::Shape::rectangle: return p.x >= c.xmin && p.x <= c.xmax && p.y >= c.ymin && p.y <= c.ymax;
        case PackingSpec::Crop::Shape::disk: {
            // a flat of width w = flats * 2R lies where the chord is w wide: |y - yc| <= sqrt(R^2 - (w/2)^2)
            const double half_flat = c.flats * c.radius;
            const double reach = std::sqrt(c.radius * c.radius - half_flat * half_flat);
            return norm2(p - c.centre) <= c.radius * c.radius && std::abs(p.y - c.centre.y) <= reach;
        }
        default: return true;
    }
}
}  // namespace

void generate_from_file(World& world, const PackingSpec& spec, double density) {
    const std::string name = spec.file.string();
    // a regular file only (a FIFO would block), lines of at most 4096 bytes (/dev/zero was one
    // endless line)
    if (const std::string why = input::not_a_regular_file(spec.file); !why.empty()) throw ScenarioError(name, 0, "", why);
    std::ifstream in(spec.file);
    if (!in) throw ScenarioError(name, 0, "", "cannot open the packing file");
    input::LineReader lines(in, name);
    std::string line;
    int lineno = 0, cx = -1, cy = -1, cr = -1;
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;     // disk extents
    double cxmin = 1e300, cxmax = -1e300, cymin = 1e300, cymax = -1e300;  // centres
    double sxmin = 1e300, sxmax = -1e300, symin = 1e300, symax = -1e300;  // the whole sample, before a crop
    while (lines.next(line)) {
        lineno = lines.line();
        if (lineno % 4096 == 0) check_set_up_interrupt();
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) {
            c.erase(0, c.find_first_not_of(" \t\r"));
            c.erase(c.find_last_not_of(" \t\r") + 1);
            cells.push_back(c);
        }
        if (cx < 0) {  // header row
            for (std::size_t k = 0; k < cells.size(); ++k) {
                int* column = cells[k] == "x" ? &cx : cells[k] == "y" ? &cy : cells[k] == "r" || cells[k] == "radius" ? &cr
                                                                                                                : nullptr;
                if (!column) continue;
                // a repeated column is refused, not read from its last place (x,y,r,x read the
                // fourth column as x)
                if (*column >= 0)
                    throw ScenarioError(name, lineno, "",
                                        fmt::format("the header names the column {} twice (columns {} and {}): expected "
                                                    "each of x, y and r once",
                                                    cells[k], *column + 1, k + 1));
                *column = static_cast<int>(k);
            }
            if (cx < 0 || cy < 0 || cr < 0)
                throw ScenarioError(name, lineno, "", "expected a header row naming the columns x, y and r (m)");
            continue;
        }
        double v[3];
        const int col[3] = {cx, cy, cr};
        for (int c = 0; c < 3; ++c) {
            try {
                if (col[c] >= static_cast<int>(cells.size())) throw std::invalid_argument("missing");
                std::size_t used = 0;
                v[c] = std::stod(cells[col[c]], &used);
                if (used != cells[col[c]].size()) throw std::invalid_argument("trailing");
            } catch (const std::exception&) {
                throw ScenarioError(name, lineno, c == 0 ? "x" : c == 1 ? "y" : "r",
                                    "expected a number in m");
            }
            // stod reads "inf" and "nan": a disk at x = inf passed `check` and failed the run
            if (!std::isfinite(v[c]))
                throw ScenarioError(name, lineno, c == 0 ? "x" : c == 1 ? "y" : "r",
                                    fmt::format("expected a finite number in m, got {}", cells[col[c]]));
        }
        if (!(v[2] > 0.0)) throw ScenarioError(name, lineno, "r", fmt::format("expected a radius > 0 m, got {:g}", v[2]));
        const Vec2 at = Vec2{v[0], v[1]} - spec.origin;
        sxmin = std::min(sxmin, v[0] - v[2]); sxmax = std::max(sxmax, v[0] + v[2]);
        symin = std::min(symin, v[1] - v[2]); symax = std::max(symax, v[1] + v[2]);
        if (!crop_keeps(spec.crop, at + spec.origin)) continue;
        world.add_disk(at, v[2], density);
        xmin = std::min(xmin, at.x - v[2]); xmax = std::max(xmax, at.x + v[2]);
        ymin = std::min(ymin, at.y - v[2]); ymax = std::max(ymax, at.y + v[2]);
        cxmin = std::min(cxmin, at.x); cxmax = std::max(cxmax, at.x);
        cymin = std::min(cymin, at.y); cymax = std::max(cymax, at.y);
    }
    {  // a specimen cut larger than the sample would have a straight edge of nothing
        const auto& c = spec.crop;
        double lo[2] = {c.xmin, c.ymin}, hi[2] = {c.xmax, c.ymax};
        if (c.shape == PackingSpec::Crop::Shape::disk) {
            lo[0] = c.centre.x - c.radius; hi[0] = c.centre.x + c.radius;
            lo[1] = c.centre.y - c.radius; hi[1] = c.centre.y + c.radius;
        }
        if (c.shape != PackingSpec::Crop::Shape::none &&
            (lo[0] < sxmin || hi[0] > sxmax || lo[1] < symin || hi[1] > symax))
            throw ScenarioError(spec.scenario_file, c.line, "packing.crop",
                                fmt::format("the specimen [{:g}, {:g}] x [{:g}, {:g}] m is larger than the sample in {}, "
                                            "which spans [{:g}, {:g}] x [{:g}, {:g}] m",
                                            lo[0], hi[0], lo[1], hi[1], name, sxmin, sxmax, symin, symax));
    }
    if (world.disks.size() == 0)
        throw ScenarioError(name, lineno, "", spec.crop.shape == PackingSpec::Crop::Shape::none
                                                   ? "no disks in the packing file"
                                                   : "no disk centre lies inside packing.crop");
    if (spec.cell) {
        // an explicit cell: the disk centres must lie in it (a disk may overhang its edge)
        const Vec2 L = *spec.cell;
        if (cxmin < 0.0 || cymin < 0.0 || cxmax >= L.x || cymax >= L.y)
            throw ScenarioError(name, 0, "packing.cell",
                                fmt::format("every disk centre (x, y) - origin must lie in [0, Lx) x [0, Ly) = [0, {:g}) x [0, {:g}) m; "
                                            "the centres span [{:g}, {:g}] x [{:g}, {:g}] m",
                                            L.x, L.y, cxmin, cxmax, cymin, cymax));
        world.cell = Cell::rectangle(L.x, L.y, spec.periodic, spec.periodic);
        return;
    }
    // no cell given: it spans the disks from the origin; periodic only if asked (and then the
    // cell's edge is the outermost disk surface, which leaves a seam: give cell = [Lx, Ly])
    world.cell = Cell::rectangle(std::max(xmax, 1e-300), std::max(ymax, 1e-300), spec.periodic, spec.periodic);
    if (spec.periodic && (xmin < 0.0 || ymin < 0.0))
        throw ScenarioError(name, 0, "", fmt::format("a periodic packing file without packing.cell must have every disk "
                                                     "inside x - r >= 0 and y - r >= 0 (m); the disks reach down to "
                                                     "x = {:g}, y = {:g} m. Give cell = [Lx, Ly] (and origin)",
                                                     xmin, ymin));
}

}  // namespace dembond
