// The linear contact law with its normal dashpot given by a coefficient of restitution
// (docs/model.md §4d): the linear springs and friction of linear_contact.hpp, and a normal
// dashpot whose ratio to critical makes a head-on collision restitute the fraction e of the
// approach speed: the linear spring-dashpot of Schäfer, Dippel & Wolf (J. Phys. I France 6,
// 1996) given by what one measures of a collision, as LIGGGHTS's `gran model hooke` takes its
// coefficientRestitution.
#pragma once

#include <cmath>
#include <numbers>
#include <optional>
#include <span>

#include "contact/linear_contact.hpp"

namespace dembond {

/// The law's parameter, declared once (src/contact/restitution_contact.cpp): restitution.
std::span<const ParameterSpec<DiskMaterial>> restitution_contact_parameters();

/// The damping ratio zeta of a linear spring-dashpot whose collision restitutes e of the
/// approach speed, e in (0, 1]: the inverse of e = exp(-pi zeta / sqrt(1 - zeta^2)), the
/// speed after half a damped period (the contact ends where the overlap does: the dashpot is
/// not clipped), zeta = -ln e / sqrt(pi^2 + ln^2 e).
inline double restitution_damping_ratio(double e) {
    const double log_e = std::log(e);
    return -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
}

/// Everything but the normal dashpot's ratio is the linear law's (its Pass, evaluation,
/// stiffness, springs and energy, and so its AVX-512 kernel, which takes a LinearContact::Pass).
struct RestitutionContact : LinearContact {
    static constexpr const char* name = "linear-restitution";
    static constexpr ContactModel model = ContactModel::linear_restitution;
    static std::span<const ParameterSpec<DiskMaterial>> parameters() { return restitution_contact_parameters(); }

    /// The normal ratio from e (damping_ratio does not apply), the shear ratio the linear
    /// law's; a stage's viscous_damping overrides both, as for every law.
    static Pass pass(const DiskMaterial& m, std::optional<double> viscous_damping,
                     std::optional<double> uniform_im_sum = {}) {
        return pass_of(disk_law(m), damping_ratio_of(viscous_damping, restitution_damping_ratio(m.restitution)),
                       damping_ratio_of(viscous_damping, m.shear_damping_ratio), uniform_im_sum);
    }
    /// Against a wall: the wall's springs and friction (LinearContact::wall_law), the disk's
    /// mass in m*, and so the same e against a wall of infinite mass.
    static Pass wall_pass(const DiskMaterial& m, std::optional<double> viscous_damping) {
        return pass_of(wall_law(m), damping_ratio_of(viscous_damping, restitution_damping_ratio(m.restitution)),
                       damping_ratio_of(viscous_damping, m.shear_damping_ratio), {});
    }
};

}  // namespace dembond
