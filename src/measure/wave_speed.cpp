// The affine estimate of the longitudinal wave speed (include/dembond/wave_speed.hpp).
#include "dembond/wave_speed.hpp"

#include <cmath>

#include "bond/bond_law.hpp"
#include "dembond/trent_bond.hpp"

namespace dembond {

WaveSpeedEstimate affine_wave_speed(const World& world, Vec2 direction) {
    WaveSpeedEstimate e;
    const double len = norm(direction);
    if (!(len > 0.0)) return e;
    const Vec2 dir = direction / len;
    const auto& d = world.disks;
    const auto& b = world.bonds;
    // sum of l^2 [kn (n.d)^4 + ks (n.d)^2 (t.d)^2]
    auto term = [&](Vec2 branch, double kn, double ks) {
        const double l = norm(branch);
        const Vec2 n = branch / l, t = perp(n);
        const double nd = dot(n, dir), td = dot(t, dir);
        return l * l * (kn * nd * nd * nd * nd + ks * nd * nd * td * td);
    };
    double bonds = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) {
        const Vec2 branch = world.cell.minimum_image(d.position[b.j[k]] - d.position[b.i[k]]);
        const BondMaterial& m = world.bond_materials[b.material[k]];
        const trent::DamageFactors f = present_stiffness_factors(m, b.alpha[k], b.beta[k], b.delta[k]);
        const double kn = b.kn0[k] * f.normal, ks = b.ks0[k] * f.shear;
        bonds += term(branch, kn, ks);
        e.mean_kn += kn;
        e.mean_ks += ks;
        e.mean_length += norm(branch);
    }
    double contacts = 0.0;
    for (std::size_t k = 0; k < world.pairs.size(); ++k) {
        const int i = world.pairs.i[k], j = world.pairs.j[k];
        const Vec2 branch = world.cell.minimum_image(d.position[j] - d.position[i]);
        if (norm(branch) >= d.radius[i] + d.radius[j]) continue;
        contacts += term(branch, world.disk_material.kn, world.disk_material.ks);
        ++e.contacts;
    }
    for (std::size_t k = 0; k < d.size(); ++k) e.mass += d.mass(k);
    e.bonds = b.size();
    e.disks = d.size();
    if (e.bonds) {
        e.mean_kn /= e.bonds;
        e.mean_ks /= e.bonds;
        e.mean_length /= e.bonds;
    }
    e.coordination = e.disks ? 2.0 * e.bonds / e.disks : 0.0;
    if (e.mass > 0.0) {
        e.speed = std::sqrt(bonds / e.mass);
        e.speed_with_contacts = std::sqrt((bonds + contacts) / e.mass);
    }
    return e;
}

}  // namespace dembond
