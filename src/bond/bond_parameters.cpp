// The fields every bond law shares, declared once (include/dembond/parameters.hpp): the
// [bonding] keys after the laws' own (docs/scenario.md), the end of checkpoint.bin's bond
// material record.
#include "dembond/materials.hpp"

namespace dembond {

namespace {
constexpr ParameterSpec<BondMaterial> kBondParameters[] = {
    {.key = "breakable", .unit = "", .range = {}, .doc = "false: cracks never grow", .flag = &BondMaterial::breakable,
     .in_summary = true},
    {.key = "damping_ratio", .unit = "(fraction of critical)", .range = ParameterRange::half_open(0.0, 1.0),
     .doc = "viscous damping of the bond springs", .number = &BondMaterial::damping_ratio, .settable = true},
    {.key = "face_friction", .unit = "(Coulomb coefficient)", .range = ParameterRange::non_negative(),
     .doc = "μ_f: Coulomb friction of the cement face a bond leaves when it breaks with its crack closed; the face "
            "carries compression (the bond's kn0), friction and a moment up to Fn·αR while it stays closed (0: off, a "
            "broken bond leaves nothing; [cement-face.md](cement-face.md))",
     .number = &BondMaterial::face_friction},
};
}  // namespace

std::span<const ParameterSpec<BondMaterial>> BondMaterial::parameters() { return kBondParameters; }

}  // namespace dembond
