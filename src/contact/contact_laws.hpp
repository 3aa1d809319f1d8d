// The contact laws, listed once: the engine's one dispatch on the law (visit_contact_law) and
// the registry of their names and parameters (contact_laws.cpp, include/dembond/laws.hpp) both
// read this list. A new law is its own header and parameter table in src/contact/ and one entry
// here (docs/adding-a-law.md).
#pragma once

#include <optional>

#include "contact/contact_law.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/linear_contact.hpp"
#include "contact/restitution_contact.hpp"

namespace dembond {

/// Every contact law, the default first.
using ContactLaws = ContactLawList<LinearContact, HertzMindlinContact, RestitutionContact>;

/// f.template operator()<Law>() for the law of `model` (the law types: contact/contact_law.hpp).
/// Called outside a loop, so that the loop inside f is compiled for the one law.
template <class F>
decltype(auto) visit_contact_law(ContactModel model, F&& f) {
    return ContactLaws::visit(model, f);
}

/// The disk-disk contacts' normal stiffness where the material's law has one that does not
/// depend on the overlap (its servo-plant terms are k l^2 = k d^2, which the force pass and the
/// plant's 8-lane loop compute: kernels::linear_contact_term), else none.
inline std::optional<double> constant_normal_stiffness(const DiskMaterial& m) {
    return visit_contact_law(m.contact_model, [&]<class Law>() -> std::optional<double> {
        if constexpr (Law::kConstantStiffness) return Law::normal_stiffness(Law::pass(m, {}), 0.0, 0.0);
        return std::nullopt;
    });
}

}  // namespace dembond
