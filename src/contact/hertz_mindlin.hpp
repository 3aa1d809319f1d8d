// The Hertz-Mindlin contact law (docs/model.md §4b): the Hertz normal force of two elastic
// spheres, applied per metre of thickness, and Mindlin's tangential stiffness carried
// incrementally with Coulomb friction (the "no-slip" Hertz-Mindlin model of DEM codes, Di
// Renzo & Di Maio 2004, without Thornton's rescaling of the stored shear force). A pure function of the contact's geometry and rates plus its shear history,
// used by the reference loops, the fast path and the walls alike (one definition).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <span>

#include "contact/linear_contact.hpp"
#include "dembond/materials.hpp"

namespace dembond {

/// The law's parameters, declared once (src/contact/hertz_mindlin.cpp): E, nu.
std::span<const ParameterSpec<DiskMaterial>> hertz_mindlin_parameters();

struct HertzMindlinLaw {
    double E_star = 0.0;    ///< 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2, Pa
    double G_star = 0.0;    ///< 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2, Pa
    double friction = 0.0;  ///< Coulomb mu
};

/// Two bodies of the disk material (a wall is a half-plane of the same material).
inline HertzMindlinLaw hertz_mindlin_law(const DiskMaterial& m) {
    const double G = m.E / (2.0 * (1.0 + m.nu));
    return HertzMindlinLaw{m.E / (2.0 * (1.0 - m.nu * m.nu)), G / (2.0 * (2.0 - m.nu)), m.friction};
}

/// The stiffness dF/d(overlap) of the Hertz normal force, 2 E* sqrt(R* overlap), N/m^2.
inline double hertz_normal_stiffness(const HertzMindlinLaw& law, double R, double overlap) {
    return 2.0 * law.E_star * std::sqrt(R * overlap);
}

/// [choice] The overlap bound of the stable time step (Simulation::stable_time_step): the
/// stiffness grows as sqrt(overlap), so the step is set by the stiffness at overlap =
/// kHertzOverlapBound R*, far beyond the overlaps of a sound run (about 1e-3 R*).
inline constexpr double kHertzOverlapBound = 0.1;

/// One evaluation of the law for a touching pair (overlap > 0, m), with R* the effective
/// radius, im_sum = 1/m1 + 1/m2 (the effective mass m* = 1/im_sum, read only with damping),
/// vn, vt as for evaluate_linear_contact. Normal force (4/3) E* sqrt(R*) overlap^(3/2) (per
/// metre of thickness) minus the dashpot cn vn, cn = 2 zeta_n sqrt(m* kn) with kn the present
/// normal stiffness 2 E* sqrt(R* overlap) (the dashpot of Tsuji et al. 1992, which makes the
/// restitution independent of the impact velocity); tangential stiffness kt = 8 G* sqrt(R*
/// overlap), the spring carried incrementally, Coulomb-limited, its dashpot cs = 2 zeta_s
/// sqrt(m* kt) not acting while sliding. With kEnergy, adds the dashpots' and the sliding's
/// dissipation of this step to the sums in the linear loops' order (normal dashpot, then
/// friction or shear dashpot).
template <bool kEnergy>
inline ContactForce evaluate_hertz_mindlin(const HertzMindlinLaw& law, double overlap, double R, double im_sum,
                                           double vn, double vt, double zeta_n, double zeta_s, double dt,
                                           double& shear_history, double& dissipated, double& friction) {
    const double root = std::sqrt(R * overlap);  // the half-width of the Hertz contact
    const double kn = 2.0 * law.E_star * root;
    const double kt = 8.0 * law.G_star * root;
    double cn = 0.0, cs = 0.0;
    if (zeta_n > 0.0 || zeta_s > 0.0) {
        const double mass = 1.0 / im_sum;
        cn = viscous_coefficient(zeta_n, mass, kn);
        cs = viscous_coefficient(zeta_s, mass, kt);
    }
    ContactForce f;
    f.normal = (4.0 / 3.0) * law.E_star * root * overlap - cn * vn;
    const double limit = law.friction * std::max(f.normal, 0.0);
    const double trial = shear_history - kt * vt * dt;
    if constexpr (kEnergy) dissipated += cn * vn * vn * dt;
    if (std::abs(trial) > limit) {
        shear_history = std::copysign(limit, trial);
        f.shear = shear_history;
        if constexpr (kEnergy) friction += limit * (std::abs(trial) - limit) / kt;
    } else {
        shear_history = trial;
        f.shear = trial - cs * vt;
        if constexpr (kEnergy) dissipated += cs * vt * vt * dt;
    }
    return f;
}

/// The Hertz-Mindlin law as the engine asks for it (contact/contact_law.hpp lists the members).
struct HertzMindlinContact {
    static constexpr const char* name = "hertz-mindlin";
    static constexpr ContactModel model = ContactModel::hertz_mindlin;
    /// no vector form yet: a square root and a power per pair (docs/adding-a-law.md)
    static constexpr bool kAvx512Kernel = false;
    static constexpr bool kConstantStiffness = false;
    static std::span<const ParameterSpec<DiskMaterial>> parameters() { return hertz_mindlin_parameters(); }

    /// The dashpots follow the present stiffness, so they are made per pair whatever the masses.
    struct Pass {
        HertzMindlinLaw law;
        double zeta_n = 0.0, zeta_s = 0.0;
    };
    static Pass pass(const DiskMaterial& m, std::optional<double> viscous_damping, std::optional<double> = {}) {
        return {hertz_mindlin_law(m), damping_ratio_of(viscous_damping, m.damping_ratio),
                damping_ratio_of(viscous_damping, m.shear_damping_ratio)};
    }
    /// Against a wall: a half-plane of the disks' material, with the walls' friction.
    static Pass wall_pass(const DiskMaterial& m, std::optional<double> viscous_damping) {
        Pass p = pass(m, viscous_damping);
        p.law.friction = m.wall_mu();
        return p;
    }

    static bool reads_masses(const Pass& p) { return p.zeta_n > 0.0 || p.zeta_s > 0.0; }

    template <bool kEnergy>
    static ContactForce evaluate(const Pass& p, const ContactPoint& c, double& shear_history, double& dissipated,
                                 double& friction) {
        return evaluate_hertz_mindlin<kEnergy>(p.law, c.overlap, c.R, c.im_sum, c.vn, c.vt, p.zeta_n, p.zeta_s, c.dt,
                                               shear_history, dissipated, friction);
    }

    static double normal_stiffness(const Pass& p, double R, double overlap) {
        return hertz_normal_stiffness(p.law, R, overlap);
    }

    /// The stiffnesses grow as sqrt(R* overlap): bounded at the overlap kHertzOverlapBound R*,
    /// with R* at most the disk's radius (its contact with a wall).
    static ContactSprings bounding_springs(const DiskMaterial& m, double radius) {
        const HertzMindlinLaw law = hertz_mindlin_law(m);
        const double root = radius * std::sqrt(kHertzOverlapBound);
        return {std::max(2.0 * law.E_star, 8.0 * law.G_star) * root, 8.0 * law.G_star * root * radius * radius};
    }

    /// The integral of (4/3) E* sqrt(R*) overlap^(3/2), and the shear spring at the present
    /// tangential stiffness 8 G* sqrt(R* overlap).
    static ContactEnergy elastic_energy(const Pass& p, double R, double overlap, double shear_force) {
        const double root = std::sqrt(R * overlap);
        return {(8.0 / 15.0) * p.law.E_star * root * overlap * overlap,
                0.5 * shear_force * shear_force / (8.0 * p.law.G_star * root)};
    }
};

}  // namespace dembond
