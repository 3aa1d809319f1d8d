// Material and law parameters. Every field carries its unit; the scenario reader checks
// the ranges given here and reports them in these terms.
#pragma once

#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "dembond/parameters.hpp"

namespace dembond {

/// The contact law between disks, and between a disk and a wall (docs/model.md §4).
enum class ContactModel : std::uint8_t {
    linear,         ///< constant springs kn, ks (Cundall & Strack 1979)
    hertz_mindlin,  ///< Hertz normal force, Mindlin's tangential stiffness, from E and nu (docs/model.md §4b)
    linear_restitution,  ///< the linear springs, the normal dashpot from a restitution e (docs/model.md §4d)
};

/// Disks and the contact law between them (docs/model.md §2-§4). Plane strain, per unit
/// thickness: stiffness in N/m per m of thickness = N/m^2, density in kg/m^3.
struct DiskMaterial {
    double density = 2650.0;        ///< kg/m^3, > 0
    ContactModel contact_model = ContactModel::linear;
    // linear contact
    double kn = 1.0e9;              ///< contact normal stiffness, N/m^2, > 0
    double ks = 0.5e9;              ///< contact shear stiffness, N/m^2, >= 0
    double wall_kn = 0.0;           ///< disk-wall normal stiffness, N/m^2 (0: same as kn)
    // Hertz-Mindlin contact
    double E = 70.0e9;              ///< Young's modulus of the disks (and walls), Pa, > 0
    double nu = 0.25;               ///< Poisson ratio of the disks (and walls), in [0, 0.5)
    // restitution contact
    double restitution = 0.5;       ///< coefficient of restitution e of a head-on collision, in (0, 1]
    // both
    double friction = 0.5;          ///< Coulomb coefficient mu, >= 0
    /// mu of disk-wall contacts, >= 0 (negative: the same as `friction`); 0 gives the
    /// frictionless (lubricated) platens of an ideal compression test
    double wall_friction = -1.0;
    double wall_mu() const { return wall_friction >= 0.0 ? wall_friction : friction; }
    double damping_ratio = 0.0;     ///< viscous normal damping of a contact, fraction of critical, in [0, 1)
    double shear_damping_ratio = 0.0;  ///< viscous shear damping of a contact, fraction of critical, in [0, 1)
    // rolling resistance of disk-disk contacts (linear contact law only; docs/rolling-resistance.md)
    /// mu_r: the rolling moment is held to mu_r |F_n| R_eff, dimensionless, >= 0 (0: off, free rolling)
    double rolling_friction = 0.0;
    /// k_r = rolling_stiffness_factor ks R_eff^2 (PFC's k_s R_bar^2 at 1), dimensionless, > 0
    double rolling_stiffness_factor = 1.0;
};

/// How the bond stiffness falls with the crack half-length beta (docs/model.md §7).
enum class DamageLaw : std::uint8_t {
    linear,  ///< the paper's eq. 2: factor 1 - beta/alpha on kn, ks and kr
    exact,   ///< the exact fibre-integral ratio K(alpha, beta, delta)/K(alpha, 0, delta) from eq. 1
};

/// Which stress the Griffith criterion compares with the strength (docs/model.md §8).
enum class BondStressMeasure : std::uint8_t {
    nominal,   ///< force over the whole cemented width 2 alpha R (the engine's choice, the default)
    ligament,  ///< force over the intact ligament 2 (alpha - beta) R (an option; see docs/bond-model.md)
};

enum class BreakMode : std::uint8_t { tension, shear, mixed };
const char* to_string(BreakMode mode);

/// The Trent cement bond's parameters (docs/model.md §5-§9): fibre-integral stiffness
/// (eq. 1), Griffith fracture (eq. 5), finite crack speed (eqs. 2-4). The functions of
/// dembond::trent take these and nothing else.
struct TrentCement {
    static constexpr const char* name = "trent";  ///< bonding.model in a scenario and summary.json
    static constexpr std::uint8_t checkpoint_tag = 1;  ///< the model tag of checkpoint.bin's bond material record
    /// The parameters' declaration (src/bond/trent_parameters.cpp): the [bonding] keys of the law.
    static std::span<const ParameterSpec<TrentCement>> parameters();
    double E = 1.0e9;                ///< cement (constrained) modulus, Pa, > 0
    double nu = 0.25;                ///< cement Poisson ratio, in [0, 0.5)
    double T = 1.0;                  ///< surface energy, J/m^2, > 0
    double crack_speed = 100.0;      ///< crack tip speed d, m/s, > 0
    DamageLaw damage_law = DamageLaw::linear;
    BondStressMeasure stress_measure = BondStressMeasure::nominal;
    /// [choice] A crack whose tip reaches alpha (1 - residual_ligament) breaks the bond. With
    /// the nominal stress measure the last ligament only fails in the limit beta -> alpha, so
    /// breaking exactly at alpha would make the breaking opening depend on the time step
    /// (docs/bond-model.md); a small fixed residual makes it a property of the bond. In [0, 0.5).
    double residual_ligament = 0.01;
    /// mu_c: friction of a crack's closed faces. Under compression sigma_c = max(-sigma_n, 0) the
    /// shear that drives the crack is |sigma_s| - mu_c sigma_c, not below 0 (McClintock and
    /// Walsh's modified Griffith criterion; docs/bond-model.md §3). 0: eq. 5 as printed. >= 0.
    double crack_friction = 0.0;
};

/// A bond of constant springs kn, ks, kr with an optional tensile force cap (for testing the
/// plumbing and for the peer benchmarks).
struct LinearBondSprings {
    static constexpr const char* name = "linear";  ///< bonding.model in a scenario and summary.json
    static constexpr std::uint8_t checkpoint_tag = 0;  ///< the model tag of checkpoint.bin's bond material record
    /// The parameters' declaration (src/bond/linear_bond.cpp): the [bonding] keys of the law.
    static std::span<const ParameterSpec<LinearBondSprings>> parameters();
    double kn = 1.0e9;               ///< N/m^2
    double ks = 0.5e9;               ///< N/m^2
    double kr = 0.0;                 ///< bending stiffness, N m/rad per m = N/rad
    double tensile_strength = std::numeric_limits<double>::infinity();  ///< max tensile force, N/m
};

/// The bond laws, one alternative each: the registry of bond laws. Its order is the order of
/// the laws' keys in a scenario's [bonding], in checkpoint.bin's bond material record and in
/// docs/scenario.md; the first is the default law.
using BondLaw = std::variant<TrentCement, LinearBondSprings>;

/// Calls f(std::type_identity<Law>{}) for each law of BondLaw, in its order.
template <class F>
void for_each_bond_law(F&& f) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        (f(std::type_identity<std::variant_alternative_t<I, BondLaw>>{}), ...);
    }(std::make_index_sequence<std::variant_size_v<BondLaw>>{});
}

/// Parameters shared by a family of bonds: the fields every law reads, and exactly one law's
/// own parameters. Per-bond geometry (alpha, delta, initial crack) lives in the bond arrays of
/// the World. Code that depends on the law goes through visit_bond_law, the one place the
/// law is told apart.
struct BondMaterial {
    /// The declaration of the shared fields below (src/bond/bond_parameters.cpp), read after
    /// the laws' own keys.
    static std::span<const ParameterSpec<BondMaterial>> parameters();
    BondLaw law = TrentCement{};
    bool breakable = true;
    double damping_ratio = 0.0;      ///< viscous damping of the bond's normal and shear springs, fraction of critical
    /// Coulomb friction of the cement face a bond leaves when it breaks closed, >= 0 (0: no
    /// face, the bond is simply removed; docs/cement-face.md)
    double face_friction = 0.0;
};

/// Calls on_trent(const TrentCement&) or on_linear(const LinearBondSprings&), whichever law
/// the material holds (both return the same type); with a non-const material the law is
/// passed by non-const reference. A plain branch on the variant's alternative, so that the
/// bond loops inline both calls (docs/design.md: no virtual call in a loop).
template <class Material, class OnTrent, class OnLinear>
    requires std::same_as<std::remove_const_t<Material>, BondMaterial>
decltype(auto) visit_bond_law(Material& m, OnTrent&& on_trent, OnLinear&& on_linear) {
    if (auto* trent = std::get_if<TrentCement>(&m.law)) return on_trent(*trent);
    return on_linear(*std::get_if<LinearBondSprings>(&m.law));
}

/// The material's parameters of law `Law` if it holds that law, else that law's defaults: for
/// the records that list both laws' fields whichever the material holds (summary.json's
/// parameters.bonding, checkpoint.bin), so that their layout does not depend on the law, and
/// for the scenario reader, which reads and checks both laws' keys whichever the model.
template <class Law>
Law law_or_defaults(const BondMaterial& m) {
    if (const Law* held = std::get_if<Law>(&m.law)) return *held;
    return Law{};
}

/// bonding.model of the material's law: "trent" or "linear".
inline const char* bond_model_name(const BondMaterial& m) {
    return std::visit([]<class Law>(const Law&) { return Law::name; }, m.law);
}

}  // namespace dembond
