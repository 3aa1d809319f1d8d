// The time step (docs/design.md, principle 4). One step, from t to t + dt:
//
//   1. integrate   v(t+dt/2) = v(t-dt/2) + dt F(t)/m (with damping), x(t+dt) = x(t) + dt (v + L x),
//                  the same for rotation; prescribed disks and walls move at their velocity
//   2. cell        h <- (I + L dt) h, positions wrapped, neighbour list updated
//   3. forces      contacts, bonds (crack growth and breakage), walls, at x(t+dt), from the
//                  displacement increments dt v(t+dt/2) of step 1 (Cundall's incremental form)
//   4. controls    the cell's velocity gradient for the next step (servo on the new stress)
//
// so that after a step the positions, forces and stresses all belong to the same time.
#include "dembond/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "bond/bond_law.hpp"
#include "contact/linear_contact.hpp"
#include "engine/environment.hpp"
#include "engine/fast_path.hpp"
#include "engine/parallel.hpp"
#include "neighbors/neighbor_list.hpp"

namespace dembond {

Simulation::Simulation(World world, SimulationOptions options)
    : world_(std::move(world)), options_(options) {
    // Test hooks: the whole suite can be run on the reference path, or with more threads, by
    // the environment (tests/CMakeLists.txt runs it three ways; docs/performance.md).
    if (const char* e = std::getenv("DEMBOND_REFERENCE_PATH"); e && *e == '1') options_.reference = true;
    if (const auto t = threads_from_environment()) options_.threads = *t;
    if (const char* e = std::getenv("DEMBOND_SIMD"); e && *e == '0') options_.simd = false;
    double rmin = 1e300;
    for (double r : world_.disks.radius) rmin = std::min(rmin, r);
    if (world_.disks.size() == 0) rmin = 1.0;
    neighbors_ = std::make_unique<NeighborList>(options_.skin_fraction * rmin);
    if (!options_.reference) {
        fast_ = std::make_unique<FastPath>(options_.threads, options_.simd);
        neighbors_->set_pool(fast_->pool());
    }
    world_.wall_shear.assign(world_.walls.size() * world_.disks.size(), 0.0);
    bond_broken_.assign(world_.bonds.size(), 0);
    prescribed_.assign(world_.disks.size(), 0);
    neighbors_->update(world_, true);
    refresh_forces();
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

std::int64_t Simulation::neighbor_rebuilds() const { return neighbors_->rebuilds(); }

void Simulation::set_controls(const Controls& controls) {
    controls_ = controls;
    for (const auto& wc : controls_.walls) {
        if (wc.wall < 0 || static_cast<std::size_t>(wc.wall) >= world_.walls.size())
            throw std::invalid_argument("wall control refers to an unknown wall");
        world_.walls[wc.wall].velocity = wc.velocity;
        world_.walls[wc.wall].active = wc.active;
    }
    if (controls_.prescribed.size() > 250) throw std::invalid_argument("at most 250 prescribed-velocity controls");
    std::fill(prescribed_.begin(), prescribed_.end(), 0);
    for (std::size_t c = 0; c < controls_.prescribed.size(); ++c) {
        const std::uint32_t bit = 1u << controls_.prescribed[c].group;
        for (std::size_t k = 0; k < world_.disks.size(); ++k)
            if (world_.disks.groups[k] & bit) prescribed_[k] = static_cast<std::uint8_t>(c + 1);
    }
    if (!controls_.cell.active()) world_.velocity_gradient = Mat2{};
    for (ServoLoop& loop : cell_loops_) loop.reset();
    wall_loops_.assign(controls_.walls.size(), ServoLoop{});
    wall_lengths_.assign(controls_.walls.size(), 0.0);
    control_cell();
}

double Simulation::stable_time_step(double safety) const {
    const auto& d = world_.disks;
    const auto& mat = world_.disk_material;
    // Largest spring on each disk: the contact springs, and each bond's intact springs.
    std::vector<double> kt(d.size(), std::max(mat.kn, mat.wall_kn));
    std::vector<double> kr(d.size(), 0.0);
    for (std::size_t k = 0; k < d.size(); ++k) kr[k] = mat.ks * d.radius[k] * d.radius[k];
    const auto& b = world_.bonds;
    for (std::size_t k = 0; k < b.size(); ++k)
        for (std::int32_t p : {b.i[k], b.j[k]}) {
            kt[p] = std::max({kt[p], b.kn0[k], b.ks0[k]});
            kr[p] = std::max(kr[p], b.kr0[k] + b.ks0[k] * d.radius[p] * d.radius[p]);
        }
    double dt = 1e300;
    for (std::size_t k = 0; k < d.size(); ++k) {
        if (kt[k] > 0.0) dt = std::min(dt, std::sqrt(1.0 / (d.inv_mass[k] * kt[k])));
        if (kr[k] > 0.0) dt = std::min(dt, std::sqrt(1.0 / (d.inv_inertia[k] * kr[k])));
    }
    return safety * dt;
}

void Simulation::refresh_forces() {
    const double saved = world_.dt;
    world_.dt = 0.0;  // no displacement increments: forces of the present configuration only
    if (fast_) fast_->invalidate();  // the pairs or bonds may have been edited
    compute_forces();
    world_.dt = saved;
}

void Simulation::step() {
    if (!(world_.dt > 0.0)) throw std::logic_error("time step not set");
    integrate();
    rebuild_if_needed();
    compute_forces();
    control_cell();
    world_.time += world_.dt;
    ++world_.step;
}

void Simulation::rebuild_if_needed() {
    if (fast_ && max_move2_ >= 0.0) neighbors_->update_with(world_, max_move2_);
    else neighbors_->update(world_);
    max_move2_ = -1.0;
}

// ---- 1. integration ----------------------------------------------------------------------

void Simulation::integrate() {
    if (fast_) {  // the same, threaded, with the wrap and the neighbour list's displacement test
        max_move2_ = fast_->integrate(world_, controls_, prescribed_, *neighbors_);
        return;
    }
    auto& d = world_.disks;
    const double dt = world_.dt;
    const Mat2& L = world_.velocity_gradient;
    const double alpha = controls_.local_damping;
    const Vec2 g = controls_.gravity;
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
        if (prescribed_[k]) {
            const auto& pv = controls_.prescribed[prescribed_[k] - 1];
            d.velocity[k] = pv.velocity;
            d.omega[k] = pv.omega;
            // the agent holding the velocity supplies -f: its work on the assembly
            block_boundary -= (dot(f, pv.velocity) + mom * pv.omega) * dt;
        } else {
            if (alpha > 0.0) {
                // Cundall's local non-viscous damping, per degree of freedom
                const Vec2 fd{-alpha * std::abs(f.x) * (d.velocity[k].x > 0 ? 1.0 : d.velocity[k].x < 0 ? -1.0 : 0.0),
                              -alpha * std::abs(f.y) * (d.velocity[k].y > 0 ? 1.0 : d.velocity[k].y < 0 ? -1.0 : 0.0)};
                const double md = -alpha * std::abs(mom) * (d.omega[k] > 0 ? 1.0 : d.omega[k] < 0 ? -1.0 : 0.0);
                f += fd;
                mom += md;
                const Vec2 v_new = d.velocity[k] + f * (dt * d.inv_mass[k]);
                const double w_new = d.omega[k] + mom * dt * d.inv_inertia[k];
                // power of the damping force with the mid-step velocity (trapezoid in time)
                block_damping -= (dot(fd, (d.velocity[k] + v_new) * 0.5) + md * 0.5 * (d.omega[k] + w_new)) * dt;
                d.velocity[k] = v_new;
                d.omega[k] = w_new;
            } else {
                d.velocity[k] += f * (dt * d.inv_mass[k]);
                d.omega[k] += mom * dt * d.inv_inertia[k];
            }
        }
        d.position[k] += (d.velocity[k] + L * d.position[k]) * dt;
        d.theta[k] += d.omega[k] * dt;
    }
    damping += block_damping;
    boundary += block_boundary;
    world_.damping_work += damping;
    world_.boundary_work += boundary;
    for (auto& w : world_.walls) {
        if (!w.active) continue;
        // work done by the wall on the disks: minus the disks' force on it, times its motion
        world_.boundary_work -= dot(w.force, w.velocity) * dt;
        w.point += w.velocity * dt;
    }
    // 2. the cell moves with the same velocity gradient, and positions are wrapped
    if (world_.cell.any_periodic() || L.xx != 0.0 || L.xy != 0.0 || L.yx != 0.0 || L.yy != 0.0) {
        world_.cell.deform(L, dt);
        const Mat2 sym{L.xx, 0.5 * (L.xy + L.yx), 0.5 * (L.xy + L.yx), L.yy};
        world_.strain += sym * dt;
        if (world_.cell.any_periodic())
            for (auto& p : d.position) p = world_.cell.wrap(p);
    }
}

// ---- 3. forces ----------------------------------------------------------------------------

void Simulation::compute_forces() {
    if (fast_) {
        stress_ = StressSums{};
        fast_->forces(world_, controls_, stress_, touching_, bond_broken_, neighbors_->rebuilds());
        wall_forces();
        return;
    }
    auto& d = world_.disks;
    std::fill(d.force.begin(), d.force.end(), Vec2{});
    std::fill(d.moment.begin(), d.moment.end(), 0.0);
    stress_ = StressSums{};
    contact_forces();
    bond_forces();
    wall_forces();
}

void Simulation::contact_forces() {
    auto& d = world_.disks;
    auto& pr = world_.pairs;
    const auto& mat = world_.disk_material;
    const LinearContactLaw law{mat.kn, mat.ks, mat.friction};
    const double zeta_n = controls_.viscous_damping.value_or(mat.damping_ratio);
    const double zeta_s = controls_.viscous_damping.value_or(mat.shear_damping_ratio);
    const double dt = world_.dt;
    const Mat2& L = world_.velocity_gradient;
    const Cell& cell = world_.cell;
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
        double cn = 0.0, cs = 0.0;
        if (zeta_n > 0.0 || zeta_s > 0.0) {
            const double meff = 1.0 / (d.inv_mass[i] + d.inv_mass[j]);
            cn = viscous_coefficient(zeta_n, meff, law.kn);
            cs = viscous_coefficient(zeta_s, meff, law.ks);
        }
        const double before = pr.shear_force[k];
        const ContactForce cf = evaluate_linear_contact(law, overlap, vn, vt, cn, cs, dt, pr.shear_force[k]);
        if (dt > 0.0) {
            block_dissipated += cn * vn * vn * dt;
            const double trial = before - law.ks * vt * dt;
            const double held = std::abs(pr.shear_force[k]);
            if (std::abs(trial) > held)  // sliding: the Coulomb force times the plastic slip
                block_friction += held * (std::abs(trial) - held) / law.ks;
            else
                block_dissipated += cs * vt * vt * dt;
        }
        const Vec2 fj = n * cf.normal + t * cf.shear;  // force on j
        d.force[j] += fj;
        d.force[i] -= fj;
        d.moment[i] -= ai * cf.shear;
        d.moment[j] -= aj * cf.shear;
        block_sum += outer(b, -fj);
    }
    sum += block_sum;
    dissipated += block_dissipated;
    friction += block_friction;
    stress_.contact = sum;
    touching_ = touching;
    world_.damping_work += dissipated;
    world_.friction_work += friction;
}

void Simulation::bond_forces() {
    auto& d = world_.disks;
    auto& bd = world_.bonds;
    const double dt = world_.dt;
    const Mat2& L = world_.velocity_gradient;
    const Cell& cell = world_.cell;
    // stress and damping sums in blocks (parallel.hpp): a new block where the first disk's
    // block of kReductionBlock disks changes or the bond index reaches a multiple of it
    Mat2 sum, block_sum;
    double dissipated = 0.0, block_dissipated = 0.0;
    std::size_t block_disk = static_cast<std::size_t>(-1);
    bool any_broken = false;
    bond_broken_.assign(bd.size(), 0);
    for (std::size_t k = 0; k < bd.size(); ++k) {
        const std::int32_t i = bd.i[k], j = bd.j[k];
        if (k % kReductionBlock == 0 || static_cast<std::size_t>(i) / kReductionBlock != block_disk) {
            sum += block_sum;
            dissipated += block_dissipated;
            block_sum = Mat2{};
            block_dissipated = 0.0;
            block_disk = static_cast<std::size_t>(i) / kReductionBlock;
        }
        const BondMaterial& m = world_.bond_materials[bd.material[k]];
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
        world_.fracture_work += u.released;
        world_.surface_work += u.surface;
        if (u.broken) {
            bond_broken_[k] = 1;
            any_broken = true;
            const Vec2 mid = d.position[i] + n * li;
            world_.breaks.push_back(BreakRecord{world_.step + 1, world_.time + dt, i, j, cell.wrap(mid), u.mode});
            continue;
        }
        bd.beta[k] = u.beta;
        bd.fn[k] = u.fn;
        bd.fs[k] = u.fs;
        bd.moment[k] = u.moment;
        double fn = u.fn, fs = u.fs;
        const double zeta = controls_.viscous_damping.value_or(m.damping_ratio);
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
    stress_.bond = sum;
    world_.damping_work += dissipated;
    if (any_broken) {
        world_.bonds_broken += std::count(bond_broken_.begin(), bond_broken_.end(), 1);
        bd.erase_flagged(bond_broken_);
    }
}

void Simulation::wall_forces() {
    auto& d = world_.disks;
    const auto& mat = world_.disk_material;
    const LinearContactLaw law{mat.wall_kn > 0.0 ? mat.wall_kn : mat.kn, mat.ks, mat.friction};
    const double zeta_n = controls_.viscous_damping.value_or(mat.damping_ratio);
    const double zeta_s = controls_.viscous_damping.value_or(mat.shear_damping_ratio);
    const double dt = world_.dt;
    const std::size_t n_disks = d.size();
    if (world_.wall_shear.size() != world_.walls.size() * n_disks)
        world_.wall_shear.assign(world_.walls.size() * n_disks, 0.0);
    // a disk moves with v + L x (the fluctuation plus the cell's mean field); the walls do not
    // deform with the cell. Without a velocity gradient the sum is left out (it would only
    // change the sign of a zero).
    const Mat2& L = world_.velocity_gradient;
    const bool mean_field = L.xx != 0.0 || L.xy != 0.0 || L.yx != 0.0 || L.yy != 0.0;
    for (std::size_t w = 0; w < world_.walls.size(); ++w) {
        Wall& wall = world_.walls[w];
        wall.force = Vec2{};
        double* hist = world_.wall_shear.data() + w * n_disks;
        if (!wall.active) {
            std::fill(hist, hist + n_disks, 0.0);
            continue;
        }
        for (std::size_t k = 0; k < n_disks; ++k) {
            const double dist = dot(d.position[k] - wall.point, wall.normal);
            const double overlap = d.radius[k] - dist;
            if (overlap <= 0.0) {
                hist[k] = 0.0;
                continue;
            }
            // the wall is the second body; n points from the disk to the wall
            const Vec2 n = -wall.normal, t = perp(n);
            const double a = d.radius[k] - overlap;
            const Vec2 v_disk = mean_field ? d.velocity[k] + L * d.position[k] : d.velocity[k];
            const Vec2 vrel = wall.velocity - v_disk;
            const double vn = dot(vrel, n);
            const double vt = dot(vrel, t) - d.omega[k] * a;
            const double m = 1.0 / d.inv_mass[k];
            const ContactForce cf = evaluate_linear_contact(law, overlap, vn, vt, viscous_coefficient(zeta_n, m, law.kn),
                                                            viscous_coefficient(zeta_s, m, law.ks), dt, hist[k]);
            const Vec2 f_wall = n * cf.normal + t * cf.shear;
            d.force[k] -= f_wall;
            d.moment[k] -= a * cf.shear;
            wall.force += f_wall;
        }
    }
}

// ---- 4. loading controls --------------------------------------------------------------

void Simulation::control_cell() {
    const double dt = world_.dt > 0.0 ? world_.dt : 1.0;
    control_walls(dt);
    const CellControl& c = controls_.cell;
    if (!c.active()) return;
    const double V = measurement_volume(world_);
    const Mat2 s = average_stress();
    // The affine stiffness of the assembly, from the normal springs of the touching contacts
    // and the bonds (their present, damaged stiffness): ds_ij/dt = C_ijkl L_kl with C_ijkl =
    // sum of k l^2 n_i n_j n_k n_l / V. Against an isotropic rate e, d(s11 + s22)/dt = K e with
    // K = sum of k l^2 / V: the plant of the pressure servo; a component servo's plant is its
    // diagonal term (C_xxxx for s11), and the components prescribed as rates are fed forward
    // through the cross terms (a biaxial test's axial rate loads s11 by C_xxyy L_yy: the
    // servo supplies -C_xxyy L_yy / C_xxxx at once instead of waiting for the error).
    // (include/dembond/servo.hpp; docs/model.md §11)
    double K = 0.0;
    double c_xxxx = 0.0, c_yyyy = 0.0, c_xxyy = 0.0, c_xxxy = 0.0, c_yyxy = 0.0;
    auto add_spring = [&](double k_l2, Vec2 n) {  // k l^2 and the unit normal
        const double xx = n.x * n.x, yy = n.y * n.y, xy = n.x * n.y;
        c_xxxx += k_l2 * xx * xx;
        c_yyyy += k_l2 * yy * yy;
        c_xxyy += k_l2 * xx * yy;
        c_xxxy += k_l2 * xx * xy;
        c_yyxy += k_l2 * yy * xy;
    };
    const bool components = c.xx.mode == StrainControl::Mode::stress || c.yy.mode == StrainControl::Mode::stress;
    {
        const auto& d = world_.disks;
        const auto& pr = world_.pairs;
        for (std::size_t k = 0; k < pr.size(); ++k) {
            const Vec2 b = world_.cell.minimum_image(d.position[pr.j[k]] - d.position[pr.i[k]]);
            const double rs = d.radius[pr.i[k]] + d.radius[pr.j[k]];
            if (norm2(b) < rs * rs) {
                K += world_.disk_material.kn * norm2(b);
                if (components) add_spring(world_.disk_material.kn * norm2(b), b / norm(b));
            }
        }
        const auto& bd = world_.bonds;
        for (std::size_t k = 0; k < bd.size(); ++k) {
            const double factor = bd.alpha[k] > 0.0 ? std::max(0.0, 1.0 - bd.beta[k] / bd.alpha[k]) : 1.0;
            K += bd.kn0[k] * factor * bd.rest_length[k] * bd.rest_length[k];
            if (components) {
                const Vec2 b = world_.cell.minimum_image(d.position[bd.j[k]] - d.position[bd.i[k]]);
                if (norm2(b) > 0.0) add_spring(bd.kn0[k] * factor * bd.rest_length[k] * bd.rest_length[k], b / norm(b));
            }
        }
        K /= V;
        for (double* x : {&c_xxxx, &c_yyyy, &c_xxyy, &c_xxxy, &c_yyxy}) *x /= V;
    }
    ServoTuning tuning{c.servo_gain, c.servo_relax_steps, c.servo_integral * c.servo_relax_steps, c.max_rate};
    auto rate_of = [](const StrainControl& sc) { return sc.mode == StrainControl::Mode::rate ? sc.rate : 0.0; };
    const double rate_xx = rate_of(c.xx), rate_yy = rate_of(c.yy), rate_xy = rate_of(c.xy);
    Mat2 L;
    L.xx = rate_xx;
    L.yy = rate_yy;
    L.xy = L.yx = rate_xy;
    // measured more tensile than the target: compress (a negative rate); with nothing touching
    // yet (no stiffness) the loop runs at its cap and there is nothing to feed forward
    auto feed_forward = [](double cross, double diagonal) { return diagonal > 0.0 ? cross / diagonal : 0.0; };
    if (c.xx.mode == StrainControl::Mode::stress)
        L.xx = cell_loops_[0].update(c.xx.stress, s.xx, c_xxxx, dt, tuning) -
               feed_forward(c_xxyy * rate_yy + 2.0 * c_xxxy * rate_xy, c_xxxx);
    if (c.yy.mode == StrainControl::Mode::stress)
        L.yy = cell_loops_[1].update(c.yy.stress, s.yy, c_yyyy, dt, tuning) -
               feed_forward(c_xxyy * rate_xx + 2.0 * c_yyxy * rate_xy, c_yyyy);
    if (c.xy.mode == StrainControl::Mode::stress)
        L.xy = L.yx = cell_loops_[2].update(c.xy.stress, 0.5 * (s.xy + s.yx), K, dt, tuning);
    if (c.pressure) {
        const double p = -0.5 * (s.xx + s.yy);
        // dp/dt = -K e / 2 under an isotropic rate e: the loop drives -p with stiffness K / 2
        // (an explicit gain is per unit of p, as in the proportional servo it replaces)
        ServoTuning pt = tuning;
        pt.gain = 2.0 * c.servo_gain;
        const double e = cell_loops_[3].update(-*c.pressure, -p, 0.5 * K, dt, pt);
        L.xx += e;
        L.yy += e;
    }
    world_.velocity_gradient = L;
}

void Simulation::control_walls(double dt) {
    const auto& d = world_.disks;
    const auto& mat = world_.disk_material;
    const double kw = mat.wall_kn > 0.0 ? mat.wall_kn : mat.kn;
    for (std::size_t c = 0; c < controls_.walls.size(); ++c) {
        const WallControl& wc = controls_.walls[c];
        if (!wc.servo() || !wc.active) continue;
        Wall& wall = world_.walls[wc.wall];
        // the disks touching the wall: their springs are the plant's stiffness, their extent
        // along the wall the length that carries the stress
        const Vec2 t = perp(wall.normal);
        double stiffness = 0.0, lo = 1e300, hi = -1e300;
        for (std::size_t k = 0; k < d.size(); ++k) {
            if (dot(d.position[k] - wall.point, wall.normal) >= d.radius[k]) continue;
            stiffness += kw;
            const double along = dot(d.position[k] - wall.point, t);
            lo = std::min(lo, along - d.radius[k]);
            hi = std::max(hi, along + d.radius[k]);
        }
        wall_lengths_[c] = hi > lo ? hi - lo : 0.0;
        const double pushed = -dot(wall.force, wall.normal);  // compressive force on the disks, N/m
        double target = wc.force.value_or(0.0);
        if (wc.stress) target = *wc.stress * wall_lengths_[c];
        const ServoTuning tuning{0.0, wc.servo_relax_steps, wc.servo_integral * wc.servo_relax_steps, wc.max_speed};
        // d(pushed)/dt = stiffness * (normal speed into the disks)
        const double speed = wall_loops_[c].update(target, pushed, stiffness, dt, tuning);
        wall.velocity = wc.velocity + wall.normal * speed;
    }
}

std::vector<ServoReport> Simulation::servo_reports() const {
    std::vector<ServoReport> out;
    const char* names[] = {"cell.xx", "cell.yy", "cell.xy", "cell.pressure"};
    for (int k = 0; k < 4; ++k)
        if (cell_loops_[k].steps() > 0)
            out.push_back({names[k], cell_loops_[k].steps(), cell_loops_[k].capped_steps(), cell_loops_[k].capped_after_settle()});
    for (std::size_t c = 0; c < wall_loops_.size(); ++c)
        if (wall_loops_[c].steps() > 0)
            out.push_back({"wall." + world_.walls[controls_.walls[c].wall].name, wall_loops_[c].steps(),
                           wall_loops_[c].capped_steps(), wall_loops_[c].capped_after_settle()});
    return out;
}

// ---- measurements of the last force evaluation -------------------------------------------

Mat2 Simulation::average_contact_stress() const { return stress_.contact * (1.0 / measurement_volume(world_)); }
Mat2 Simulation::average_bond_stress() const { return stress_.bond * (1.0 / measurement_volume(world_)); }
Mat2 Simulation::average_stress() const {
    return (stress_.contact + stress_.bond) * (1.0 / measurement_volume(world_));
}

}  // namespace dembond
