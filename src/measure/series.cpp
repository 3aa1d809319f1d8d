#include "dembond/series.hpp"

#include <algorithm>
#include <cmath>

namespace dembond {

namespace {
const char* const kBaseColumns[] = {"ev", "e11", "e22", "e12", "gamma", "p", "p_contact", "p_bond",
                                    "s11", "s22", "s12", "tau", "volume", "ke", "e_contact", "e_bond",
                                    "w_fracture", "w_surface", "w_damping", "w_friction", "w_boundary",
                                    "bonds_intact", "bonds_broken", "clusters", "contacts"};
}

std::vector<std::string> SeriesSampler::column_names(const std::vector<Region>& regions, bool probe) {
    std::vector<std::string> names;
    for (const char* c : kBaseColumns) names.emplace_back(c);
    for (const Region& r : regions) {
        names.push_back("vx_" + r.name);
        names.push_back("vy_" + r.name);
    }
    if (probe)
        for (const char* c : {"displacement", "force", "beta_over_alpha", "shear_force", "moment"}) names.emplace_back(c);
    return names;
}

SeriesSampler::SeriesSampler(const World& world, std::vector<Region> regions, std::optional<std::pair<int, int>> probe)
    : names_(column_names(regions, probe.has_value())), regions_(std::move(regions)), probe_(probe) {
    if (probe_) {
        const auto& d = world.disks;
        probe_rest_ = norm(world.cell.minimum_image(d.position[probe_->second] - d.position[probe_->first]));
    }
}

int SeriesSampler::index(const std::string& name) const {
    const auto it = std::find(names_.begin(), names_.end(), name);
    return it == names_.end() ? -1 : static_cast<int>(it - names_.begin());
}

std::vector<double> SeriesSampler::sample(const Simulation& sim) const {
    const World& w = sim.world();
    std::vector<double> v;
    v.reserve(names_.size());
    const Mat2& e = w.strain;
    const double e12 = 0.5 * (e.xy + e.yx);
    const Mat2 s = sim.average_stress(), sc = sim.average_contact_stress(), sb = sim.average_bond_stress();
    const double s12 = 0.5 * (s.xy + s.yx);
    // contact strain energy: normal spring from the overlap, shear spring from its history
    double e_contact = 0.0;
    {
        const auto& d = w.disks;
        const auto& m = w.disk_material;
        for (std::size_t k = 0; k < w.pairs.size(); ++k) {
            const int i = w.pairs.i[k], j = w.pairs.j[k];
            const double overlap = d.radius[i] + d.radius[j] - norm(w.cell.minimum_image(d.position[j] - d.position[i]));
            if (overlap <= 0.0) continue;
            e_contact += 0.5 * m.kn * overlap * overlap;
            if (m.ks > 0.0) e_contact += 0.5 * w.pairs.shear_force[k] * w.pairs.shear_force[k] / m.ks;
        }
    }
    const Clusters clusters = find_clusters(w);
    v.push_back(-(e.xx + e.yy));
    v.push_back(e.xx);
    v.push_back(e.yy);
    v.push_back(e12);
    v.push_back(std::sqrt((e.xx - e.yy) * (e.xx - e.yy) + 4.0 * e12 * e12));
    v.push_back(-0.5 * s.trace());
    v.push_back(-0.5 * sc.trace());
    v.push_back(-0.5 * sb.trace());
    v.push_back(s.xx);
    v.push_back(s.yy);
    v.push_back(s12);
    v.push_back(std::sqrt(0.25 * (s.xx - s.yy) * (s.xx - s.yy) + s12 * s12));
    v.push_back(measurement_volume(w));
    v.push_back(kinetic_energy(w));
    v.push_back(e_contact);
    v.push_back(bond_energy(w));
    v.push_back(w.fracture_work);
    v.push_back(w.surface_work);
    v.push_back(w.damping_work);
    v.push_back(w.friction_work);
    v.push_back(w.boundary_work);
    v.push_back(static_cast<double>(w.bonds.size()));
    v.push_back(static_cast<double>(w.bonds_broken));
    v.push_back(static_cast<double>(clusters.count()));
    v.push_back(static_cast<double>(sim.touching_pairs()));
    for (const Region& r : regions_) {
        const Vec2 u = region_mean_velocity(w, r);
        v.push_back(u.x);
        v.push_back(u.y);
    }
    if (probe_) {
        const int i = probe_->first, j = probe_->second;
        const auto& d = w.disks;
        const Vec2 b = w.cell.minimum_image(d.position[j] - d.position[i]);
        const double dist = norm(b);
        double force = 0.0, beta_over_alpha = 1.0, fs = 0.0, moment = 0.0;
        for (std::size_t k = 0; k < w.bonds.size(); ++k)
            if ((w.bonds.i[k] == i && w.bonds.j[k] == j) || (w.bonds.i[k] == j && w.bonds.j[k] == i)) {
                force += w.bonds.fn[k];
                beta_over_alpha = w.bonds.beta[k] / w.bonds.alpha[k];
                fs = w.bonds.fs[k];
                moment = w.bonds.moment[k];
            }
        const double overlap = d.radius[i] + d.radius[j] - dist;
        if (overlap > 0.0) force -= w.disk_material.kn * overlap;  // contact: compression, negative
        v.push_back(dist - probe_rest_);
        v.push_back(force);
        v.push_back(beta_over_alpha);
        v.push_back(fs);
        v.push_back(moment);
    }
    return v;
}

}  // namespace dembond
