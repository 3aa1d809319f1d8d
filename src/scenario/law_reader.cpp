// The laws' keys of a scenario, read from the laws' declarations (docs/scenario.md's tables
// of them are `dembond laws`).
#include "scenario/law_reader.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "dembond/laws.hpp"

namespace dembond::scenario_detail {

namespace {

/// The reader's range of a declared parameter: its bounds, with its unit for the message.
Range range_of(const ParameterRange& r, const char* unit) { return {r.lo, r.hi, r.lo_open, r.hi_open, unit}; }

/// Reads `specs` from `t` into `owner`, in their order: a key the scenario leaves out keeps the
/// owner's value (or the parameter's fallback from the keys before it).
template <class Owner>
void read_parameters(TableReader& t, std::span<const ParameterSpec<Owner>> specs, Owner& owner) {
    for (const ParameterSpec<Owner>& p : specs) {
        if (p.number) {
            const double fallback = p.fallback ? p.fallback(owner) : owner.*p.number;
            owner.*p.number = t.number(p.key, fallback, range_of(p.range, p.unit));
        } else if (p.flag) {
            owner.*p.flag = t.boolean(p.key, owner.*p.flag);
        } else {
            const std::vector<std::string> names(p.choice.names.begin(), p.choice.names.end());
            const std::string name = t.string(p.key, names[p.choice.get(owner)], names);
            p.choice.set(owner, static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin()));
        }
    }
}

}  // namespace

void read_material(TableReader& t, DiskMaterial& m) {
    const std::vector<MaterialParameters> tables = material_parameters();
    read_parameters(t, tables.front().parameters, m);
    std::vector<std::string> models;
    for (const ContactLawSpec& law : contact_laws()) models.push_back(law.name);
    const std::string model = t.string("contact_model", contact_law(m.contact_model).name, models);
    for (const ContactLawSpec& law : contact_laws())
        if (model == law.name) m.contact_model = law.model;
    for (std::size_t k = 1; k < tables.size(); ++k) read_parameters(t, tables[k].parameters, m);
    if (m.rolling_friction > 0.0 && m.contact_model != ContactModel::linear)
        t.fail("rolling_friction", "rolling resistance is a term of the linear contact law only "
                                   "(docs/rolling-resistance.md): set contact_model = \"linear\" or rolling_friction = 0");
    t.finish();
}

void read_bonding(TableReader& t, BondingSpec& b, bool cement_later) {
    b.enabled = t.boolean("enabled", !cement_later);
    BondMaterial& m = b.material;
    std::vector<std::string> models;
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) { models.push_back(Law::name); });
    const std::string model = t.string("model", bond_model_name(m), models);
    b.gap_ratio = t.number("gap_ratio", b.gap_ratio, Range::non_negative("(fraction of R)"));
    b.min_delta = t.number("min_delta", b.min_delta, Range::positive("(fraction of R)"));
    b.alpha = t.distribution("alpha", b.alpha, {0.0, 1.0, true, false, "(fraction of R)"});
    b.initial_crack = t.distribution("initial_crack", b.initial_crack, Range::half_open(0.0, 1.0, "(fraction of alpha)"));
    b.unbreakable_groups = t.strings("unbreakable_groups");
    // Every law's keys are read (and checked) whichever the model, in the registry's order; the
    // material keeps the chosen law's. Then the keys every law shares.
    BondLaw chosen = m.law;
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) {
        Law law = law_or_defaults<Law>(m);
        read_parameters(t, Law::parameters(), law);
        if (model == Law::name) chosen = law;
    });
    m.law = chosen;
    read_parameters(t, BondMaterial::parameters(), m);
    t.finish();
}

}  // namespace dembond::scenario_detail
