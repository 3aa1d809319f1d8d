#include "dembond/series.hpp"

#include <algorithm>
#include <cmath>

namespace dembond {

namespace {
const char* const kBaseColumns[] = {"ev", "e11", "e22", "e12", "gamma", "p", "p_contact", "p_bond",
                                    "s11", "s22", "s12", "tau", "volume", "ke", "e_contact", "e_bond",
                                    "w_fracture", "w_surface", "w_damping", "w_friction", "w_boundary",
                                    "bonds_intact", "bonds_broken", "clusters", "contacts"};
const char* const kWallColumns[] = {"force_x", "force_y", "position_x", "position_y"};
const char* const kSpecimenColumns[] = {"axial_strain", "lateral_strain", "axial_stress", "lateral_stress", "deviator"};
const char* const kBrazilianColumns[] = {"platen_force", "platen_displacement"};
}  // namespace

std::vector<std::string> series_column_names(const ColumnSet& set) {
    std::vector<std::string> names;
    for (const char* c : kBaseColumns) names.emplace_back(c);
    for (const Region& r : set.regions) {
        names.push_back("vx_" + r.name);
        names.push_back("vy_" + r.name);
    }
    if (set.probe)
        for (const char* c : {"displacement", "force", "beta_over_alpha", "shear_force", "moment"}) names.emplace_back(c);
    for (const std::string& w : set.walls)
        for (const char* c : kWallColumns) names.push_back("wall_" + w + "_" + c);
    if (set.lab == LabSpec::Test::biaxial || set.lab == LabSpec::Test::ucs)
        for (const char* c : kSpecimenColumns) names.emplace_back(c);
    if (set.lab == LabSpec::Test::brazilian)
        for (const char* c : kBrazilianColumns) names.emplace_back(c);
    return names;
}

std::vector<std::string> scenario_wall_names(const PackingSpec& packing, const std::vector<WallSpec>& walls) {
    std::vector<std::string> names;
    if (packing.kind == PackingSpec::Kind::deposition) names = {"floor", "left", "right"};
    for (const WallSpec& w : walls) names.push_back(w.name);
    return names;
}

namespace {
std::vector<std::string> wall_names(const World& world) {
    std::vector<std::string> names;
    for (const Wall& w : world.walls) names.push_back(w.name);
    return names;
}
}  // namespace

SeriesSampler::SeriesSampler(const World& world, std::vector<Region> regions, std::optional<std::pair<int, int>> probe,
                             LabSpec lab)
    : names_(series_column_names({regions, probe.has_value(), wall_names(world), lab.test})),
      regions_(std::move(regions)),
      probe_(probe),
      lab_(std::move(lab)) {
    if (probe_) {
        const auto& d = world.disks;
        probe_rest_ = norm(world.cell.minimum_image(d.position[probe_->second] - d.position[probe_->first]));
    }
    if (lab_.test == LabSpec::Test::ucs || lab_.test == LabSpec::Test::brazilian) {
        for (std::size_t k = 0; k < world.walls.size(); ++k) {
            if (world.walls[k].name == lab_.top) top_ = static_cast<int>(k);
            if (world.walls[k].name == lab_.bottom) bottom_ = static_cast<int>(k);
        }
        if (top_ < 0 || bottom_ < 0) throw std::invalid_argument("lab: the platens are not walls of the world");
    }
    start_loading(world);
}

void SeriesSampler::start_loading(const World& world) {
    strain0_ = world.strain;
    if (top_ >= 0) {
        separation0_ = platen_separation(world);
        const Spread spread = specimen_spread(world);
        width0_ = spread.width;
        deviation0_ = spread.deviation;
    }
}

double SeriesSampler::platen_separation(const World& world) const {
    const Wall& bottom = world.walls[bottom_];
    return dot(world.walls[top_].point - bottom.point, bottom.normal);
}

SeriesSampler::Spread SeriesSampler::specimen_spread(const World& world) const {
    // across the middle half of the height, where the platens' friction does not hold the sides
    const Wall& bottom = world.walls[bottom_];
    const Vec2 up = bottom.normal, across = perp(up);
    const double h = platen_separation(world);
    double lo = INFINITY, hi = -INFINITY, sum = 0.0, sum2 = 0.0;
    std::size_t n = 0;
    const auto& d = world.disks;
    for (std::size_t k = 0; k < d.size(); ++k) {
        const double height = dot(d.position[k] - bottom.point, up);
        if (height < 0.25 * h || height > 0.75 * h) continue;
        const double x = dot(d.position[k] - bottom.point, across);
        lo = std::min(lo, x - d.radius[k]);
        hi = std::max(hi, x + d.radius[k]);
        sum += x;
        sum2 += x * x;
        ++n;
    }
    Spread s;
    if (n == 0) return s;
    s.width = hi - lo;
    const double mean = sum / static_cast<double>(n);
    s.deviation = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
    return s;
}

double SeriesSampler::platen_force(const World& world) const {
    const Wall& top = world.walls[top_];
    const Wall& bottom = world.walls[bottom_];
    // Wall::force is the disks' force on the wall; the platen pushes back along its normal
    return 0.5 * (-dot(top.force, top.normal) - dot(bottom.force, bottom.normal));
}

int SeriesSampler::index(const std::string& name) const {
    const auto it = std::find(names_.begin(), names_.end(), name);
    return it == names_.end() ? -1 : static_cast<int>(it - names_.begin());
}

std::vector<double> SeriesSampler::sample(const Simulation& sim, const std::vector<int>& only) const {
    // the costly columns (loops over every pair or bond, the cluster search) only when wanted
    auto wanted = [&](const char* name) {
        if (only.empty()) return true;
        const int k = index(name);
        return std::find(only.begin(), only.end(), k) != only.end();
    };
    const World& w = sim.world();
    std::vector<double> v;
    v.reserve(names_.size());
    const Mat2& e = w.strain;
    const double e12 = 0.5 * (e.xy + e.yx);
    const Mat2 s = sim.average_stress(), sc = sim.average_contact_stress(), sb = sim.average_bond_stress();
    const double s12 = 0.5 * (s.xy + s.yx);
    // contact strain energy: normal spring from the overlap, shear spring from its history
    double e_contact = NAN;
    if (wanted("e_contact")) {
        e_contact = 0.0;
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
    const double clusters = wanted("clusters") ? static_cast<double>(find_clusters(w).count()) : NAN;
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
    v.push_back(wanted("ke") ? kinetic_energy(w) : NAN);
    v.push_back(e_contact);
    v.push_back(wanted("e_bond") ? bond_energy(w) : NAN);
    v.push_back(w.fracture_work);
    v.push_back(w.surface_work);
    v.push_back(w.damping_work);
    v.push_back(w.friction_work);
    v.push_back(w.boundary_work);
    v.push_back(static_cast<double>(w.bonds.size()));
    v.push_back(static_cast<double>(w.bonds_broken));
    v.push_back(clusters);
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
    for (const Wall& wall : w.walls) {
        v.push_back(wall.force.x);
        v.push_back(wall.force.y);
        v.push_back(wall.point.x);
        v.push_back(wall.point.y);
    }
    // laboratory columns: compression positive, as rock mechanics reports them
    if (lab_.test == LabSpec::Test::biaxial) {
        const double axial = -s.yy, lateral = -s.xx;
        v.push_back(-(e.yy - strain0_.yy));
        v.push_back(-(e.xx - strain0_.xx));
        v.push_back(axial);
        v.push_back(lateral);
        v.push_back(axial - lateral);
    } else if (lab_.test == LabSpec::Test::ucs) {
        // engineering measures: the load over the width, and the changes over the lengths,
        // at the start of loading
        const double axial = width0_ > 0.0 ? platen_force(w) / width0_ : 0.0;
        v.push_back(separation0_ > 0.0 ? (separation0_ - platen_separation(w)) / separation0_ : 0.0);
        // lateral strain from the spread of all the disk centres across the middle of the
        // specimen (a bulk measure: the outermost grains of a ragged free side barely follow it)
        v.push_back(deviation0_ > 0.0 ? -(specimen_spread(w).deviation - deviation0_) / deviation0_ : 0.0);
        v.push_back(axial);
        v.push_back(0.0);
        v.push_back(axial);
    } else if (lab_.test == LabSpec::Test::brazilian) {
        v.push_back(platen_force(w));
        v.push_back(separation0_ - platen_separation(w));
    }
    return v;
}

}  // namespace dembond
