// ScenarioRun (include/dembond/run.hpp), the stage loop driven step by step as the Python
// module drives it: stepped in pieces of any size, across stage ends, it writes the bytes of
// run_scenario (the CLI's run); a checkpoint taken between two steps and resumed continues
// to the same bytes; a script's early finish ends the open stage "finished".
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dembond/run.hpp"
#include "dembond/scenario.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

namespace fs = std::filesystem;

RunOptions options_for(const fs::path& dir, bool resume = false) {
    RunOptions o;
    o.out_dir = dir;
    o.simulation = SimulationOptions::from_environment();
    o.resume = resume;
    return o;
}

void expect_same_outputs(const fs::path& expected, const fs::path& got) {
    for (const char* name : {"series.csv", "breaks.csv", "final_packing.csv", "snapshots.pvd", "snapshots/frame_00003.vtp"})
        EXPECT_EQ(testing::read_text(expected / name), testing::read_text(got / name)) << name << " differs";
}

TEST(ScenarioRun, SteppedInPiecesWritesTheBytesOfRunScenario) {
    const Scenario s = load_scenario(testing::data_file("two_stage.toml"));
    const fs::path base = testing::fresh_dir("scenario-run-base"), pieces = testing::fresh_dir("scenario-run-pieces");
    ASSERT_EQ(run_scenario(s, options_for(base)).status, "ok");
    {
        ScenarioRun run(s, options_for(pieces));
        EXPECT_EQ(run.stage_index(), 0u);
        EXPECT_EQ(run.step(7), 7);
        run.run_stage();  // "compact": 300 steps
        EXPECT_EQ(run.simulation().world().step, 300);
        EXPECT_EQ(run.stage_index(), 1u);
        for (int n : {1, 13, 50, 99}) EXPECT_EQ(run.step(n), n);
        EXPECT_EQ(run.step(1000), 300 - 163) << "the last stage ends at its 300th step";
        EXPECT_TRUE(run.done());
        EXPECT_EQ(run.result().status, "ok");
        EXPECT_EQ(run.step(5), 0);
    }
    expect_same_outputs(base, pieces);
    const auto a = nlohmann::json::parse(testing::read_text(base / "summary.json"));
    const auto b = nlohmann::json::parse(testing::read_text(pieces / "summary.json"));
    EXPECT_EQ(a["stages"], b["stages"]);
    EXPECT_EQ(a["final"], b["final"]);
}

TEST(ScenarioRun, ACheckpointBetweenStepsResumesToTheSameBytes) {
    const Scenario s = load_scenario(testing::data_file("two_stage.toml"));
    const fs::path base = testing::fresh_dir("scenario-run-ckpt-base"), dir = testing::fresh_dir("scenario-run-ckpt");
    ASSERT_EQ(run_scenario(s, options_for(base)).status, "ok");
    {
        ScenarioRun run(s, options_for(dir));
        run.step(347);
        run.checkpoint();
    }  // the object's finish writes an end row and final files: the resumed run cuts them off
    ScenarioRun resumed(s, options_for(dir, true));
    EXPECT_EQ(resumed.simulation().world().step, 347);
    EXPECT_EQ(resumed.stage_index(), 1u);
    resumed.step(1000);
    ASSERT_TRUE(resumed.done());
    expect_same_outputs(base, dir);
}

TEST(ScenarioRun, FinishEndsTheOpenStageAndWritesTheFinalFiles) {
    const Scenario s = load_scenario(testing::data_file("two_stage.toml"));
    const fs::path dir = testing::fresh_dir("scenario-run-finish");
    ScenarioRun run(s, options_for(dir));
    run.step(120);
    EXPECT_EQ(run.finish().status, "ok");
    EXPECT_TRUE(run.done());
    const auto summary = nlohmann::json::parse(testing::read_text(dir / "summary.json"));
    ASSERT_EQ(summary["stages"].size(), 1u);
    EXPECT_EQ(summary["stages"][0]["end_reason"], "finished");
    EXPECT_EQ(summary["stages"][0]["steps"], 120);
    EXPECT_EQ(summary["steps"], 120);
    const auto series = testing::read_csv(dir / "series.csv");
    EXPECT_EQ(series.rows.back()[0], "120") << "the stage's end row";
    EXPECT_TRUE(fs::exists(dir / "final_packing.csv"));
}

TEST(ScenarioRun, AnErrorInAStepIsThrownAndRecorded) {
    // a time step far above the stable one, forced: the blow-up check stops the run
    const Scenario s = load_scenario(testing::data_file("two_stage.toml"), {"time.dt=1e-3", "time.force=true"});
    const fs::path dir = testing::fresh_dir("scenario-run-error");
    ScenarioRun run(s, options_for(dir));
    EXPECT_THROW(run.step(1000), std::runtime_error);
    EXPECT_TRUE(run.done());
    EXPECT_EQ(run.result().status, "failed");
    EXPECT_EQ(run.step(1), 0);
    EXPECT_EQ(nlohmann::json::parse(testing::read_text(dir / "summary.json"))["status"], "failed");
}

}  // namespace
}  // namespace dembond
