// What a stage of a run prescribes: the loading of the periodic cell, walls, gravity,
// damping and prescribed velocities (docs/model.md §3, §11-§12). The engine reads these at named
// points of the step (src/engine/simulation.cpp: integrate, wall_forces, control_cell).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dembond/vec2.hpp"

namespace dembond {

/// Control of one component of the cell's velocity gradient.
struct StrainControl {
    enum class Mode { none, rate, stress } mode = Mode::none;
    double rate = 0.0;     ///< prescribed strain rate, 1/s (Mode::rate)
    double stress = 0.0;   ///< target stress component, Pa, tension positive (Mode::stress)
};

/// The cell's loading: per-component strain rates or stress servos, plus an isotropic
/// servo on the mean stress that adds the same rate to both normal components.
struct CellControl {
    StrainControl xx, yy, xy;            ///< xy: symmetric shear rate (L_xy = L_yx = rate)
    std::optional<double> pressure;      ///< target mean stress p = -(s11 + s22)/2, Pa (servo)
    double servo_gain = 0.0;             ///< 1/(Pa s); 0: chosen from the assembly stiffness
    double servo_relax_steps = 2000.0;   ///< automatic gain: the servo closes the gap in about this many steps
    /// integral time of the servo in units of servo_relax_steps (include/dembond/servo.hpp; 4:
    /// critically damped on the affine stiffness); 0: proportional only
    double servo_integral = 4.0;
    double max_rate = 0.0;               ///< cap on each servo rate, 1/s (0: no cap)
    bool active() const {
        return xx.mode != StrainControl::Mode::none || yy.mode != StrainControl::Mode::none ||
               xy.mode != StrainControl::Mode::none || pressure.has_value();
    }
};

/// A wall moved at a velocity, or servo-controlled along its normal to a compressive force
/// or stress on the disks (a platen). The servo adds its normal speed to `velocity`.
struct WallControl {
    int wall = 0;            ///< index into World::walls
    Vec2 velocity;           ///< m/s
    bool active = true;
    std::optional<double> force;   ///< target compressive normal force on the disks, N/m (servo)
    std::optional<double> stress;  ///< target compressive normal stress, Pa: force / contact length (servo)
    double max_speed = 0.0;        ///< cap on the servo's normal speed, m/s (required with a servo)
    double servo_relax_steps = 2000.0;
    double servo_integral = 4.0;   ///< as CellControl::servo_integral
    bool servo() const { return force.has_value() || stress.has_value(); }
};

struct PrescribedVelocity {
    int group = 0;           ///< group bit index
    Vec2 velocity;           ///< m/s
    double omega = 0.0;      ///< rad/s
};

/// A constant force on a group of disks, shared equally by them: a stress step on a boundary
/// row is its stress times the row's width (docs/waves.md). Its work counts as boundary work.
struct GroupForce {
    int group = 0;           ///< group bit index
    Vec2 force;              ///< total on the group, N/m
};

struct Controls {
    Vec2 gravity;                        ///< m/s^2
    double local_damping = 0.0;          ///< Cundall's alpha_loc in [0, 1)
    std::optional<double> viscous_damping;  ///< overrides the contact and bond damping ratios when set
    CellControl cell;
    std::vector<WallControl> walls;
    std::vector<PrescribedVelocity> prescribed;
    std::vector<GroupForce> forces;
};

/// A measured quantity (a series.csv column) crossing a value.
struct Crossing {
    std::string quantity;
    enum class Test {
        above,                   ///< holds when quantity >= value
        below,                   ///< holds when quantity <= value
        below_fraction_of_peak,  ///< after a peak: quantity <= value * (its largest value in the stage)
    } test = Test::above;
    double value = 0.0;
    /// The quantity's change since the stage began instead of its value (e.g. a strain
    /// counted from the start of loading rather than from the start of the run).
    bool relative = false;
    /// below_fraction_of_peak: the peak must first exceed this (so that noise about zero at
    /// the start of loading is not taken for a peak).
    double min_peak = 0.0;
};

/// Holds when every one of its crossings holds at the same step ("all of").
struct StopCondition {
    std::vector<Crossing> all;
};

/// When a stage ends: whichever comes first of a duration, a step count, or any of the
/// stop conditions.
struct StageEnd {
    std::optional<double> duration;          ///< s
    std::optional<std::int64_t> steps;
    std::vector<StopCondition> conditions;
};

}  // namespace dembond
