// The Trent bond's parameters, declared once (include/dembond/parameters.hpp): the [bonding]
// keys of bonding.model = "trent" (docs/scenario.md), its record in checkpoint.bin and its
// keys in summary.json.
#include "dembond/materials.hpp"

namespace dembond {

namespace {
constexpr const char* kDamageLaws[] = {"linear", "exact"};        // DamageLaw's order
constexpr const char* kStressMeasures[] = {"nominal", "ligament"};  // BondStressMeasure's order

constexpr ParameterSpec<TrentCement> kTrentParameters[] = {
    {.key = "E", .unit = "Pa", .range = ParameterRange::positive(), .doc = "cement (constrained) modulus",
     .number = &TrentCement::E, .in_summary = true},
    {.key = "nu", .unit = "", .range = ParameterRange::half_open(0.0, 0.5), .doc = "cement Poisson ratio",
     .number = &TrentCement::nu, .in_summary = true},
    {.key = "T", .unit = "J/m^2", .range = ParameterRange::positive(), .doc = "surface energy in eq. 5",
     .number = &TrentCement::T, .in_summary = true, .settable = true},
    {.key = "crack_speed", .unit = "m/s", .range = ParameterRange::positive(), .doc = "crack tip speed d",
     .number = &TrentCement::crack_speed, .in_summary = true, .settable = true},
    {.key = "damage_law", .unit = "", .range = {}, .doc = "`linear` (eq. 2) or `exact` (ratio of eq. 1)",
     .choice = {kDamageLaws, [](const TrentCement& c) { return static_cast<int>(c.damage_law); },
                [](TrentCement& c, int v) { c.damage_law = static_cast<DamageLaw>(v); }},
     .in_summary = true},
    {.key = "stress_measure", .unit = "", .range = {},
     .doc = "`nominal` (force over 2 alpha R) or `ligament` (over 2 (alpha - beta) R)",
     .choice = {kStressMeasures, [](const TrentCement& c) { return static_cast<int>(c.stress_measure); },
                [](TrentCement& c, int v) { c.stress_measure = static_cast<BondStressMeasure>(v); }},
     .in_summary = true},
    {.key = "residual_ligament", .unit = "(fraction of alpha)", .range = ParameterRange::half_open(0.0, 0.5),
     .doc = "the bond breaks when its crack tip reaches alpha (1 - this) (docs/bond-model.md)",
     .number = &TrentCement::residual_ligament},
    {.key = "crack_friction", .unit = "(Coulomb coefficient)", .range = ParameterRange::non_negative(),
     .doc = "μ_c: friction of the crack's closed faces; under a compression σc the shear stress that drives the "
            "crack is the shear stress's size less μ_c σc, not below 0 (McClintock–Walsh; 0: eq. 5 as printed; "
            "[bond-model.md](bond-model.md) §3)",
     .number = &TrentCement::crack_friction},
};
}  // namespace

std::span<const ParameterSpec<TrentCement>> TrentCement::parameters() { return kTrentParameters; }

}  // namespace dembond
