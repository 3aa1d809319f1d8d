// Gravity deposition (paper §4: new disks settle on top of the others): disks are dropped
// in batches into a box of three walls and the engine runs until each batch is at rest.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dembond/generate.hpp"
#include "dembond/simulation.hpp"

namespace dembond {

namespace {
double top_of(const World& w) {
    double top = 0.0;
    for (std::size_t k = 0; k < w.disks.size(); ++k) top = std::max(top, w.disks.position[k].y + w.disks.radius[k]);
    return top;
}
}  // namespace

void generate_deposition(World& world, const PackingSpec& spec, const DiskMaterial& material, Random& rng) {
    const double width = spec.width;
    const double rmax = spec.radius.max;
    const int per_row = std::max(1, static_cast<int>(width / (2.2 * rmax)));
    const int batch = spec.batch > 0 ? spec.batch : per_row;
    world.cell = Cell::rectangle(width, width, false, false);
    world.disk_material = material;
    world.walls = {Wall{"floor", {0.0, 0.0}, {0.0, 1.0}, {}, true, {}},
                   Wall{"left", {0.0, 0.0}, {1.0, 0.0}, {}, true, {}},
                   Wall{"right", {width, 0.0}, {-1.0, 0.0}, {}, true, {}}};
    Controls settle;
    settle.gravity = {0.0, -spec.gravity};
    settle.local_damping = spec.settle_damping;
    settle.viscous_damping = 0.3;

    int placed = 0;
    while (placed < spec.count) {
        // a new row of disks above the current top, spread along the box without overlap
        const int n = std::min(batch, spec.count - placed);
        const double top_before = placed > 0 ? top_of(world) : 0.0;
        const double y0 = top_before + 1.5 * rmax;
        const double slot = width / n;
        for (int k = 0; k < n; ++k) {
            const double r = rng.draw(spec.radius);
            const double room = std::max(0.0, slot - 2.0 * r);
            const double x = k * slot + r + room * rng.uniform();
            const double y = y0 + r + 0.5 * rmax * rng.uniform();
            world.add_disk({x, y}, r, material.density);
        }
        placed += n;
        // settle: fall time from the drop height plus a relaxation time, then until quiet
        Simulation sim(std::move(world));
        sim.set_controls(settle);
        sim.world().dt = sim.stable_time_step(0.2);
        // the new row falls from y0 (+ up to 2 rmax) onto the pile below it, not onto the floor:
        // waiting for a fall from y0 to the floor cost ~100k idle steps per batch
        const double fall = std::sqrt(2.0 * (y0 + 2 * rmax - top_before) / spec.gravity);
        const std::int64_t max_steps = static_cast<std::int64_t>(20.0 * fall / sim.world().dt) + 1000;
        double weight = 0.0;
        for (std::size_t k = 0; k < sim.world().disks.size(); ++k) weight += sim.world().disks.mass(k) * spec.gravity;
        std::int64_t s = 0;
        for (; s < max_steps; ++s) {
            if (s % 1000 == 0) check_set_up_interrupt();
            sim.step();
            if (s > fall / sim.world().dt && s % 50 == 0) {
                // at rest: kinetic energy tiny against the potential energy of one radius of fall
                if (kinetic_energy(sim.world()) < 1e-6 * weight * rmax) break;
            }
        }
        world = std::move(sim.world());
    }
    for (auto& v : world.disks.velocity) v = Vec2{};
    std::fill(world.disks.omega.begin(), world.disks.omega.end(), 0.0);
    std::fill(world.disks.theta.begin(), world.disks.theta.end(), 0.0);
    world.pairs.clear();
    world.time = 0.0;
    world.step = 0;
    world.damping_work = world.boundary_work = world.friction_work = 0.0;
    // a cell that spans the deposit (open along both axes; used only for drawing)
    world.cell = Cell::rectangle(width, std::max(top_of(world), 2 * rmax), false, false);
}

}  // namespace dembond
