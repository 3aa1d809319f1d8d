// A law's parameters declared once: each parameter's key, unit, range, default, one line of
// documentation and the member of the material struct that holds it. The scenario reader, the
// checkpoint's bond material record, summary.json's parameters, the sweep's scales, the Python
// binding and `dembond laws` (the tables of docs/scenario.md) read these tables instead of
// listing the fields again (docs/adding-a-law.md).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

namespace dembond {

/// The numbers a parameter may take: lo to hi, each end open or closed; an infinite end is no
/// bound. The scenario reader refuses inf and -inf whatever the range.
struct ParameterRange {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false, hi_open = false;

    static constexpr ParameterRange positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
    static constexpr ParameterRange non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
    static constexpr ParameterRange half_open(double lo, double hi) { return {lo, hi, false, true}; }
};

/// A parameter that names one of a few values (an enum): its names in the enum's order, and
/// the enum read and written as that order's index.
template <class Owner>
struct ParameterChoice {
    std::span<const char* const> names;
    int (*get)(const Owner&) = nullptr;
    void (*set)(Owner&, int) = nullptr;
};

/// One parameter of a law, held by a member of `Owner` (DiskMaterial, TrentCement,
/// LinearBondSprings, BondMaterial): exactly one of `number`, `flag`, `choice`.
template <class Owner>
struct ParameterSpec {
    const char* key;   ///< the scenario key, the summary's and the Python binding's name
    const char* unit;  ///< as the reader's messages write it after a number ("N/m^2", "(fraction of critical)", "")
    ParameterRange range;
    const char* doc;   ///< one line for docs/scenario.md
    double Owner::*number = nullptr;
    bool Owner::*flag = nullptr;
    ParameterChoice<Owner> choice{};
    /// The value a scenario that does not give the key gets, from the owner as the keys before
    /// it left it (ks: kn / 2); null: the owner's value as it is (its struct's default).
    double (*fallback)(const Owner&) = nullptr;
    /// The default as docs/scenario.md writes it where it is not the number itself ("kn/2").
    const char* default_doc = nullptr;
    bool in_summary = false;  ///< listed in summary.json's parameters (the keys it has always had)
    bool settable = false;    ///< the Python binding may change it mid-run (set_material, set_bond_material)
};

/// The parameter of `specs` whose key is `key`, or null.
template <class Owner>
const ParameterSpec<Owner>* find_parameter(std::span<const ParameterSpec<Owner>> specs, std::string_view key) {
    for (const ParameterSpec<Owner>& p : specs)
        if (key == p.key) return &p;
    return nullptr;
}

}  // namespace dembond
