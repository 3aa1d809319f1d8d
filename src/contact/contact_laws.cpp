// The registry of contact laws (include/dembond/laws.hpp), made from the list of law types
// (ContactLaws, contact/contact_laws.hpp). A law's parameters are its own file's
// (linear_contact.cpp, hertz_mindlin.cpp); the disks' and the shared contact parameters are
// declared here.
#include <array>
#include <stdexcept>

#include "contact/contact_laws.hpp"
#include "contact/rolling_resistance.hpp"
#include "dembond/laws.hpp"

namespace dembond {

namespace {
constexpr ParameterSpec<DiskMaterial> kDiskParameters[] = {
    {.key = "density", .unit = "kg/m^3", .range = ParameterRange::positive(), .doc = "density of the disks",
     .number = &DiskMaterial::density, .in_summary = true},
};

// read after the laws' own, in this order since the first scenarios
constexpr ParameterSpec<DiskMaterial> kSharedContactParameters[] = {
    {.key = "friction", .unit = "", .range = ParameterRange::non_negative(), .doc = "Coulomb coefficient",
     .number = &DiskMaterial::friction, .in_summary = true, .settable = true},
    {.key = "damping_ratio", .unit = "(fraction of critical)", .range = ParameterRange::half_open(0.0, 1.0),
     .doc = "normal dashpot as a fraction of critical for the pair (hertz-mindlin: of the present tangent stiffness)",
     .number = &DiskMaterial::damping_ratio, .in_summary = true, .settable = true},
    {.key = "shear_damping_ratio", .unit = "(fraction of critical)", .range = ParameterRange::half_open(0.0, 1.0),
     .doc = "shear dashpot as a fraction of critical", .number = &DiskMaterial::shear_damping_ratio},
    {.key = "wall_friction", .unit = "-", .range = ParameterRange::non_negative(),
     .doc = "Coulomb coefficient of disk-wall contacts (0: frictionless, lubricated platens)",
     .number = &DiskMaterial::wall_friction, .default_doc = "friction"},
};

// one entry per law type, in the list's order
std::array<ContactLawSpec, ContactLaws::size> make_contact_laws() {
    std::array<ContactLawSpec, ContactLaws::size> laws{};
    std::size_t k = 0;
    ContactLaws::for_each([&]<class Law>() { laws[k++] = {Law::name, Law::model, Law::parameters()}; });
    return laws;
}

const std::array<ContactLawSpec, ContactLaws::size>& registry() {
    static const std::array<ContactLawSpec, ContactLaws::size> laws = make_contact_laws();
    return laws;
}
}  // namespace

std::span<const ContactLawSpec> contact_laws() { return registry(); }

const ContactLawSpec& contact_law(ContactModel model) {
    for (const ContactLawSpec& law : registry())
        if (law.model == model) return law;
    throw std::logic_error("a contact model without a registered law");
}

std::vector<MaterialParameters> material_parameters() {
    std::vector<MaterialParameters> tables{{"the disks", kDiskParameters}};
    for (const ContactLawSpec& law : registry()) tables.push_back({law.name, law.parameters});
    tables.push_back({"every contact law", kSharedContactParameters});
    tables.push_back({"rolling resistance", rolling_resistance_parameters()});
    return tables;
}

}  // namespace dembond
