// The linear contact law's parameters, declared once (include/dembond/parameters.hpp).
#include "contact/linear_contact.hpp"

namespace dembond {

namespace {
constexpr ParameterSpec<DiskMaterial> kLinearContactParameters[] = {
    {.key = "kn", .unit = "N/m^2", .range = ParameterRange::positive(), .doc = "normal contact stiffness",
     .number = &DiskMaterial::kn, .in_summary = true, .settable = true},
    {.key = "ks", .unit = "N/m^2", .range = ParameterRange::non_negative(), .doc = "shear contact stiffness",
     .number = &DiskMaterial::ks, .fallback = [](const DiskMaterial& m) { return m.kn * 0.5; }, .default_doc = "kn/2",
     .in_summary = true, .settable = true},
    {.key = "wall_kn", .unit = "N/m^2", .range = ParameterRange::non_negative(),
     .doc = "normal stiffness of disk-wall contacts (0: the same as kn)", .number = &DiskMaterial::wall_kn,
     .default_doc = "kn", .settable = true},
};
}  // namespace

std::span<const ParameterSpec<DiskMaterial>> linear_contact_parameters() { return kLinearContactParameters; }

}  // namespace dembond
