// The tables of docs/scenario.md that list the laws' keys, made from the laws' declarations.
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "dembond/laws.hpp"
#include "dembond/scenario.hpp"

namespace dembond {

namespace {

/// A unit as the docs write it: "N/m^2" as "N/m²", none as "-".
std::string doc_unit(const char* unit) {
    std::string u = *unit ? unit : "-";
    for (const auto& [from, to] : {std::pair{"^2", "²"}, std::pair{"^3", "³"}})
        for (auto at = u.find(from); at != std::string::npos; at = u.find(from)) u.replace(at, 2, to);
    return u;
}

std::string doc_range(const ParameterRange& r) {
    const bool lo = std::isfinite(r.lo), hi = std::isfinite(r.hi);
    if (lo && hi) return fmt::format("{}{:g}, {:g}{}", r.lo_open ? "(" : "[", r.lo, r.hi, r.hi_open ? ")" : "]");
    if (lo) return fmt::format("{} {:g}", r.lo_open ? ">" : ">=", r.lo);
    if (hi) return fmt::format("{} {:g}", r.hi_open ? "<" : "<=", r.hi);
    return "any";
}

/// `"a"`, `"b"` or `"c"`.
std::string one_of(const std::vector<std::string>& names) {
    std::string out;
    for (std::size_t k = 0; k < names.size(); ++k)
        out += fmt::format("{}`\"{}\"`", k == 0 ? "" : k + 1 == names.size() ? " or " : ", ", names[k]);
    return out;
}

/// One row a parameter: key, default (of a default-made `Owner`), unit, range, owner, meaning.
template <class Owner>
void add_rows(std::string& out, const char* owner_name, std::span<const ParameterSpec<Owner>> specs) {
    const Owner defaults{};
    for (const ParameterSpec<Owner>& p : specs) {
        std::string fallback, range = "-";
        if (p.number) fallback = fmt::format("{:g}", defaults.*p.number), range = doc_range(p.range);
        else if (p.flag) fallback = defaults.*p.flag ? "true" : "false";
        else fallback = fmt::format("`\"{}\"`", p.choice.names[p.choice.get(defaults)]);
        if (p.choice.names.size() > 0) range = one_of({p.choice.names.begin(), p.choice.names.end()});
        out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", p.key, p.default_doc ? p.default_doc : fallback,
                           p.number ? doc_unit(p.unit) : "-", range, owner_name, p.doc);
    }
}

constexpr const char* kHeader = "| key | default | unit | range | of | meaning |\n|---|---|---|---|---|---|\n";

/// The row of the key that picks the law (contact_model, model) from the registry's names.
std::string law_row(const char* key, const std::vector<std::string>& laws, const char* meaning) {
    return fmt::format("| `{}` | `\"{}\"` | - | {} | - | {} |\n", key, laws.front(), one_of(laws), meaning);
}

}  // namespace

std::string material_parameter_table() {
    std::vector<std::string> laws;
    for (const ContactLawSpec& law : contact_laws()) laws.push_back(law.name);
    std::string out = kHeader + law_row("contact_model", laws, "the contact law (docs/model.md §4 and the sections after it, one a law); each law's keys are below");
    for (const MaterialParameters& table : material_parameters()) add_rows(out, table.owner, table.parameters);
    return out;
}

std::string bond_parameter_table() {
    std::vector<std::string> laws;
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) { laws.push_back(Law::name); });
    std::string out = kHeader + law_row("model", laws, "the bond law (docs/model.md §5-§9); each law's keys are below");
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) {
        add_rows(out, fmt::format("`{}`", Law::name).c_str(), Law::parameters());
    });
    add_rows(out, "every bond law", BondMaterial::parameters());
    return out;
}

}  // namespace dembond
