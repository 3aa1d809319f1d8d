// The rolling resistance's parameters, declared once (include/dembond/parameters.hpp).
#include "contact/rolling_resistance.hpp"

namespace dembond {

namespace {
constexpr ParameterSpec<DiskMaterial> kRollingResistanceParameters[] = {
    {.key = "rolling_friction", .unit = "(mu_r, dimensionless)", .range = ParameterRange::non_negative(),
     .doc = "μr: the rolling moment of a disk-disk contact is held to μr·max(Fn, 0)·R_eff (0: off, the disks roll "
            "freely; linear contact law only; [rolling-resistance.md](rolling-resistance.md))",
     .number = &DiskMaterial::rolling_friction},
    {.key = "rolling_stiffness_factor", .unit = "(k_r / (ks R_eff^2))", .range = ParameterRange::positive(),
     .doc = "the rolling stiffness k_r = factor·ks·R_eff² in units of PFC's ks·R̄² (read whatever rolling_friction "
            "is; acts only where it is > 0)",
     .number = &DiskMaterial::rolling_stiffness_factor},
};
}  // namespace

std::span<const ParameterSpec<DiskMaterial>> rolling_resistance_parameters() { return kRollingResistanceParameters; }

}  // namespace dembond
