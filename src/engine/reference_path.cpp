// The plain serial loops of the step's heavy stages: the definition of what the engine computes
// (docs/design.md, principle 7). The fast path (fast_path.hpp, fast/) gives the same bits.
//
// The sums over many items (stresses, dissipated energies) are taken per block of
// kReductionBlock disks and then over the blocks (parallel.hpp), the order the fast path
// can reproduce with any number of threads.
#include "engine/reference_path.hpp"

#include <algorithm>
#include <cmath>

#include "bond/bond_law.hpp"
#include "contact/contact_laws.hpp"
#include "contact/rolling_resistance.hpp"
#include "engine/cement_faces.hpp"
#include "engine/integration_law.hpp"
#include "core/parallel.hpp"
#include "neighbors/neighbor_list.hpp"

namespace dembond {

// ---- 1. and 2. integration, the cell, the neighbour list -------------------------------

void ReferencePath::integrate(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                              NeighborList& neighbors) {
    auto& d = world.disks;
    const double dt = world.dt;
    const Mat2& L = world.velocity_gradient;
    const double alpha = controls.local_damping;
    const Vec2 g = controls.gravity;
    // the energy sums per block of kReductionBlock disks, then over the blocks (parallel.hpp)
    double damping = 0.0, boundary = 0.0, block_damping = 0.0, block_boundary = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        if (k % kReductionBlock == 0) {
            damping += block_damping;
            boundary += block_boundary;
            block_damping = block_boundary = 0.0;
        }
        const double m = 1.0 / d.inv_mass[k];
        Vec2 f = d.force[k] + g * m;
        double mom = d.moment[k];
        if (prescribed[k]) {
            const auto& pv = controls.prescribed[prescribed[k] - 1];
            d.velocity[k] = pv.velocity;
            d.omega[k] = pv.omega;
            // the agent holding the velocity supplies -f: its work on the assembly
            block_boundary -= (dot(f, pv.velocity) + mom * pv.omega) * dt;
        } else {
            const Vec2 v = d.velocity[k];
            const double w = d.omega[k];
            if (alpha > 0.0) {
                // Cundall's local non-viscous damping, per degree of freedom
                const Vec2 fd{local_damping(alpha, f.x, v.x), local_damping(alpha, f.y, v.y)};
                const double md = local_damping(alpha, mom, w);
                f += fd;
                mom += md;
                d.velocity[k] = velocity_step(v, f, dt, d.inv_mass[k]);
                d.omega[k] = spin_step(w, mom, dt, d.inv_inertia[k]);
                // power of the damping force with the mid-step velocity (trapezoid in time)
                block_damping -= damping_work(damping_power(fd.x, v.x, d.velocity[k].x),
                                              damping_power(fd.y, v.y, d.velocity[k].y),
                                              damping_spin_power(md, w, d.omega[k]), dt);
            } else {
                d.velocity[k] = velocity_step(v, f, dt, d.inv_mass[k]);
                d.omega[k] = spin_step(w, mom, dt, d.inv_inertia[k]);
            }
        }
        d.position[k] += (d.velocity[k] + L * d.position[k]) * dt;
        d.theta[k] += d.omega[k] * dt;
    }
    damping += block_damping;
    boundary += block_boundary;
    world.damping_work += damping;
    world.boundary_work += boundary;
    for (auto& w : world.walls) {
        if (!w.active) continue;
        // work done by the wall on the disks: minus the disks' force on it, times its motion
        world.boundary_work -= dot(w.force, w.velocity) * dt;
        w.point += w.velocity * dt;
    }
    // 2. the cell moves with the same velocity gradient, and positions are wrapped
    if (world.cell.any_periodic() || L.xx != 0.0 || L.xy != 0.0 || L.yx != 0.0 || L.yy != 0.0) {
        world.cell.deform(L, dt);
        const Mat2 sym{L.xx, 0.5 * (L.xy + L.yx), 0.5 * (L.xy + L.yx), L.yy};
        world.strain += sym * dt;
        if (world.cell.any_periodic())
            for (auto& p : d.position) p = world.cell.wrap(p);
    }
    neighbors.update(world);
}

// ---- 3. contacts and bonds ---------------------------------------------------------------

ForceSums ReferencePath::forces(World& world, const Controls& controls, const ForcePass& pass,
                                std::vector<std::uint8_t>& broken, std::int64_t) {
    auto& d = world.disks;
    std::fill(d.force.begin(), d.force.end(), Vec2{});
    std::fill(d.moment.begin(), d.moment.end(), 0.0);
    ForceSums out;
    contact_forces(world, controls, pass, out);
    bond_forces(world, controls, pass, broken, out);
    return out;
}

namespace {

// The contacts of the law Law (the loop is compiled per law: ReferencePath::contact_forces).
template <class Law>
void contact_loop(World& world, const Controls& controls, const ForcePass& pass, ForceSums& out) {
    auto& d = world.disks;
    auto& pr = world.pairs;
    const auto& mat = world.disk_material;
    const typename Law::Pass law = Law::pass(mat, controls.viscous_damping);
    const RollingResistanceLaw rolling = rolling_resistance_law(mat);
    const double dt = pass.dt;
    const Mat2& L = world.velocity_gradient;
    const Cell& cell = world.cell;
    // stress and energy sums per block of kReductionBlock first disks, then over the blocks
    Mat2 sum, block_sum;
    double dissipated = 0.0, friction = 0.0, block_dissipated = 0.0, block_friction = 0.0;
    std::size_t touching = 0, block_end = 0;
    for (std::size_t k = 0; k < pr.size(); ++k) {
        const std::int32_t i = pr.i[k], j = pr.j[k];
        if (static_cast<std::size_t>(i) >= block_end) {
            sum += block_sum;
            dissipated += block_dissipated;
            friction += block_friction;
            block_sum = Mat2{};
            block_dissipated = block_friction = 0.0;
            block_end = (static_cast<std::size_t>(i) / kReductionBlock + 1) * kReductionBlock;
        }
        const Vec2 b = cell.minimum_image(d.position[j] - d.position[i]);
        const double rsum = d.radius[i] + d.radius[j];
        const double dist2 = norm2(b);
        if (dist2 >= rsum * rsum) {
            pr.shear_force[k] = 0.0;  // separated: the contact forgets its history
            if (rolling.on()) pr.rolling_moment[k] = 0.0;
            continue;
        }
        ++touching;
        const double dist = std::sqrt(dist2);
        const Vec2 n = b / dist, t = perp(n);
        const double overlap = rsum - dist;
        // contact point in the middle of the overlap
        const double ai = d.radius[i] - 0.5 * overlap, aj = d.radius[j] - 0.5 * overlap;
        const Vec2 vrel = d.velocity[j] - d.velocity[i] + L * b;
        const double vn = dot(vrel, n);
        const double vt = dot(vrel, t) - (d.omega[i] * ai + d.omega[j] * aj);
        const ContactPoint c{overlap, effective_radius(d.radius[i], d.radius[j]), d.inv_mass[i] + d.inv_mass[j], vn,
                             vt, dt};
        const ContactForce cf =
            pass.energy ? Law::template evaluate<true>(law, c, pr.shear_force[k], block_dissipated, block_friction)
                        : Law::template evaluate<false>(law, c, pr.shear_force[k], block_dissipated, block_friction);
        const Vec2 fj = n * cf.normal + t * cf.shear;  // force on j
        double mi = ai * cf.shear, mj = aj * cf.shear;
        if (rolling.on()) {
            // the rolling moment on j, -M on i; its plastic rolling is friction work
            double slip = 0.0;
            rolling_resistance(rolling, rolling_radius(d.radius[i], d.radius[j]), cf.normal,
                               (d.omega[j] - d.omega[i]) * dt, pr.rolling_moment[k], slip);
            if (pass.energy) block_friction += slip;
            mi += pr.rolling_moment[k];
            mj -= pr.rolling_moment[k];
        }
        d.force[j] += fj;
        d.force[i] -= fj;
        d.moment[i] -= mi;
        d.moment[j] -= mj;
        block_sum += outer(b, -fj);
    }
    sum += block_sum;
    dissipated += block_dissipated;
    friction += block_friction;
    out.stress.contact = sum;
    out.touching = touching;
    world.damping_work += dissipated;
    world.friction_work += friction;
}

}  // namespace

void ReferencePath::contact_forces(World& world, const Controls& controls, const ForcePass& pass, ForceSums& out) {
    visit_contact_law(world.disk_material.contact_model,
                      [&]<class Law>() { contact_loop<Law>(world, controls, pass, out); });
}

void ReferencePath::bond_forces(World& world, const Controls& controls, const ForcePass& pass,
                                std::vector<std::uint8_t>& broken, ForceSums& out) {
    auto& d = world.disks;
    auto& bd = world.bonds;
    const double dt = pass.dt;
    const Mat2& L = world.velocity_gradient;
    const Cell& cell = world.cell;
    // stress and damping sums in blocks (parallel.hpp): a new block where the first disk's
    // block of kReductionBlock disks changes or the bond index reaches a multiple of it
    Mat2 sum, block_sum;
    double dissipated = 0.0, block_dissipated = 0.0;
    std::size_t block_disk = static_cast<std::size_t>(-1);
    bool any_broken = false;
    broken.assign(bd.size(), 0);
    for (std::size_t k = 0; k < bd.size(); ++k) {
        const std::int32_t i = bd.i[k], j = bd.j[k];
        if (k % kReductionBlock == 0 || static_cast<std::size_t>(i) / kReductionBlock != block_disk) {
            sum += block_sum;
            dissipated += block_dissipated;
            block_sum = Mat2{};
            block_dissipated = 0.0;
            block_disk = static_cast<std::size_t>(i) / kReductionBlock;
        }
        const BondMaterial& m = world.bond_materials[bd.material[k]];
        const Vec2 b = cell.minimum_image(d.position[j] - d.position[i]);
        const double dist = norm(b);
        const Vec2 n = b / dist, t = perp(n);
        // lever arms to the middle of the gap (docs/model.md §5: d_i + d_j = centre distance,
        // so a rigid rotation of the pair produces no shear)
        const double gap_half = 0.5 * (dist - d.radius[i] - d.radius[j]);
        const double li = d.radius[i] + gap_half, lj = d.radius[j] + gap_half;
        const Vec2 vrel = d.velocity[j] - d.velocity[i] + L * b;
        const double vn = dot(vrel, n);
        const double vt = dot(vrel, t) - (d.omega[i] * li + d.omega[j] * lj);
        bd.shear[k] += vt * dt;                              // shear: translation and shearing rotations
        bd.rolling[k] += (d.omega[j] - d.omega[i]) * dt;     // bending: rolling
        const BondInput in{bd.radius[k], bd.alpha[k], bd.delta[k], bd.kn0[k], bd.ks0[k], bd.kr0[k], bd.beta[k],
                           dist - bd.rest_length[k], bd.shear[k], bd.rolling[k], dt,
                           m.breakable && bd.breakable[k] != 0};
        const BondUpdate u = update_bond(m, in);
        world.fracture_work += u.released;
        world.surface_work += u.surface;
        if (u.broken) {
            broken[k] = 1;
            any_broken = true;
            const Vec2 mid = d.position[i] + n * li;
            world.breaks.push_back(BreakRecord{world.step + 1, world.time + dt, i, j, cell.wrap(mid), u.mode});
            continue;
        }
        bd.beta[k] = u.beta;
        bd.fn[k] = u.fn;
        bd.fs[k] = u.fs;
        bd.moment[k] = u.moment;
        double fn = u.fn, fs = u.fs;
        const double zeta = controls.viscous_damping.value_or(m.damping_ratio);
        if (zeta > 0.0) {
            const double meff = 1.0 / (d.inv_mass[i] + d.inv_mass[j]);
            const double cn = viscous_coefficient(zeta, meff, bd.kn0[k]);
            const double cs = viscous_coefficient(zeta, meff, bd.ks0[k]);
            fn += cn * vn;
            fs += cs * vt;
            block_dissipated += (cn * vn * vn + cs * vt * vt) * dt;
        }
        // force on j: the bond pulls j back along n when stretched, against its shear along t
        const Vec2 fj = n * (-fn) + t * (-fs);
        d.force[j] += fj;
        d.force[i] -= fj;
        d.moment[i] += li * fs + u.moment;
        d.moment[j] += lj * fs - u.moment;
        block_sum += outer(b, -fj);
    }
    sum += block_sum;
    dissipated += block_dissipated;
    out.stress.bond = sum;
    world.damping_work += dissipated;
    if (any_broken) {
        world.bonds_broken += std::count(broken.begin(), broken.end(), 1);
        make_cement_faces(world, broken);  // from the bonds' data, before they go
        bd.erase_flagged(broken);
    }
}

}  // namespace dembond
