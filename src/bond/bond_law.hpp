// The bond laws the engine can plug into its bond loop, selected per bond material by a
// switch outside any virtual call (docs/design.md, principle 3): the Trent bond (trent_*.cpp) and
// a linear bond with constant springs (for testing the plumbing and for peer benchmarks).
#pragma once

#include "dembond/trent_bond.hpp"

namespace dembond {

/// The elastic state of one bond at the end of a step, as the bond loop applies it.
struct BondUpdate {
    double fn = 0.0;        ///< normal force, tension positive, N/m
    double fs = 0.0;        ///< shear force, N/m
    double moment = 0.0;    ///< bending moment, N m/m
    double beta = 0.0;      ///< crack half-length / R
    double energy = 0.0;    ///< stored strain energy, J/m
    double released = 0.0;  ///< energy released by fracture in this step, J/m
    double surface = 0.0;   ///< nominal new-surface energy in this step, J/m
    bool broken = false;
    BreakMode mode = BreakMode::tension;
};

struct BondInput {
    double R, alpha, delta;          ///< geometry
    double kn0, ks0, kr0;            ///< intact stiffness
    double beta;                     ///< crack before the step
    double un, us, theta_r;          ///< total displacements at the end of the step
    double dt;
    bool breakable;
};

/// The present stiffness of a bond over its intact stiffness, per mode: the Trent bond's
/// damage law with its crack (docs/model.md §7, either law), 1 for the linear bond. What the
/// servos' plant (Simulation::control_cell) and the wave-speed estimate (wave_speed.cpp) read.
inline trent::DamageFactors present_stiffness_factors(const BondMaterial& m, double alpha, double beta, double delta) {
    if (m.model == BondModel::linear) return {};
    return trent::damage_factors(m.damage_law, alpha, beta, delta);
}

inline BondUpdate update_bond(const BondMaterial& m, const BondInput& in) {
    BondUpdate out;
    if (m.model == BondModel::linear) {
        out.fn = in.kn0 * in.un;
        out.fs = in.ks0 * in.us;
        out.moment = in.kr0 * in.theta_r;
        out.energy = 0.5 * (out.fn * in.un + out.fs * in.us + out.moment * in.theta_r);
        if (in.breakable && out.fn > m.tensile_strength) {
            out.broken = true;
            out.released = out.energy;
            out.fn = out.fs = out.moment = out.energy = 0.0;
        }
        return out;
    }
    const trent::StepResult r =
        trent::advance(m, trent::Geometry{in.R, in.alpha, in.delta}, trent::Stiffness{in.kn0, in.ks0, in.kr0},
                       in.beta, trent::Displacements{in.un, in.us, in.theta_r}, in.dt, in.breakable);
    out.fn = r.fn;
    out.fs = r.fs;
    out.moment = r.moment;
    out.beta = r.beta;
    out.energy = r.energy;
    out.released = r.released;
    out.surface = r.surface;
    out.broken = r.growth == trent::Growth::broken;
    out.mode = r.mode;
    return out;
}

}  // namespace dembond
