// The runs of `dembond paper --full` (shear_study_cases, include/dembond/batch.hpp): the four
// shear experiments per seed, each into its own folder, with overrides the scenario reader takes
// and that give the study's sample: the disk count, the seed, the shear stopping at gamma.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "dembond/batch.hpp"
#include "dembond/scenario.hpp"

namespace dembond {
namespace {

TEST(ShearStudy, FourExperimentsPerSeedWithOverridesTheReaderTakes) {
    const std::filesystem::path src = DEMBOND_SOURCE_DIR;
    const auto cases = shear_study_cases(src, "out/study", {{3, 7}, 300, 0.6});
    ASSERT_EQ(cases.size(), 8u);
    std::set<std::filesystem::path> folders;
    for (const BatchCase& c : cases) {
        folders.insert(c.dir);
        const Scenario s = load_scenario(c.file.string(), c.overrides);
        EXPECT_EQ(s.packing.count, 300) << c.label;
        const auto shear = std::find_if(s.stages.begin(), s.stages.end(), [](const StageSpec& t) { return t.name == "shear"; });
        ASSERT_NE(shear, s.stages.end()) << c.label;
        ASSERT_EQ(shear->end.conditions.size(), 1u) << c.label;
        ASSERT_EQ(shear->end.conditions[0].all.size(), 1u) << c.label;
        const Crossing& until = shear->end.conditions[0].all[0];
        EXPECT_EQ(until.quantity, "gamma") << c.label;
        EXPECT_EQ(until.test, Crossing::Test::above) << c.label;
        EXPECT_DOUBLE_EQ(until.value, 0.6) << c.label;
        EXPECT_FALSE(s.output.snapshots) << c.label;
    }
    EXPECT_EQ(folders.size(), cases.size());  // no two runs share a folder
    EXPECT_EQ(cases[0].dir, std::filesystem::path("out/study/shear-nc/seed3-n300"));
    EXPECT_EQ(cases[7].dir, std::filesystem::path("out/study/shear-oc-unbonded/seed7-n300"));
    EXPECT_EQ(load_scenario(cases[5].file.string(), cases[5].overrides).seed, 7u);
}

}  // namespace
}  // namespace dembond
