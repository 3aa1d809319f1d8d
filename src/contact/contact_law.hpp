// What the engine asks of a contact law (docs/adding-a-law.md). A law is a type (LinearContact,
// HertzMindlinContact, ...) with static members only, listed once in ContactLaws
// (contact/contact_laws.hpp); the engine picks it with visit_contact_law outside its loops, so
// that each loop is compiled for one law and calls it directly (docs/design.md: no virtual call
// in a loop). A law type holds:
//
//   name, model, parameters()      the scenario's name, its ContactModel, its [material] keys
//   kAvx512Kernel                  whether the fast path's AVX-512 contact kernel runs it (the
//                                  kernel takes a LinearContact::Pass: the linear law's)
//   kConstantStiffness             whether normal_stiffness reads neither R nor the overlap
//   Pass                           the law's constants for one force pass (from the material
//   pass(m, viscous_damping)       and a stage's override of the damping ratios; the fast path
//   pass(m, viscous_damping, im)   gives the one 1/m1 + 1/m2 of equal masses, none where they
//                                  differ)
//   wall_pass(m, viscous_damping)  the same for a disk against a wall (a wall is the second body)
//   evaluate<kEnergy>(pass, point, shear_history, dissipated, friction)
//                                  one touching contact's forces; with kEnergy its dissipation
//                                  added to the running sums (dashpots, then friction)
//   reads_masses(pass)             whether evaluate reads point.im_sum (the fast path loads
//                                  the masses, another array per pair, only then)
//   normal_stiffness(pass, R, overlap)   dF/d(overlap): the servo plant's K, a wall's stiffness
//   bounding_springs(m, radius)    the springs that bound the stable time step of a disk
//   elastic_energy(pass, R, overlap, shear_force)   the energy its springs hold (contact_energy)
//
// Terms that ride on a law (rolling resistance, the broken cement face) are not part of it: the
// loops add them after the law, in every law's loop alike.
#pragma once

#include <cstddef>
#include <optional>
#include <tuple>
#include <type_traits>

#include "dembond/materials.hpp"

namespace dembond {

/// The forces of a contact law, per lane (L = double for one contact: ContactForce).
template <class L>
struct ContactForceOf {
    L normal = L(0.0);  ///< repulsive normal force on the second body along n, N/m
    L shear = L(0.0);   ///< shear force on the second body along t = perp(n), N/m
};
using ContactForce = ContactForceOf<double>;

/// The energy a contact dissipates in one step, in the order the sums take its terms: the
/// normal dashpot's, then the Coulomb slip's (friction) or the shear dashpot's; each term is
/// +0 where it does not act, which leaves a sum as it is (the sums are never -0).
template <class L>
struct ContactDissipationOf {
    L normal_dashpot = L(0.0), friction = L(0.0), shear_dashpot = L(0.0);
};

/// What a law reads of one touching contact; the loops compute it.
struct ContactPoint {
    double overlap = 0.0;  ///< > 0, m
    double R = 0.0;        ///< effective radius r1 r2 / (r1 + r2) (against a wall: the disk's radius), m
    double im_sum = 0.0;   ///< 1/m1 + 1/m2 (against a wall: 1/m), m/kg per m of thickness
    double vn = 0.0;       ///< normal relative velocity, > 0 separating, m/s
    double vt = 0.0;       ///< slip velocity of the second body's surface relative to the first's, m/s
    double dt = 0.0;       ///< s (0: the springs only, at the present shear history)
};

/// R* = R1 R2 / (R1 + R2) of two disks (against a wall: the disk's radius).
inline double effective_radius(double r1, double r2) { return r1 * r2 / (r1 + r2); }

/// The springs that bound a disk's stable time step (Simulation::stable_time_step): the largest
/// translational one, N/m^2, and the rotational one, N m/rad per m.
struct ContactSprings {
    double translation = 0.0, rotation = 0.0;
};

/// The elastic energy of one contact's springs, in the order contact_energy adds them, J/m.
struct ContactEnergy {
    double normal = 0.0, shear = 0.0;
};

/// The damping ratios of a pass: a stage's override (Controls::viscous_damping), else the
/// material's.
inline double damping_ratio_of(std::optional<double> viscous_damping, double material_ratio) {
    return viscous_damping.value_or(material_ratio);
}

/// A compile-time list of contact law types (ContactLaws, contact/contact_laws.hpp).
template <class... Laws>
struct ContactLawList {
    /// Each law's Pass, side by side: the fast path's setup holds the pass's law's one.
    using Passes = std::tuple<typename Laws::Pass...>;
    static constexpr std::size_t size = sizeof...(Laws);

    /// The position of Law in the list.
    template <class Law>
    static constexpr std::size_t index() {
        constexpr bool found[] = {std::is_same_v<Law, Laws>...};
        for (std::size_t k = 0; k < sizeof...(Laws); ++k)
            if (found[k]) return k;
        return sizeof...(Laws);
    }

    /// f.template operator()<Law>() for the law whose model it is (the last law for a model
    /// no law has: the registry gives every ContactModel a law, contact_laws.cpp checks it).
    template <class F>
    static decltype(auto) visit(ContactModel model, F&& f) {
        return visit_from<Laws...>(model, f);
    }

    /// f.template operator()<Law>() for every law, in the list's order.
    template <class F>
    static void for_each(F&& f) {
        (f.template operator()<Laws>(), ...);
    }

private:
    template <class Law, class... Rest, class F>
    static decltype(auto) visit_from(ContactModel model, F& f) {
        if constexpr (sizeof...(Rest) == 0) {
            return f.template operator()<Law>();
        } else {
            if (model == Law::model) return f.template operator()<Law>();
            return visit_from<Rest...>(model, f);
        }
    }
};

}  // namespace dembond
