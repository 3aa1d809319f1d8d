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
// Stages 1-2 and the contacts and bonds of 3 run on the path chosen when the Simulation is
// built (step_path.hpp: the reference loops or the fast path); the walls and the controls
// are here.
#include "dembond/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "bond/bond_law.hpp"
#include "bond/damage_memo.hpp"
#include "contact/cement_face.hpp"
#include "contact/contact_laws.hpp"
#include "contact/rolling_resistance.hpp"
#include "engine/cement_faces.hpp"
#include "engine/servo_plant.hpp"
#include "engine/step_path.hpp"
#include "neighbors/neighbor_list.hpp"

namespace dembond {

namespace {

double wall_contact_stiffness(const DiskMaterial& m, double r, double overlap) {
    return visit_contact_law(m.contact_model, [&]<class Law>() {
        return Law::normal_stiffness(Law::wall_pass(m, {}), r, overlap);
    });
}

// The disk-wall contacts of the law Law, with the wall as the second body (Simulation::
// wall_forces: the loop is compiled per law).
template <class Law>
void wall_contacts(World& world, std::optional<double> viscous_damping, double dt) {
    auto& d = world.disks;
    const typename Law::Pass law = Law::wall_pass(world.disk_material, viscous_damping);
    const std::size_t n_disks = d.size();
    // a disk moves with v + L x (the fluctuation plus the cell's mean field); the walls do not
    // deform with the cell. Without a velocity gradient the sum is left out (it would only
    // change the sign of a zero).
    const Mat2& L = world.velocity_gradient;
    const bool mean_field = L.xx != 0.0 || L.xy != 0.0 || L.yx != 0.0 || L.yy != 0.0;
    for (std::size_t w = 0; w < world.walls.size(); ++w) {
        Wall& wall = world.walls[w];
        wall.force = Vec2{};
        double* hist = world.wall_shear.data() + w * n_disks;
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
            double unused_dissipated = 0.0, unused_friction = 0.0;
            const ContactForce cf = Law::template evaluate<false>(
                law, ContactPoint{overlap, d.radius[k], d.inv_mass[k], vn, vt, dt}, hist[k], unused_dissipated,
                unused_friction);
            const Vec2 f_wall = n * cf.normal + t * cf.shear;
            d.force[k] -= f_wall;
            d.moment[k] -= a * cf.shear;
            wall.force += f_wall;
        }
    }
}

}  // namespace

Simulation::Simulation(World world, SimulationOptions options)
    : world_(std::move(world)), options_(options) {
    double rmin = 1e300;
    for (double r : world_.disks.radius) rmin = std::min(rmin, r);
    if (world_.disks.size() == 0) rmin = 1.0;
    neighbors_ = std::make_unique<NeighborList>(options_.skin_fraction * rmin);
    path_ = make_step_path(options_);
    neighbors_->set_pool(path_->pool());
    world_.wall_shear.assign(world_.walls.size() * world_.disks.size(), 0.0);
    // a pair list made by hand (tests, a hand-edited World) may leave the rolling moments out:
    // they start at 0 like a new contact's (docs/rolling-resistance.md)
    world_.pairs.rolling_moment.resize(world_.pairs.size(), 0.0);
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
    // everything that can be refused is checked before anything changes
    for (const auto& wc : controls.walls)
        if (wc.wall < 0 || static_cast<std::size_t>(wc.wall) >= world_.walls.size())
            throw std::invalid_argument("wall control refers to an unknown wall");
    if (controls.prescribed.size() > 250) throw std::invalid_argument("at most 250 prescribed-velocity controls");
    // the group forces, per disk
    std::vector<Vec2> applied;
    for (const GroupForce& gf : controls.forces) {
        if (gf.group < 0 || static_cast<std::size_t>(gf.group) >= world_.group_names.size())
            throw std::invalid_argument("a force control refers to an unknown group");
        const std::uint32_t bit = 1u << gf.group;
        std::size_t members = 0;
        for (std::size_t k = 0; k < world_.disks.size(); ++k) members += (world_.disks.groups[k] & bit) ? 1 : 0;
        if (members == 0)
            throw std::invalid_argument("force on group \"" + world_.group_names[gf.group] +
                                        "\": the group has no disks (expected at least one)");
        applied.resize(world_.disks.size());
        const Vec2 share = gf.force * (1.0 / static_cast<double>(members));
        for (std::size_t k = 0; k < world_.disks.size(); ++k)
            if (world_.disks.groups[k] & bit) applied[k] += share;
    }
    controls_ = controls;
    for (const auto& wc : controls_.walls) {
        world_.walls[wc.wall].velocity = wc.velocity;
        world_.walls[wc.wall].active = wc.active;
    }
    std::fill(prescribed_.begin(), prescribed_.end(), 0);
    for (std::size_t c = 0; c < controls_.prescribed.size(); ++c) {
        const std::uint32_t bit = 1u << controls_.prescribed[c].group;
        for (std::size_t k = 0; k < world_.disks.size(); ++k)
            if (world_.disks.groups[k] & bit) prescribed_[k] = static_cast<std::uint8_t>(c + 1);
    }
    // the present forces change with the group forces at once (the next step uses them)
    for (std::size_t k = 0; k < applied_.size(); ++k) world_.disks.force[k] -= applied_[k];
    for (std::size_t k = 0; k < applied.size(); ++k) world_.disks.force[k] += applied[k];
    applied_ = std::move(applied);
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
    std::vector<double> kt(d.size()), kr(d.size());
    visit_contact_law(mat.contact_model, [&]<class Law>() {
        for (std::size_t k = 0; k < d.size(); ++k) {
            const ContactSprings springs = Law::bounding_springs(mat, d.radius[k]);
            kt[k] = springs.translation;
            kr[k] = springs.rotation;
        }
    });
    // the rolling spring in parallel with the law's rotational one, bounded with R_eff at most
    // the disk's radius (against a much larger disk)
    const RollingResistanceLaw rolling = rolling_resistance_law(mat);
    if (rolling.on())
        for (std::size_t k = 0; k < d.size(); ++k) kr[k] += rolling_stiffness(rolling, d.radius[k]);
    const auto& b = world_.bonds;
    for (std::size_t k = 0; k < b.size(); ++k)
        for (std::int32_t p : {b.i[k], b.j[k]}) {
            kt[p] = std::max({kt[p], b.kn0[k], b.ks0[k]});
            kr[p] = std::max(kr[p], b.kr0[k] + b.ks0[k] * d.radius[p] * d.radius[p]);
            // the face the bond may leave: the same kn0, ks0 and its k_theta (docs/cement-face.md)
            if (world_.bond_materials[b.material[k]].face_friction > 0.0)
                kr[p] = std::max(kr[p], face_moment_stiffness(b.kn0[k], b.alpha[k] * b.radius[k]) +
                                            b.ks0[k] * d.radius[p] * d.radius[p]);
        }
    const auto& f = world_.faces;
    for (std::size_t k = 0; k < f.size(); ++k)
        for (std::int32_t p : {f.i[k], f.j[k]}) {
            kt[p] = std::max({kt[p], f.kn[k], f.ks[k]});
            kr[p] = std::max(kr[p], face_moment_stiffness(f.kn[k], f.half_width[k]) + f.ks[k] * d.radius[p] * d.radius[p]);
        }
    double dt = 1e300;
    for (std::size_t k = 0; k < d.size(); ++k) {
        if (kt[k] > 0.0) dt = std::min(dt, std::sqrt(1.0 / (d.inv_mass[k] * kt[k])));
        if (kr[k] > 0.0) dt = std::min(dt, std::sqrt(1.0 / (d.inv_inertia[k] * kr[k])));
    }
    return safety * dt;
}

void Simulation::refresh_forces() {
    path_->invalidate();  // the pairs or bonds may have been edited
    compute_forces(false);
}

void Simulation::step() {
    if (!(world_.dt > 0.0)) throw std::logic_error("time step not set");
    path_->integrate(world_, controls_, prescribed_, *neighbors_);  // 1, 2
    applied_force_work();
    compute_forces(true);                                           // 3
    control_cell();                                                 // 4
    world_.time += world_.dt;
    ++world_.step;
}

// ---- 3. forces ----------------------------------------------------------------------------

void Simulation::compute_forces(bool advance) {
    // a refresh has no displacement increments: the forces of the present configuration only
    ForcePass pass{advance ? world_.dt : 0.0, advance, exact_damage_memo()};
    // a step's forces are at the positions where control_cell measures the plant next: the
    // pass that tests the pairs can hand it their terms of K (not the components' normals)
    const PlantNeed need = plant_need();
    if (advance && need.plant && !need.components) {
        if (!plant_) plant_ = std::make_unique<ServoPlant>();
        pass.plant_pair_terms = plant_->pair_terms(world_);
    }
    const ForceSums sums = path_->forces(world_, controls_, pass, bond_broken_, neighbors_->rebuilds());
    plant_pair_terms_given_ = sums.plant_pair_terms;
    stress_ = sums.stress;
    touching_ = sums.touching;
    // the broken cement faces, after the bonds that made them (the same serial loop whichever
    // path: docs/cement-face.md); their stress goes with the contacts', which they are
    if (!world_.faces.i.empty()) stress_.contact += cement_face_forces(world_, pass.dt, pass.energy);
    wall_forces(pass.dt);
    for (std::size_t k = 0; k < applied_.size(); ++k) world_.disks.force[k] += applied_[k];
}

// The group forces' work in the step just integrated: each disk moved by its new (mid-step)
// velocity times dt, so a constant force does f . v dt (a prescribed disk's velocity is its
// prescribed one; the agent holding it is counted by the integration).
void Simulation::applied_force_work() {
    double work = 0.0;
    for (std::size_t k = 0; k < applied_.size(); ++k) work += dot(applied_[k], world_.disks.velocity[k]);
    world_.boundary_work += work * world_.dt;
}

void Simulation::wall_forces(double dt) {
    const std::size_t n_disks = world_.disks.size();
    if (world_.wall_shear.size() != world_.walls.size() * n_disks)
        world_.wall_shear.assign(world_.walls.size() * n_disks, 0.0);
    visit_contact_law(world_.disk_material.contact_model,
                      [&]<class Law>() { wall_contacts<Law>(world_, controls_.viscous_damping, dt); });
}

DamageFactorMemo* Simulation::exact_damage_memo() {
    const bool exact = std::any_of(world_.bond_materials.begin(), world_.bond_materials.end(), [](const BondMaterial& m) {
        return visit_bond_law(
            m, [](const TrentCement& cement) { return cement.damage_law == DamageLaw::exact; },
            [](const LinearBondSprings&) { return false; });
    });
    // the reference path is the definition: it recomputes the factors every time
    if (!exact || options_.reference) return nullptr;
    if (!damage_memo_) damage_memo_ = std::make_unique<DamageFactorMemo>();
    return damage_memo_.get();
}

// ---- 4. loading controls --------------------------------------------------------------

// Whether the cell's servos need the plant, and its components: a servo on s11 or s22 reads
// them; the pressure and shear servos read K. A cell driven by rates alone has no loop to
// feed (compaction's every step would otherwise pass over every pair and bond for nothing).
Simulation::PlantNeed Simulation::plant_need() const {
    const CellControl& c = controls_.cell;
    if (!c.active()) return {};
    const bool components = c.xx.mode == StrainControl::Mode::stress || c.yy.mode == StrainControl::Mode::stress;
    return {components || c.xy.mode == StrainControl::Mode::stress || c.pressure.has_value(), components};
}

void Simulation::control_cell() {
    // the pairs' terms of the plant from this step's force pass, if it wrote them (compute_forces)
    const bool pair_terms_given = std::exchange(plant_pair_terms_given_, false);
    const double dt = world_.dt > 0.0 ? world_.dt : 1.0;
    control_walls(dt);
    const CellControl& c = controls_.cell;
    if (!c.active()) return;
    const double V = measurement_volume(world_);
    const Mat2 s = average_stress();
    // The plant (servo_plant.hpp): a component servo's is its diagonal term of C (C_xxxx
    // for s11), and the components prescribed as rates are fed forward through the cross
    // terms (a biaxial test's axial rate loads s11 by C_xxyy L_yy: the servo supplies
    // -C_xxyy L_yy / C_xxxx at once instead of waiting for the error); the pressure servo's
    // is K. (include/dembond/servo.hpp; docs/model.md §11)
    const auto [plant, components] = plant_need();
    PlantStiffness C;
    if (plant) {
        if (!plant_) plant_ = std::make_unique<ServoPlant>();
        C = plant_->measure(world_, components, V, exact_damage_memo(), path_->pool(), pair_terms_given);
    }
    const double K = C.K, c_xxxx = C.c_xxxx, c_yyyy = C.c_yyyy, c_xxyy = C.c_xxyy, c_xxxy = C.c_xxxy,
                 c_yyxy = C.c_yyxy;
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
    for (std::size_t c = 0; c < controls_.walls.size(); ++c) {
        const WallControl& wc = controls_.walls[c];
        if (!wc.servo() || !wc.active) continue;
        Wall& wall = world_.walls[wc.wall];
        // the disks touching the wall: their springs are the plant's stiffness, their extent
        // along the wall the length that carries the stress
        const Vec2 t = perp(wall.normal);
        double stiffness = 0.0, lo = 1e300, hi = -1e300;
        for (std::size_t k = 0; k < d.size(); ++k) {
            const double dist = dot(d.position[k] - wall.point, wall.normal);
            if (dist >= d.radius[k]) continue;
            stiffness += wall_contact_stiffness(world_.disk_material, d.radius[k], d.radius[k] - dist);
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
