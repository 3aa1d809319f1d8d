// The laws' parameter declarations (include/dembond/parameters.hpp, laws.hpp): each parameter
// is one kind of value with one key per table of the scenario, and docs/scenario.md's tables of
// the laws' keys are the ones `dembond laws` makes from them.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "dembond/laws.hpp"
#include "dembond/scenario.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

/// Each parameter holds exactly one kind of value, and no key is declared twice in `keys`.
template <class Owner>
void expect_well_formed(std::span<const ParameterSpec<Owner>> specs, std::set<std::string>& keys, const char* table) {
    for (const ParameterSpec<Owner>& p : specs) {
        EXPECT_EQ((p.number != nullptr) + (p.flag != nullptr) + (p.choice.get != nullptr), 1) << table << "." << p.key;
        EXPECT_TRUE(keys.insert(p.key).second) << table << "." << p.key << " is declared twice";
        EXPECT_FALSE(std::string(p.doc).empty()) << table << "." << p.key;
    }
}

TEST(LawParameters, EveryParameterIsOneValueUnderAKeyOfItsOwn) {
    std::set<std::string> material{"contact_model"};
    for (const MaterialParameters& table : material_parameters()) expect_well_formed(table.parameters, material, "material");
    std::set<std::string> bonding{"enabled", "model", "gap_ratio", "min_delta", "alpha", "initial_crack", "unbreakable_groups"};
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) { expect_well_formed(Law::parameters(), bonding, "bonding"); });
    expect_well_formed(BondMaterial::parameters(), bonding, "bonding");
}

TEST(LawParameters, EveryBondLawHasANameAndACheckpointTagOfItsOwn) {
    std::set<std::string> names;
    std::set<int> tags;
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) {
        EXPECT_TRUE(names.insert(Law::name).second) << Law::name;
        EXPECT_TRUE(tags.insert(Law::checkpoint_tag).second) << Law::name;
    });
}

TEST(LawParameters, EveryContactModelHasOneLaw) {
    for (const ContactModel model : {ContactModel::linear, ContactModel::hertz_mindlin})
        EXPECT_EQ(contact_law(model).model, model);
    EXPECT_STREQ(contact_laws().front().name, "linear");  // the default law comes first
}

TEST(LawParameters, ScenarioDocsListTheDeclaredKeys) {
    const std::string docs = testing::read_text(std::filesystem::path(DEMBOND_SOURCE_DIR) / "docs" / "scenario.md");
    for (const auto& [section, table] : {std::pair{"material", material_parameter_table()},
                                         std::pair{"bonding", bond_parameter_table()}}) {
        const std::string block = "<!-- dembond laws: " + std::string(section) + " -->\n" + table + "<!-- end -->\n";
        EXPECT_NE(docs.find(block), std::string::npos)
            << "docs/scenario.md's table of the [" << section << "] laws' keys differs from `dembond laws`; it should be:\n"
            << block;
    }
}

}  // namespace
}  // namespace dembond
