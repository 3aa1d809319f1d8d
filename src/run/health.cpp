#include "run/health.hpp"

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
    const double dt2 = w.dt * w.dt, f2 = limits_.max_step_fraction * limits_.max_step_fraction;
    const Vec2* x = d.position.data();
    const Vec2* v = d.velocity.data();
    const Vec2* f = d.force.data();
    const double* om = d.omega.data();
    const double* m = d.moment.data();
    const double* r = d.radius.data();
    const double lox = lo_[0], hix = hi_[0], loy = lo_[1], hiy = hi_[1];
    int ok = 1;
    for (std::size_t k = 0; k < n; ++k) {
        const double step2 = (v[k].x * v[k].x + v[k].y * v[k].y) * dt2;
        ok &= finite(x[k].x) & finite(x[k].y) & finite(v[k].x) & finite(v[k].y) & finite(f[k].x) & finite(f[k].y) &
              finite(om[k]) & finite(m[k]) & (step2 <= f2 * r[k] * r[k]) & (x[k].x >= lox) & (x[k].x <= hix) &
              (x[k].y >= loy) & (x[k].y <= hiy);
    }
    if (!ok) report(w);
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
