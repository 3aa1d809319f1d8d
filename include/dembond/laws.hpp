// The registry of contact laws, and the [material] parameters of the disks, the laws and their
// terms in the order a scenario's keys are read (the bond laws' registry is BondLaw,
// include/dembond/materials.hpp). Each law declares its parameters once, in its own file
// (src/contact/): docs/adding-a-law.md.
#pragma once

#include <span>
#include <vector>

#include "dembond/materials.hpp"
#include "dembond/parameters.hpp"

namespace dembond {

/// One contact law: its name (material.contact_model), the ContactModel the engine's
/// dispatches test, and its own parameters.
struct ContactLawSpec {
    const char* name;
    ContactModel model;
    std::span<const ParameterSpec<DiskMaterial>> parameters;
};

/// The contact laws, the default first (src/contact/contact_laws.cpp).
std::span<const ContactLawSpec> contact_laws();
const ContactLawSpec& contact_law(ContactModel model);

/// A table of [material] parameters, and what owns it ("the disks", a law's name, "every
/// contact law", a term's name).
struct MaterialParameters {
    const char* owner;
    std::span<const ParameterSpec<DiskMaterial>> parameters;
};

/// Every [material] parameter table in the order the keys are read: the disks', then each
/// contact law's in the registry's order, then those every law shares, then the rolling
/// resistance's. contact_model is read after the first (the disks').
std::vector<MaterialParameters> material_parameters();

}  // namespace dembond
