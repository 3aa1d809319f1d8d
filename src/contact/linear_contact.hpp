// The linear contact law (docs/model.md §4; Cundall & Strack 1979): a normal spring and
// dashpot, and a shear spring carried incrementally with Coulomb friction. A pure function
// of the contact's geometry and rates plus its shear history; the loops in
// src/engine/reference_path.cpp and src/engine/fast/ own the iteration and the kinematics.
#pragma once

#include <algorithm>
#include <optional>
#include <span>

#include "contact/contact_law.hpp"
#include "core/lanes.hpp"
#include "dembond/materials.hpp"

namespace dembond {

/// The law's parameters, declared once (src/contact/linear_contact.cpp): kn, ks, wall_kn.
std::span<const ParameterSpec<DiskMaterial>> linear_contact_parameters();

struct LinearContactLaw {
    double kn = 0.0;        ///< N/m^2
    double ks = 0.0;        ///< N/m^2
    double friction = 0.0;  ///< Coulomb mu
};

/// One evaluation of the linear contact law for any lane type (src/core/lanes.hpp): the one
/// definition that the reference loops, the walls, the fast path's scalar loop (L = double,
/// through evaluate_linear_contact) and its AVX-512 kernel (L = Lanes8) call.
///  overlap   > 0 (m); vn: normal relative velocity (> 0 separating); vt: tangential slip
///  velocity of the second body's surface relative to the first's at the contact (m/s);
///  cn, cs: viscous coefficients (kg/(m s)); shear_history: the elastic shear force on
///  the second body, updated here (carried in the rotating contact frame: in 2D a scalar
///  along t turns with the normal by construction).
/// With kEnergy it also fills `energy` with the step's dissipation: the normal dashpot's
/// cn vn^2 dt, then the Coulomb force times the plastic slip if the contact slid, else the
/// shear dashpot's cs vt^2 dt.
template <bool kEnergy, class L>
inline ContactForceOf<L> linear_contact_law(const LinearContactLaw& law, L overlap, L vn, L vt, L cn, L cs, L dt,
                                            L& shear_history, ContactDissipationOf<L>& energy) {
    const L ks = law.ks;
    ContactForceOf<L> f;
    f.normal = L(law.kn) * overlap - cn * vn;
    const L limit = L(law.friction) * lanes::max(f.normal, L(0.0));
    const L trial = shear_history - ks * vt * dt;  // incremental shear spring
    // sliding: the spring is reset to the Coulomb limit; no dashpot while sliding
    const auto sliding = lanes::abs(trial) > limit;
    shear_history = lanes::select(sliding, lanes::copysign(limit, trial), trial);
    f.shear = lanes::select(sliding, shear_history, trial - cs * vt);
    if constexpr (kEnergy) {
        energy.normal_dashpot = cn * vn * vn * dt;
        const L held = lanes::abs(shear_history);
        const auto slipped = lanes::abs(trial) > held;
        energy.friction = lanes::select(slipped, held * (lanes::abs(trial) - held) / ks, L(0.0));
        energy.shear_dashpot = lanes::select(slipped, L(0.0), cs * vt * vt * dt);
    }
    return f;
}

/// linear_contact_law for one contact, adding its dissipation (with kEnergy) to the running
/// sums in the order of ContactDissipationOf.
template <bool kEnergy>
inline ContactForce evaluate_linear_contact(const LinearContactLaw& law, double overlap, double vn, double vt,
                                            double cn, double cs, double dt, double& shear_history,
                                            double& dissipated, double& friction) {
    ContactDissipationOf<double> energy;
    const ContactForce f = linear_contact_law<kEnergy>(law, overlap, vn, vt, cn, cs, dt, shear_history, energy);
    if constexpr (kEnergy) {
        dissipated += energy.normal_dashpot;
        friction += energy.friction;
        dissipated += energy.shear_dashpot;
    }
    return f;
}

/// The same without the energy sums.
inline ContactForce evaluate_linear_contact(const LinearContactLaw& law, double overlap, double vn, double vt,
                                            double cn, double cs, double dt, double& shear_history) {
    double unused_dissipated = 0.0, unused_friction = 0.0;
    return evaluate_linear_contact<false>(law, overlap, vn, vt, cn, cs, dt, shear_history, unused_dissipated,
                                          unused_friction);
}

/// The viscous coefficient c = 2 ratio sqrt(m k) that gives the damping ratio `ratio` (> 0) to
/// an oscillator of stiffness k and mass m, per lane.
template <class L>
inline L dashpot_coefficient(L ratio, L mass, L stiffness) {
    return L(2.0) * ratio * lanes::sqrt(mass * stiffness);
}

/// dashpot_coefficient, 0 for a ratio that is not positive (no dashpot).
template <class L>
inline L viscous_coefficient(double ratio, L mass, L stiffness) {
    return ratio > 0.0 ? dashpot_coefficient(L(ratio), mass, stiffness) : L(0.0);
}

/// The effective mass m1 m2 / (m1 + m2) of two bodies from their inverse masses, per lane.
template <class L>
inline L effective_mass(L inv_mass1, L inv_mass2) {
    return L(1.0) / (inv_mass1 + inv_mass2);
}

/// The linear law as the engine asks for it (contact/contact_law.hpp lists the members).
struct LinearContact {
    static constexpr const char* name = "linear";
    static constexpr ContactModel model = ContactModel::linear;
    /// touching_law_avx512 (engine/kernels_avx512.hpp) is this law's, 8 pairs at a time
    static constexpr bool kAvx512Kernel = true;
    static constexpr bool kConstantStiffness = true;
    static std::span<const ParameterSpec<DiskMaterial>> parameters() { return linear_contact_parameters(); }

    /// The law and its dashpots for one pass. The dashpots c = 2 zeta sqrt(m* k) depend on the
    /// pair's masses only, so where every disk has the same mass they are made once (fixed).
    struct Pass {
        LinearContactLaw law;
        double zeta_n = 0.0, zeta_s = 0.0;
        bool damped = false;        ///< a ratio > 0
        bool fixed = false;         ///< damped, and cn, cs are every pair's dashpots
        double cn = 0.0, cs = 0.0;  ///< kg/(m s), where fixed
    };

    /// The dashpots of a pair whose inverse masses add up to im_sum, per lane.
    template <class L>
    static void dashpots(const Pass& p, L im_sum, L& cn, L& cs) {
        const L meff = L(1.0) / im_sum;
        cn = viscous_coefficient(p.zeta_n, meff, L(p.law.kn));
        cs = viscous_coefficient(p.zeta_s, meff, L(p.law.ks));
    }

    /// A pass of the law `law` with the damping ratios zeta_n, zeta_s; uniform_im_sum: the
    /// 1/m1 + 1/m2 of every pair, where the masses are all equal.
    static Pass pass_of(const LinearContactLaw& law, double zeta_n, double zeta_s,
                        std::optional<double> uniform_im_sum) {
        Pass p{law, zeta_n, zeta_s, zeta_n > 0.0 || zeta_s > 0.0};
        if (p.damped && uniform_im_sum) {
            p.fixed = true;
            dashpots(p, *uniform_im_sum, p.cn, p.cs);
        }
        return p;
    }
    /// The springs and friction of two disks, and of a disk against a wall (wall_kn, else kn;
    /// the walls' friction).
    static LinearContactLaw disk_law(const DiskMaterial& m) { return {m.kn, m.ks, m.friction}; }
    static LinearContactLaw wall_law(const DiskMaterial& m) {
        return {m.wall_kn > 0.0 ? m.wall_kn : m.kn, m.ks, m.wall_mu()};
    }
    static Pass pass(const DiskMaterial& m, std::optional<double> viscous_damping,
                     std::optional<double> uniform_im_sum = {}) {
        return pass_of(disk_law(m), damping_ratio_of(viscous_damping, m.damping_ratio),
                       damping_ratio_of(viscous_damping, m.shear_damping_ratio), uniform_im_sum);
    }
    static Pass wall_pass(const DiskMaterial& m, std::optional<double> viscous_damping) {
        return pass_of(wall_law(m), damping_ratio_of(viscous_damping, m.damping_ratio),
                       damping_ratio_of(viscous_damping, m.shear_damping_ratio), {});
    }

    static bool reads_masses(const Pass& p) { return p.damped && !p.fixed; }

    template <bool kEnergy>
    static ContactForce evaluate(const Pass& p, const ContactPoint& c, double& shear_history, double& dissipated,
                                 double& friction) {
        double cn = p.cn, cs = p.cs;
        if (p.damped && !p.fixed) dashpots(p, c.im_sum, cn, cs);
        return evaluate_linear_contact<kEnergy>(p.law, c.overlap, c.vn, c.vt, cn, cs, c.dt, shear_history,
                                                dissipated, friction);
    }

    static double normal_stiffness(const Pass& p, double, double) { return p.law.kn; }

    /// kn or wall_kn, and the shear spring ks r^2 about the centre
    static ContactSprings bounding_springs(const DiskMaterial& m, double radius) {
        return {std::max(m.kn, m.wall_kn), m.ks * radius * radius};
    }

    static ContactEnergy elastic_energy(const Pass& p, double, double overlap, double shear_force) {
        return {0.5 * p.law.kn * overlap * overlap,
                p.law.ks > 0.0 ? 0.5 * shear_force * shear_force / p.law.ks : 0.0};
    }
};

}  // namespace dembond
