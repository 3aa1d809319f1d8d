// The linear bond's parameters, declared once (include/dembond/parameters.hpp): the [bonding]
// keys of bonding.model = "linear" (docs/scenario.md), its record in checkpoint.bin.
#include "dembond/materials.hpp"

namespace dembond {

namespace {
constexpr ParameterSpec<LinearBondSprings> kLinearBondParameters[] = {
    {.key = "kn", .unit = "N/m^2", .range = ParameterRange::positive(), .doc = "normal spring",
     .number = &LinearBondSprings::kn},
    {.key = "ks", .unit = "N/m^2", .range = ParameterRange::non_negative(), .doc = "shear spring",
     .number = &LinearBondSprings::ks, .fallback = [](const LinearBondSprings& l) { return l.kn * 0.5; },
     .default_doc = "kn/2"},
    {.key = "kr", .unit = "N/rad", .range = ParameterRange::non_negative(), .doc = "bending spring",
     .number = &LinearBondSprings::kr},
    {.key = "tensile_strength", .unit = "N/m", .range = ParameterRange::positive(),
     .doc = "the bond breaks above this normal force", .number = &LinearBondSprings::tensile_strength,
     .settable = true},
};
}  // namespace

std::span<const ParameterSpec<LinearBondSprings>> LinearBondSprings::parameters() { return kLinearBondParameters; }

}  // namespace dembond
