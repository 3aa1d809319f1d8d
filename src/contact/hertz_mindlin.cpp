// The Hertz-Mindlin contact law's parameters, declared once (include/dembond/parameters.hpp).
#include "contact/hertz_mindlin.hpp"

namespace dembond {

namespace {
constexpr ParameterSpec<DiskMaterial> kHertzMindlinParameters[] = {
    {.key = "E", .unit = "Pa", .range = ParameterRange::positive(),
     .doc = "Young's modulus of the disks and walls", .number = &DiskMaterial::E},
    {.key = "nu", .unit = "", .range = ParameterRange::half_open(0.0, 0.5),
     .doc = "Poisson ratio of the disks and walls (shear modulus E/(2(1+nu)))", .number = &DiskMaterial::nu},
};
}  // namespace

std::span<const ParameterSpec<DiskMaterial>> hertz_mindlin_parameters() { return kHertzMindlinParameters; }

}  // namespace dembond
