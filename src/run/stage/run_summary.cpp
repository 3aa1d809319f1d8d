// summary.json's "parameters" (docs/output-format.md).
#include "run/stage/run_summary.hpp"

#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "dembond/laws.hpp"

namespace dembond::run_detail {

namespace {

/// The parameters of `specs` that summary.json lists (ParameterSpec::in_summary), into `out`.
template <class Owner>
void summary_parameters(nlohmann::json& out, std::span<const ParameterSpec<Owner>> specs, const Owner& owner) {
    for (const ParameterSpec<Owner>& p : specs) {
        if (!p.in_summary) continue;
        if (p.number) out[p.key] = owner.*p.number;
        else if (p.flag) out[p.key] = owner.*p.flag;
        else out[p.key] = p.choice.names[p.choice.get(owner)];
    }
}

}  // namespace

nlohmann::json scenario_parameters(const Scenario& s) {
    nlohmann::json p;
    p["seed"] = s.seed;
    p["disks_requested"] = s.packing.count;
    p["solid_fraction"] = s.packing.solid_fraction;
    p["material"] = nlohmann::json::object();
    for (const MaterialParameters& table : material_parameters()) summary_parameters(p["material"], table.parameters, s.material);
    if (s.bonding.enabled) {
        const BondMaterial& m = s.bonding.material;
        p["bonding"] = {{"model", bond_model_name(m)},
                        {"gap_ratio", s.bonding.gap_ratio},
                        {"alpha", {s.bonding.alpha.min, s.bonding.alpha.max}},
                        {"initial_crack", {s.bonding.initial_crack.min, s.bonding.initial_crack.max}}};
        // every law's summary keys whichever the law (a linear bond lists the Trent defaults), as always
        for_each_bond_law([&]<class Law>(std::type_identity<Law>) {
            summary_parameters(p["bonding"], Law::parameters(), law_or_defaults<Law>(m));
        });
        summary_parameters(p["bonding"], BondMaterial::parameters(), m);
        if (!s.bonding.unbreakable_groups.empty()) p["bonding"]["unbreakable_groups"] = s.bonding.unbreakable_groups;
    }
    {  // how the disks were made; a packing file's leading '#' lines say where it came from
        const PackingSpec& k = s.packing;
        const char* generators[] = {"random", "hex", "file", "deposition"};
        nlohmann::json pk = {{"generator", generators[static_cast<int>(k.kind)]}};
        if (k.kind == PackingSpec::Kind::file) {
            pk["file"] = k.file.string();
            std::vector<std::string> notes;
            std::ifstream in(k.file);
            for (std::string line; std::getline(in, line) && !line.empty() && line[0] == '#';) notes.push_back(line.substr(1));
            pk["notes"] = notes;
        } else if (k.kind == PackingSpec::Kind::deposition) {
            pk.update({{"count", k.count}, {"width", k.width}, {"gravity", k.gravity}, {"batch", k.batch},
                       {"settle_damping", k.settle_damping}});
        }
        p["packing"] = pk;
    }
    p["overrides"] = s.overrides;
    return p;
}

}  // namespace dembond::run_detail
