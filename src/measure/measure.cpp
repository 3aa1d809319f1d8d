// Measurements of docs/model.md §10, §13 that need no force evaluation.
#include "dembond/measure.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "contact/contact_laws.hpp"
#include "contact/rolling_resistance.hpp"
#include "engine/cement_faces.hpp"

namespace dembond {

Clusters find_clusters(const World& world) {
    const std::size_t n = world.disks.size();
    // union-find over the intact bonds, always linking to the smaller root so that the
    // result does not depend on the bond order
    std::vector<std::int32_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](std::int32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    for (std::size_t k = 0; k < world.bonds.size(); ++k) {
        const std::int32_t a = root(world.bonds.i[k]), b = root(world.bonds.j[k]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
    std::vector<std::int32_t> size(n, 0);
    for (std::size_t k = 0; k < n; ++k) ++size[root(static_cast<std::int32_t>(k))];
    Clusters c;
    c.id.assign(n, -1);
    std::vector<std::int32_t> number(n, -1);
    for (std::size_t k = 0; k < n; ++k) {
        const std::int32_t r = root(static_cast<std::int32_t>(k));
        if (size[r] < 2) continue;
        if (number[r] < 0) {  // numbered in the order of their lowest disk index
            number[r] = static_cast<std::int32_t>(c.sizes.size());
            c.sizes.push_back(size[r]);
        }
        c.id[k] = number[r];
    }
    return c;
}

std::vector<ClusterShape> cluster_shapes(const World& world, const Clusters& clusters) {
    const auto& d = world.disks;
    const auto& b = world.bonds;
    const std::size_t n = d.size();
    // adjacency of the intact-bond graph (compressed rows)
    std::vector<std::int32_t> start(n + 1, 0), next(2 * b.size());
    for (std::size_t k = 0; k < b.size(); ++k) { ++start[b.i[k] + 1]; ++start[b.j[k] + 1]; }
    for (std::size_t k = 0; k < n; ++k) start[k + 1] += start[k];
    {
        std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t k = 0; k < b.size(); ++k) {
            next[fill[b.i[k]]++] = b.j[k];
            next[fill[b.j[k]]++] = b.i[k];
        }
    }
    // Unwrap each cluster by walking its bonds from its lowest disk: each step adds the
    // minimum-image branch vector, so the disks sit where the bonds put them. A bond that
    // closes a loop on a position a cell vector away means the cluster wraps around the cell.
    double tolerance = 1e300;
    for (int a = 0; a < 2; ++a)
        if (world.cell.periodic(a)) tolerance = std::min(tolerance, 0.5 * world.cell.perpendicular_width(a));
    std::vector<ClusterShape> shapes(clusters.count());
    std::vector<Vec2> unwrapped(n);
    std::vector<char> seen(n, 0);
    std::vector<std::int32_t> queue;
    for (std::size_t k = 0; k < n; ++k) {
        const std::int32_t c = clusters.id[k];
        if (c < 0 || seen[k]) continue;
        ClusterShape& s = shapes[c];
        queue.assign(1, static_cast<std::int32_t>(k));
        seen[k] = 1;
        unwrapped[k] = d.position[k];
        std::vector<Vec2> members;
        for (std::size_t q = 0; q < queue.size(); ++q) {
            const std::int32_t a = queue[q];
            members.push_back(unwrapped[a]);
            for (std::int32_t e = start[a]; e < start[a + 1]; ++e) {
                const std::int32_t nb = next[e];
                const Vec2 there = unwrapped[a] + world.cell.minimum_image(d.position[nb] - d.position[a]);
                if (!seen[nb]) {
                    seen[nb] = 1;
                    unwrapped[nb] = there;
                    queue.push_back(nb);
                } else if (norm(there - unwrapped[nb]) > tolerance) {
                    s.spans = true;
                }
            }
        }
        Vec2 centre;
        for (const Vec2& x : members) centre += x;
        centre = centre / static_cast<double>(members.size());
        double sum = 0.0;
        for (const Vec2& x : members) sum += norm2(x - centre);
        s.size = static_cast<std::int32_t>(members.size());
        s.gyration_radius = std::sqrt(sum / static_cast<double>(members.size()));
        s.centre = world.cell.wrap(centre);
    }
    return shapes;
}

double measurement_volume(const World& world) {
    if (world.cell.any_periodic()) return world.cell.area();
    const auto& d = world.disks;
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (std::size_t k = 0; k < d.size(); ++k) {
        lo[0] = std::min(lo[0], d.position[k].x - d.radius[k]);
        hi[0] = std::max(hi[0], d.position[k].x + d.radius[k]);
        lo[1] = std::min(lo[1], d.position[k].y - d.radius[k]);
        hi[1] = std::max(hi[1], d.position[k].y + d.radius[k]);
    }
    // a pair of opposite active walls along an axis bounds the sample along it
    for (int a = 0; a < 2; ++a) {
        double wlo = -1e300, whi = 1e300;
        bool has_lo = false, has_hi = false;
        for (const Wall& w : world.walls) {
            if (!w.active) continue;
            const double nc = a == 0 ? w.normal.x : w.normal.y;
            const double pc = a == 0 ? w.point.x : w.point.y;
            if (nc > 0.99) { wlo = std::max(wlo, pc); has_lo = true; }
            if (nc < -0.99) { whi = std::min(whi, pc); has_hi = true; }
        }
        if (has_lo && has_hi) { lo[a] = wlo; hi[a] = whi; }
    }
    if (d.size() == 0) return 1.0;
    return std::max((hi[0] - lo[0]) * (hi[1] - lo[1]), 1e-300);
}

double kinetic_energy(const World& world) {
    const auto& d = world.disks;
    double e = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k)
        e += 0.5 * (norm2(d.velocity[k]) / d.inv_mass[k] + d.omega[k] * d.omega[k] / d.inv_inertia[k]);
    return e;
}

double wall_gap(const DiskArrays& d, const Wall& wall) {
    double gap = INFINITY;
    for (std::size_t k = 0; k < d.size(); ++k) gap = std::min(gap, dot(d.position[k] - wall.point, wall.normal) - d.radius[k]);
    return gap;
}

double bond_energy(const World& world) {
    // secant law: the stored energy is half the force times the total elastic displacement
    const auto& b = world.bonds;
    const auto& d = world.disks;
    double e = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) {
        const double un = norm(world.cell.minimum_image(d.position[b.j[k]] - d.position[b.i[k]])) - b.rest_length[k];
        e += 0.5 * (b.fn[k] * un + b.fs[k] * b.shear[k] + b.moment[k] * b.rolling[k]);
    }
    return e;
}

double contact_energy(const World& world) {
    const auto& d = world.disks;
    const DiskMaterial& m = world.disk_material;
    const RollingResistanceLaw rolling = rolling_resistance_law(m);
    double e = 0.0;
    visit_contact_law(m.contact_model, [&]<class Law>() {
        const typename Law::Pass law = Law::pass(m, {});
        for (std::size_t k = 0; k < world.pairs.size(); ++k) {
            const int i = world.pairs.i[k], j = world.pairs.j[k];
            const double overlap =
                d.radius[i] + d.radius[j] - norm(world.cell.minimum_image(d.position[j] - d.position[i]));
            if (overlap <= 0.0) continue;
            const ContactEnergy springs = Law::elastic_energy(law, effective_radius(d.radius[i], d.radius[j]), overlap,
                                                              world.pairs.shear_force[k]);
            e += springs.normal;
            e += springs.shear;
            // the rolling spring's M^2 / (2 k_r), counted like the shear spring's
            if (rolling.on())
                e += rolling_spring_energy(rolling, rolling_radius(d.radius[i], d.radius[j]), world.pairs.rolling_moment[k]);
        }
    });
    // the broken cement faces' springs, counted like the contacts' (docs/cement-face.md)
    if (!world.faces.i.empty()) e += cement_face_energy(world);
    return e;
}

Vec2 region_mean_velocity(const World& world, const Region& region) {
    const auto& d = world.disks;
    Vec2 sum;
    std::size_t count = 0;
    for (std::size_t k = 0; k < d.size(); ++k)
        if (region.contains(d.position[k])) {
            sum += d.velocity[k] + world.velocity_gradient * d.position[k];
            ++count;
        }
    return count ? sum / static_cast<double>(count) : Vec2{};
}

}  // namespace dembond
