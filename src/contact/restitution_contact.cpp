// The restitution contact law's parameter, declared once (include/dembond/parameters.hpp); its
// springs are the linear law's kn, ks, wall_kn (linear_contact.cpp).
#include "contact/restitution_contact.hpp"

namespace dembond {

namespace {
constexpr ParameterSpec<DiskMaterial> kRestitutionContactParameters[] = {
    {.key = "restitution", .unit = "", .range = {0.0, 1.0, true, false},
     .doc = "coefficient of restitution e of a head-on collision: the normal dashpot's ratio -ln e / sqrt(pi^2 + "
            "ln^2 e) in place of damping_ratio (1: elastic)",
     .number = &DiskMaterial::restitution, .settable = true},
};
}  // namespace

std::span<const ParameterSpec<DiskMaterial>> restitution_contact_parameters() { return kRestitutionContactParameters; }

}  // namespace dembond
