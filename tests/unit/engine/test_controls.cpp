// What a stage prescribes (docs/model.md §2, §11-§12): gravity (leapfrog exact for a constant
// force), Cundall's local damping, prescribed-velocity groups, walls moving at their
// velocity, the stable time step, and the three kinds of stage end through a run.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include "dembond/run.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::make_world;

TEST(Gravity, FreeFallIsExactForAConstantForce) {
    // Leapfrog with a constant force is exact: starting from rest (v(-dt/2) = 0), after n
    // steps v = g n dt and x = x0 + g dt^2 (1 + 2 + ... + n) = x0 + g t (t + dt) / 2,
    // t = n dt. That is g t^2 / 2 for a body whose velocity at t = 0 is g dt / 2, the
    // mid-step velocity being the stored one. Checked to rounding (1e-12 relative).
    World w = make_world(Cell{});
    add_disk(w, {0.0, 1.0}, 1e-3);
    const double dt = 1e-4, g = 9.81;
    w.dt = dt;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    Controls c;
    c.gravity = {0.0, -g};
    sim.set_controls(c);
    const int n = 1000;
    for (int s = 0; s < n; ++s) sim.step();
    const double t = n * dt;
    const auto& d = sim.world().disks;
    EXPECT_NEAR(d.position[0].y, 1.0 - 0.5 * g * t * (t + dt), 1e-12);
    EXPECT_NEAR(d.velocity[0].y, -g * t, g * t * 1e-12);
    EXPECT_DOUBLE_EQ(d.position[0].x, 0.0);
    EXPECT_NEAR(sim.world().time, t, 1e-13);  // the time is a running sum of dt: n rounding errors
    EXPECT_EQ(sim.world().step, n);
    // against the continuous g t^2 / 2 from rest: off by exactly g t dt / 2 (0.1 % here)
    EXPECT_NEAR(1.0 - d.position[0].y - 0.5 * g * t * t, 0.5 * g * t * dt, 1e-12);
}

TEST(Damping, LocalDampingOfAFallingDisk) {
    // Cundall's local damping adds -alpha |F| sign(v) per degree of freedom. Falling
    // (v < 0) under F = -m g it adds +alpha m g: the acceleration is (1 - alpha) g, except
    // in the first step where v = 0 and sign(v) = 0. So v_n = -g dt (1 + (1 - alpha)(n - 1)).
    World w = make_world(Cell{});
    add_disk(w, {0.0, 0.0}, 1e-3);
    const double dt = 1e-4, g = 10.0, alpha = 0.7;
    w.dt = dt;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    Controls c;
    c.gravity = {0.0, -g};
    c.local_damping = alpha;
    sim.set_controls(c);
    const int n = 200;
    for (int s = 0; s < n; ++s) sim.step();
    const double v = -g * dt * (1.0 + (1.0 - alpha) * (n - 1));
    EXPECT_NEAR(sim.world().disks.velocity[0].y, v, std::abs(v) * 1e-12);
    // the damping removed energy: the work of gravity minus the kinetic energy
    const double m = testing::disk_mass(2650.0, 1e-3);
    const double drop = -sim.world().disks.position[0].y;
    const double removed = m * g * drop - 0.5 * m * v * v;
    EXPECT_GT(removed, 0.0);
    EXPECT_NEAR(sim.world().damping_work, removed, 0.01 * removed);
}

TEST(Prescribed, GroupMovesAtItsVelocityWhilePushingOthers) {
    // A row of three touching disks; the middle one is prescribed (v, w) and drives
    // through its neighbours: it moves by exactly v dt per step and keeps its velocity
    // whatever the contact forces, while the free disks are pushed.
    World w = make_world(Cell{}, 1e8, 5e7, 0.5);
    add_disk(w, {0.0, 0.0}, 1e-3);
    add_disk(w, {2.0e-3, 0.0}, 1e-3);
    add_disk(w, {4.0e-3, 0.3e-3}, 1e-3);
    const int g = w.add_group("driver");
    w.disks.groups[1] = 1u << g;
    w.dt = 1e-7;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    const Vec2 v{0.5, -0.2};
    const double omega = 30.0;
    Controls c;
    c.prescribed = {PrescribedVelocity{g, v, omega}};
    sim.set_controls(c);
    const int n = 2000;
    std::size_t touching = 0;
    for (int s = 0; s < n; ++s) {
        sim.step();
        touching += sim.touching_pairs();
    }
    const auto& d = sim.world().disks;
    EXPECT_GT(touching, 0u);
    EXPECT_NEAR(d.position[1].x, 2.0e-3 + v.x * n * 1e-7, 1e-15);
    EXPECT_NEAR(d.position[1].y, v.y * n * 1e-7, 1e-15);
    EXPECT_EQ(d.velocity[1], v);
    EXPECT_EQ(d.omega[1], omega);
    EXPECT_NEAR(d.theta[1], omega * n * 1e-7, 1e-15);
    EXPECT_GT(norm(d.velocity[2]), 0.01) << "the free disk ahead was pushed";
    EXPECT_GT(sim.world().boundary_work, 0.0) << "the driver did work on the assembly";
}

TEST(GroupForce, SharedEquallyAndItsWorkCounted) {
    // [[stage.force]]: F = (0, -3) N/m on a group of two free, separated disks, 1.5 N/m each.
    // Leapfrog with a constant force from rest: v_n = a n dt, and the work is the force times
    // the displacement, sum of F v_k dt = F a dt^2 n (n + 1) / 2 per disk (a = F / (2 m)),
    // which the boundary work counts; the disk outside the group does not move.
    World w = make_world(Cell{});
    add_disk(w, {0.0, 0.0}, 1e-3);
    add_disk(w, {5e-3, 0.0}, 1e-3);
    add_disk(w, {10e-3, 0.0}, 1e-3);
    const int g = w.add_group("row");
    w.disks.groups[0] = w.disks.groups[2] = 1u << g;
    const double dt = 1e-6;
    w.dt = dt;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    Controls c;
    c.forces = {GroupForce{g, {0.0, -3.0}}};
    sim.set_controls(c);
    EXPECT_EQ(sim.world().disks.force[0], (Vec2{0.0, -1.5})) << "the present forces include it at once";
    const int n = 400;
    for (int s = 0; s < n; ++s) sim.step();
    const auto& d = sim.world().disks;
    const double m = testing::disk_mass(2650.0, 1e-3), a = -1.5 / m;
    for (int k : {0, 2}) {
        EXPECT_NEAR(d.velocity[k].y, a * n * dt, std::abs(a * n * dt) * 1e-12);
        EXPECT_NEAR(d.position[k].y, a * dt * dt * n * (n + 1) / 2.0, std::abs(a) * dt * dt * n * n * 1e-12);
        EXPECT_EQ(d.force[k], (Vec2{0.0, -1.5}));
    }
    EXPECT_EQ(d.velocity[1], (Vec2{0.0, 0.0}));
    const double work = 2.0 * 1.5 * std::abs(a) * dt * dt * n * (n + 1) / 2.0;
    EXPECT_NEAR(sim.world().boundary_work, work, work * 1e-12);
    // a force on a group without disks is refused
    const int empty = sim.world().add_group("empty");
    c.forces = {GroupForce{empty, {1.0, 0.0}}};
    EXPECT_THROW(sim.set_controls(c), std::invalid_argument);
}

TEST(Walls, MovingWallPushesADisk) {
    // A wall (normal +x) moving at V = 0.1 m/s hits a disk at rest, 1 nm away. The wall
    // moves at its velocity whatever the force, and with an elastic (undamped) contact the
    // disk leaves at 2 V (an elastic collision with an infinite mass); with a damping
    // ratio zeta it leaves at (1 + e) V, e = exp(-zeta pi / sqrt(1 - zeta^2)) with m* = m.
    // dt = 10 ns against a contact time pi sqrt(m / kn) = 29 us: 1 % tolerance as for
    // the two-disk collisions (tests/validation/test_restitution.cpp).
    for (double zeta : {0.0, 0.3}) {
        World w = make_world(Cell{}, 1e8, 5e7, 0.5, zeta);
        add_disk(w, {1e-3 + 1e-9, 0.0}, 1e-3);
        w.walls.push_back(Wall{"piston", {0.0, 0.0}, {1.0, 0.0}, {}, true, {}});
        const double dt = 1e-8, V = 0.1;
        w.dt = dt;
        Simulation sim(std::move(w), SimulationOptions::from_environment());
        Controls c;
        WallControl moving;
        moving.velocity = {V, 0.0};
        c.walls = {moving};
        sim.set_controls(c);
        double peak_wall_force = 0.0;
        const int n = 5000;
        for (int s = 0; s < n; ++s) {
            sim.step();
            peak_wall_force = std::min(peak_wall_force, sim.world().walls[0].force.x);
        }
        const World& world = sim.world();
        const double e = std::exp(-zeta * testing::kPi / std::sqrt(1.0 - zeta * zeta));
        EXPECT_NEAR(world.walls[0].point.x, V * n * dt, 1e-15);
        EXPECT_NEAR(world.disks.velocity[0].x, (1.0 + e) * V, 0.01 * (1.0 + e) * V) << "zeta " << zeta;
        EXPECT_NEAR(world.disks.velocity[0].y, 0.0, 1e-15);
        EXPECT_GT(world.disks.position[0].x - world.walls[0].point.x, 1e-3) << "the disk left the wall";
        // the disk pushed back on the wall (force on the wall along -x); peak elastic force
        // is V sqrt(kn m) = 0.1 * sqrt(1e8 * 8.3e-3) = 91 N/m
        EXPECT_LT(peak_wall_force, 0.0);
        if (zeta == 0.0) {
            const double m = testing::disk_mass(2650.0, 1e-3);
            EXPECT_NEAR(-peak_wall_force, V * std::sqrt(1e8 * m), 0.01 * V * std::sqrt(1e8 * m));
            // the work done by the wall is the kinetic energy given to the disk
            EXPECT_NEAR(world.boundary_work, 0.5 * m * 4.0 * V * V, 0.01 * 0.5 * m * 4.0 * V * V);
        }
    }
}

TEST(Walls, ADiskCarriedByTheMeanFieldSlidesOnAWall) {
    // A disk touching a floor (normal +y) in a cell stretched along x (L_xx = 2 /s): its
    // velocity is v + L x, so at rest in the fluctuation (v = 0) it slides at 2 x along the
    // floor, and friction opposes that: after one step the shear spring is ks (2 x) dt, below
    // the Coulomb limit, pushing the disk along -x. Carried by v = -L x instead, it is at rest
    // and feels no friction.
    for (bool at_rest : {false, true}) {
        World w = make_world(Cell{}, 1e8, 5e7, 0.5);
        const Vec2 x0{0.2, 1e-3 - 1e-6};  // overlapping the floor by 1 um: normal force 100 N/m
        const Mat2 L{2.0, 0.0, 0.0, 0.0};
        add_disk(w, x0, 1e-3, at_rest ? Vec2{-L.xx * x0.x, 0.0} : Vec2{});
        w.walls.push_back(Wall{"floor", {0.0, 0.0}, {0.0, 1.0}, {}, true, {}});
        w.velocity_gradient = L;
        const double dt = 1e-8;
        w.dt = dt;
        Simulation sim(std::move(w), SimulationOptions::from_environment());
        sim.step();
        const World& world = sim.world();
        const Vec2 x = world.disks.position[0], v = world.disks.velocity[0];
        const double slip = v.x + L.xx * x.x;  // the disk's velocity along the floor
        EXPECT_NEAR(world.disks.force[0].x, -5e7 * slip * dt, 1e-9 * 5e7 * 0.4 * dt) << "at rest " << at_rest;
        EXPECT_NEAR(world.disks.force[0].y, 1e8 * (1e-3 - x.y), 1e-6);
        if (at_rest) EXPECT_LT(std::abs(world.disks.force[0].x), 1e-6 * 5e7 * 0.4 * dt);
        else EXPECT_NEAR(world.disks.force[0].x, -5e7 * 0.4 * dt, 1e-3 * 5e7 * 0.4 * dt);
    }
}

TEST(Walls, InactiveWallIsIgnored) {
    World w = make_world(Cell{});
    add_disk(w, {0.5e-3, 0.0}, 1e-3);  // overlapping the wall plane by 0.5 mm
    w.walls.push_back(Wall{"floor", {0.0, 0.0}, {1.0, 0.0}, {}, true, {}});
    w.dt = 1e-7;
    Simulation sim(std::move(w), SimulationOptions::from_environment());
    // active: kn u = 1e8 * 5e-4 = 5e4 N/m along +x on the disk
    EXPECT_NEAR(sim.world().disks.force[0].x, 5e4, 5e4 * 1e-12);
    Controls c;
    WallControl off;
    off.active = false;
    c.walls = {off};
    sim.set_controls(c);
    sim.refresh_forces();
    EXPECT_DOUBLE_EQ(sim.world().disks.force[0].x, 0.0);
}

TEST(TimeStep, StableTimeStepFromTheStiffestSpring) {
    // One disk, m = rho pi R^2, I = m R^2 / 2, contact kn = 1e8 and ks = 2e8 N/m^2:
    // translation sqrt(m / kn), rotation sqrt(I / (ks R^2)) = sqrt(m / (2 ks)) = sqrt(m / 4e8),
    // the smaller; times the safety factor.
    World w = make_world(Cell{}, 1e8, 2e8);
    add_disk(w, {0.0, 0.0}, 1e-3);
    add_disk(w, {5e-3, 0.0}, 2e-3);
    const double m = testing::disk_mass(2650.0, 1e-3);
    {
        Simulation sim(w, SimulationOptions::from_environment());
        EXPECT_NEAR(sim.stable_time_step(0.2), 0.2 * std::sqrt(m / 4e8), 1e-20);
    }
    // a linear bond of kn0 = 1e10 N/m^2 on the small disk is stiffer still
    testing::add_linear_bond(w, 0, 1, 1e10, 1e6, 0.0);
    Simulation sim(w, SimulationOptions::from_environment());
    EXPECT_NEAR(sim.stable_time_step(0.2), 0.2 * std::sqrt(m / 1e10), 1e-20);
}

TEST(StageEnds, DurationStepsAndMeasuredCrossings) {
    // tests/data/stage_ends.toml: one stage per kind of end, the expected step counts
    // worked out in the file's comments.
    const auto out = testing::fresh_dir("stage-ends");
    const Scenario s = load_scenario(testing::data_file("stage_ends.toml"));
    RunOptions o;
    o.simulation = SimulationOptions::from_environment();
    o.out_dir = out;
    const RunResult r = run_scenario(s, o);
    ASSERT_EQ(r.status, "ok") << r.error;
    const nlohmann::json summary = nlohmann::json::parse(testing::read_text(out / "summary.json"));
    const auto& st = summary.at("stages");
    ASSERT_EQ(st.size(), 4u);
    EXPECT_EQ(st[0]["name"], "wait");
    EXPECT_EQ(st[0]["steps"], 26);
    EXPECT_EQ(st[0]["end_reason"], "duration");
    EXPECT_NEAR(st[0]["time"].get<double>(), 2.6e-5, 1e-15);
    EXPECT_EQ(st[1]["steps"], 40);
    EXPECT_EQ(st[1]["end_reason"], "steps");
    EXPECT_EQ(st[2]["steps"], 53);
    EXPECT_EQ(st[2]["end_reason"], "ev above 0.00105");
    EXPECT_EQ(st[3]["steps"], 8);
    EXPECT_EQ(st[3]["end_reason"], "ev below 0.00091");
    EXPECT_EQ(summary["steps"], 26 + 40 + 53 + 8);

    // series.csv (every step): the crossing row is the first past the value
    const testing::Csv csv = testing::read_csv(out / "series.csv");
    const int stage_col = csv.column("stage");
    ASSERT_GE(stage_col, 0);
    std::size_t last_squeeze = 0;
    for (std::size_t k = 0; k < csv.rows.size(); ++k)
        if (csv.rows[k][static_cast<std::size_t>(stage_col)] == "squeeze") last_squeeze = k;
    ASSERT_GT(last_squeeze, 0u);
    EXPECT_EQ(csv.number(last_squeeze, "step"), 26 + 40 + 53);
    EXPECT_GE(csv.number(last_squeeze, "ev"), 1.05e-3);
    EXPECT_LT(csv.number(last_squeeze - 1, "ev"), 1.05e-3);
    // ev is exactly the integral of the prescribed rates: 2 * 10 /s * 53 us
    EXPECT_NEAR(csv.number(last_squeeze, "ev"), 1.06e-3, 1e-12);
    EXPECT_NEAR(csv.number(last_squeeze, "e11"), -0.53e-3, 1e-12);
    std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace dembond
