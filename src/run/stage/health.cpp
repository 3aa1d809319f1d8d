#include "run/stage/health.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "dembond/output.hpp"

namespace dembond {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const char* const kAdvice = "lower time.dt or time.safety, or check the scenario's loads and stiffnesses";
// |x| <= DBL_MAX is false for inf and NaN: a comparison, so the loops below vectorise
// (std::isfinite does not always, and a sum of x - x is not reassociated without -ffast-math)
inline bool finite(double x) { return std::abs(x) <= DBL_MAX; }
}  // namespace

HealthMonitor::HealthMonitor(const World& w, HealthLimits limits) : limits_(limits) {
    const auto& d = w.disks;
    double lo[2] = {kInf, kInf}, hi[2] = {-kInf, -kInf};
    for (std::size_t k = 0; k < d.size(); ++k) {
        lo[0] = std::min(lo[0], d.position[k].x - d.radius[k]);
        hi[0] = std::max(hi[0], d.position[k].x + d.radius[k]);
        lo[1] = std::min(lo[1], d.position[k].y - d.radius[k]);
        hi[1] = std::max(hi[1], d.position[k].y + d.radius[k]);
    }
    const Mat2& h = w.cell.h();
    const double cell_extent[2] = {std::abs(h.xx) + std::abs(h.xy), std::abs(h.yx) + std::abs(h.yy)};
    for (int a = 0; a < 2; ++a) {
        if (w.cell.periodic(a) || d.size() == 0 || !finite(lo[a]) || !finite(hi[a])) {
            lo_[a] = -kInf;
            hi_[a] = kInf;
            continue;
        }
        const double centre = 0.5 * (lo[a] + hi[a]);
        const double extent = std::max({hi[a] - lo[a], hi[1 - a] - lo[1 - a], finite(cell_extent[a]) ? cell_extent[a] : 0.0});
        lo_[a] = centre - limits_.domain_factor * extent;
        hi_[a] = centre + limits_.domain_factor * extent;
    }
}

void HealthMonitor::check_step(const World& w) const {
    const auto& d = w.disks;
    const std::size_t n = d.size();
    const double dt = w.dt, dt2 = w.dt * w.dt, f2 = limits_.max_step_fraction * limits_.max_step_fraction;
    const Vec2* x = d.position.data();
    const Vec2* v = d.velocity.data();
    const Vec2* f = d.force.data();
    const double* om = d.omega.data();
    const double* m = d.moment.data();
    const double* r = d.radius.data();
    const double* im = d.inv_mass.data();
    const double* ii = d.inv_inertia.data();
    const double frac = limits_.max_step_fraction;
    const double lox = lo_[0], hix = hi_[0], loy = lo_[1], hiy = hi_[1];
    int ok = 1;
    for (std::size_t k = 0; k < n; ++k) {
        // squares of lengths, scaled before they are squared: no square root in the loop, and
        // no overflow of a large force or speed whose step is small (f^2 of 1e200 N/m was inf)
        const double sx = v[k].x * dt, sy = v[k].y * dt;
        const double step2 = sx * sx + sy * sy;
        const double spin = om[k] * dt;
        const double kx = f[k].x * (dt2 * im[k]), ky = f[k].y * (dt2 * im[k]);
        const double kick2 = kx * kx + ky * ky;
        const double turn_kick = std::abs(m[k]) * dt2 * ii[k];
        ok &= finite(x[k].x) & finite(x[k].y) & finite(v[k].x) & finite(v[k].y) & finite(f[k].x) & finite(f[k].y) &
              finite(om[k]) & finite(m[k]) & (step2 <= f2 * r[k] * r[k]) & (std::abs(spin) <= frac) & (kick2 <= f2 * r[k] * r[k]) &
              (turn_kick <= frac) & (x[k].x >= lox) & (x[k].x <= hix) & (x[k].y >= loy) & (x[k].y <= hiy);
    }
    if (!ok) report(w);
    // two walls that face each other and have crossed leave the sample no room: its volume is
    // then clamped (measurement_volume), and the stress read 2e303 Pa while the disks still
    // moved within the limits above. A few walls: a plain loop.
    for (std::size_t a = 0; a < w.walls.size(); ++a)
        for (std::size_t b = a + 1; b < w.walls.size(); ++b) {
            const Wall& p = w.walls[a];
            const Wall& q = w.walls[b];
            if (!p.active || !q.active || !(dot(p.normal, q.normal) < -0.99)) continue;
            const double gap = dot(q.point - p.point, p.normal);
            if (!(gap > 0.0))
                throw RunDiverged(fmt::format("the run diverged at step {} (t = {:g} s): the walls {} and {} have crossed: "
                                              "the gap between them is {:g} m, the sample has no room (a wall driven "
                                              "through it); check the walls' velocities and the stage's end",
                                              w.step, w.time, p.name, q.name, gap));
        }
}

void HealthMonitor::report(const World& w) const {
    const auto& d = w.disks;
    auto fail = [&](std::size_t k, const std::string& what) {
        throw RunDiverged(fmt::format("the run diverged at step {} (t = {:g} s): disk {}: {}; {}", w.step, w.time, k, what,
                                      kAdvice));
    };
    for (std::size_t k = 0; k < d.size(); ++k) {
        const struct {
            const char* name;
            double value;
        } values[] = {{"position.x", d.position[k].x}, {"position.y", d.position[k].y},
                      {"velocity.x", d.velocity[k].x}, {"velocity.y", d.velocity[k].y},
                      {"omega", d.omega[k]},           {"force.x", d.force[k].x},
                      {"force.y", d.force[k].y},       {"moment", d.moment[k]}};
        for (const auto& q : values)
            if (!finite(q.value)) fail(k, fmt::format("{} = {} (not finite)", q.name, format_number(q.value)));
    }
    for (std::size_t k = 0; k < d.size(); ++k) {
        const double speed = std::hypot(d.velocity[k].x, d.velocity[k].y);  // no overflow of the squares
        const double step = speed * w.dt;
        if (!(step <= limits_.max_step_fraction * d.radius[k]))
            fail(k, fmt::format("moved {:.3g} of its radius in one step (|velocity| = {:g} m/s, |velocity| dt = {:g} m, "
                                "radius {:g} m; the limit is {:g})",
                                step / d.radius[k], speed, step, d.radius[k], limits_.max_step_fraction));
    }
    for (std::size_t k = 0; k < d.size(); ++k) {
        const double turn = std::abs(d.omega[k]) * w.dt;
        if (!(turn <= limits_.max_step_fraction))
            fail(k, fmt::format("its rim moved {:.3g} of its radius in one step: it spins {:.3g} rad per step (omega = "
                                "{:g} rad/s; the limit is {:g})",
                                turn, turn, d.omega[k], limits_.max_step_fraction));
    }
    for (std::size_t k = 0; k < d.size(); ++k) {
        const double force = std::hypot(d.force[k].x, d.force[k].y);
        const double kick = std::hypot(d.force[k].x * (w.dt * w.dt * d.inv_mass[k]), d.force[k].y * (w.dt * w.dt * d.inv_mass[k]));
        if (!(kick <= limits_.max_step_fraction * d.radius[k]))
            fail(k, fmt::format("its force alone moves it {:.3g} of its radius in one step (|force| = {:g} N/m, "
                                "|force| dt^2 / mass = {:g} m; the limit is {:g}): an overlap of many radii",
                                kick / d.radius[k], force, kick, limits_.max_step_fraction));
        const double turn_kick = std::abs(d.moment[k]) * w.dt * w.dt * d.inv_inertia[k];
        if (!(turn_kick <= limits_.max_step_fraction))
            fail(k, fmt::format("its moment alone turns its rim {:.3g} of its radius in one step (moment = {:g} N m/m, "
                                "|moment| dt^2 / inertia = {:g} rad; the limit is {:g})",
                                turn_kick, d.moment[k], turn_kick, limits_.max_step_fraction));
    }
    for (std::size_t k = 0; k < d.size(); ++k)
        for (int a = 0; a < 2; ++a) {
            const double c = a == 0 ? d.position[k].x : d.position[k].y;
            if (!(c >= lo_[a] && c <= hi_[a]))
                fail(k, fmt::format("position.{} = {:g} m left the domain (the open axis is bounded by [{:g}, {:g}] m, "
                                    "{:g} times the packing's extent)",
                                    a == 0 ? 'x' : 'y', c, lo_[a], hi_[a], limits_.domain_factor));
        }
    throw RunDiverged(fmt::format("the run diverged at step {}", w.step));  // not reached: the pass failed somewhere
}

bool HealthMonitor::is_energy_column(const std::string& name) {
    return name == "ke" || name.rfind("e_", 0) == 0 || name.rfind("w_", 0) == 0;
}

void HealthMonitor::check_row(const World& w, const std::vector<std::string>& names,
                              const std::vector<double>& values) const {
    for (std::size_t k = 0; k < names.size() && k < values.size(); ++k)
        if (is_energy_column(names[k]) && !finite(values[k]))
            throw RunDiverged(fmt::format("the run diverged at step {} (t = {:g} s): series column {} = {} (not finite); {}",
                                          w.step, w.time, names[k], format_number(values[k]), kAdvice));
}

}  // namespace dembond
