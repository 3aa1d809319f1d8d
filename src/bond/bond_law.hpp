// The bond laws the engine can plug into its bond loop, selected per bond material by
// visit_bond_law, a branch outside any virtual call (docs/design.md, principle 3): the Trent bond
// (trent_*.cpp, TrentCement) and a linear bond with constant springs (LinearBondSprings, for
// testing the plumbing and for peer benchmarks).
#pragma once

#include "bond/damage_memo.hpp"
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
/// servos' plant (Simulation::control_cell) and the wave-speed estimate (wave_speed.cpp) read;
/// with a memo, bond k's exact-law factors come through its entry (the same bits).
inline trent::DamageFactors present_stiffness_factors(const BondMaterial& m, double alpha, double beta, double delta,
                                                      DamageFactorMemo* memo = nullptr, std::size_t k = 0) {
    return visit_bond_law(
        m,
        [&](const TrentCement& cement) {
            return memo ? memo->factors(k, cement.damage_law, alpha, beta, delta)
                        : trent::damage_factors(cement.damage_law, alpha, beta, delta);
        },
        [](const LinearBondSprings&) { return trent::DamageFactors{}; });
}

/// The intact stiffness of a new bond: eq. 1 and its shear and bending analogues for the
/// Trent bond, the material's springs for the linear bond.
inline trent::Stiffness intact_bond_stiffness(const BondMaterial& m, double R, double alpha, double delta) {
    return visit_bond_law(
        m, [&](const TrentCement& cement) { return trent::intact_stiffness(cement, R, alpha, delta); },
        [](const LinearBondSprings& springs) { return trent::Stiffness{springs.kn, springs.ks, springs.kr}; });
}

/// The linear bond: constant springs, broken (all its energy released) when the tension
/// passes the material's cap.
inline BondUpdate update_linear_bond(const LinearBondSprings& springs, const BondInput& in) {
    BondUpdate out;
    out.fn = in.kn0 * in.un;
    out.fs = in.ks0 * in.us;
    out.moment = in.kr0 * in.theta_r;
    out.energy = 0.5 * (out.fn * in.un + out.fs * in.us + out.moment * in.theta_r);
    if (in.breakable && out.fn > springs.tensile_strength) {
        out.broken = true;
        out.released = out.energy;
        out.fn = out.fs = out.moment = out.energy = 0.0;
    }
    return out;
}

/// The Trent bond: one step of trent::advance.
inline BondUpdate bond_update_of(const trent::StepResult& r) {
    BondUpdate out;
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

inline BondUpdate update_trent_bond(const TrentCement& cement, const BondInput& in) {
    return bond_update_of(trent::advance(cement, trent::Geometry{in.R, in.alpha, in.delta},
                                         trent::Stiffness{in.kn0, in.ks0, in.kr0}, in.beta,
                                         trent::Displacements{in.un, in.us, in.theta_r}, in.dt, in.breakable));
}

inline BondUpdate update_bond(const BondMaterial& m, const BondInput& in) {
    return visit_bond_law(
        m, [&](const TrentCement& cement) { return update_trent_bond(cement, in); },
        [&](const LinearBondSprings& springs) { return update_linear_bond(springs, in); });
}

}  // namespace dembond
