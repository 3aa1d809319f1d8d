// `dembond sweep` and `dembond calibrate` (include/dembond/sweep.hpp, calibrate.hpp,
// docs/calibration.md), on the tiny unconfined test tests/data/tiny_ucs.toml (about 1 s a run).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "dembond/calibrate.hpp"
#include "dembond/output.hpp"
#include "dembond/scenario.hpp"
#include "dembond/sweep.hpp"
#include "run/farm/farm.hpp"
#include "run/study/target_conflicts.hpp"
#include "support/builders.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dembond;
using dembond::testing::shell_quote;

class Sweep : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = dembond::testing::fresh_dir("sweep");
        fs::copy_file(dembond::testing::data_file("tiny_ucs.toml"), dir_ / "tiny_ucs.toml");
    }
    void TearDown() override {
        if (!HasFailure()) fs::remove_all(dir_);
    }
    fs::path write(const std::string& name, const std::string& text) {
        dembond::testing::write_text(dir_ / name, text);
        return dir_ / name;
    }
    dembond::testing::CommandResult dembond(const std::string& args, const std::string& prefix = "") {
        return dembond::testing::run_command(prefix + shell_quote(dembond::testing::dembond_binary()) + " " + args);
    }
    nlohmann::json json(const fs::path& p) { return nlohmann::json::parse(dembond::testing::read_text(p)); }
    std::string q(const fs::path& p) { return shell_quote(p.string()); }
    fs::path dir_;
};

TEST_F(Sweep, GridOfValuesAndRangesNamesEachCaseFromItsValues) {
    const fs::path file = write("grid.toml", R"([sweep]
scenario = "tiny_ucs.toml"
keys."bonding.T" = { min = 1.0, max = 100.0, count = 3, scale = "log" }
keys."material.friction" = { min = 0.2, max = 0.6, count = 3 }
keys.seed = [1, 2]
)");
    const SweepSpec spec = read_sweep(file);
    ASSERT_EQ(spec.keys.size(), 3u);  // in name order
    EXPECT_EQ(spec.keys[0].key, "bonding.T");
    EXPECT_EQ(spec.keys[0].values, (std::vector<std::string>{"1.0", "10.0", "100.0"}));  // 10^0, 10^1, 10^2
    EXPECT_EQ(spec.keys[1].values, (std::vector<std::string>{"0.2", "0.4", "0.6"}));
    EXPECT_EQ(spec.keys[2].values, (std::vector<std::string>{"1", "2"}));  // integers stay integers
    const std::vector<SweepCase> cases = sweep_cases(spec);
    ASSERT_EQ(cases.size(), 18u);  // 3 x 3 x 2, the last key fastest
    EXPECT_EQ(cases[0].folder, "bonding.T=1.0_material.friction=0.2_seed=1");
    EXPECT_EQ(cases[1].folder, "bonding.T=1.0_material.friction=0.2_seed=2");
    EXPECT_EQ(cases[17].overrides, (std::vector<std::string>{"bonding.T=100.0", "material.friction=0.6", "seed=2"}));
    // a scenario with its own [sweep] table: the scenario of the cases, its table ignored by a run
    const fs::path inline_file =
        write("inline.toml", dembond::testing::read_text(dir_ / "tiny_ucs.toml") + "\n[sweep]\nkeys.seed = [3, 4]\n");
    EXPECT_EQ(read_sweep(inline_file).scenario, inline_file);
    EXPECT_EQ(load_scenario(inline_file, sweep_cases(read_sweep(inline_file))[1].overrides).seed, 4u);
    // the texts read back as the numbers they stand for
    EXPECT_EQ(sweep_value_text(1e9), "1000000000.0");
    EXPECT_EQ(std::stod(sweep_value_text(0.1 + 0.2)), 0.1 + 0.2);
}

TEST_F(Sweep, TheExampleFilesAreValid) {
    // experiments/calibrate: read and checked against the lab tests they name (nothing runs)
    const fs::path examples = fs::path(DEMBOND_SOURCE_DIR) / "experiments" / "calibrate";
    const SweepSpec sweep = read_sweep(examples / "sweep-ucs.toml");
    EXPECT_EQ(sweep_cases(sweep).size(), 9u);
    const CalibrationSpec cal = read_calibration(examples / "lab.toml");
    EXPECT_EQ(cal.tests.size(), 2u);
    EXPECT_EQ(cal.parameters.size(), 3u);
    EXPECT_EQ(cal.runs_per_evaluation(), 4);
    EXPECT_EQ(cal.parameters[0].key, "bonding.E");  // in name order
    EXPECT_NEAR(cal.parameters[0].value(cal.parameters[0].unit(5.0e8)), 5.0e8, 1.0);
}

TEST_F(Sweep, BadSweepTableNamesFileLineAndKey) {
    auto error = [&](const std::string& text) {
        const fs::path f = write("bad.toml", text);
        const auto r = dembond("sweep " + q(f) + " --out " + q(dir_ / "out"));
        EXPECT_EQ(r.exit_code, 2) << r.output;
        return r.output;
    };
    const std::string head = "[sweep]\nscenario = \"tiny_ucs.toml\"\n";
    const std::string f = (dir_ / "bad.toml").string();
    EXPECT_NE(error(head + "keys.\"bonding.T\" = { min = 1.0, max = 10.0, count = 1 }\n")
                  .find(f + ":3: sweep.keys.bonding.T.count: expected an integer in [2, 10000], got 1"),
              std::string::npos);
    EXPECT_NE(error(head + "keys.\"bonding.T\" = { min = -1.0, max = 10.0, count = 3, scale = \"log\" }\n")
                  .find(f + ":3: sweep.keys.bonding.T.min: expected a number > 0, got -1"),
              std::string::npos);
    EXPECT_NE(error(head + "keys.\"bonding.T\" = []\n").find(f + ":3: sweep.keys.bonding.T: expected at least one value"),
              std::string::npos);
    EXPECT_NE(error(head + "keys.\"bonding.T\" = [1.0]\nkind = 2\n").find(f + ":4: sweep.kind: unknown key"), std::string::npos);
    // a value the scenario refuses, named at the key of the sweep file that set it
    EXPECT_NE(error(head + "keys.\"material.friction\" = [0.5, -1.0]\n")
                  .find(f + ":3: sweep.keys.material.friction: case material.friction=-1.0: "),
              std::string::npos);
    EXPECT_NE(error(head + "keys.\"bonding.Tx\" = [1.0]\n").find(f + ":3: sweep.keys.bonding.Tx: "), std::string::npos);
    EXPECT_NE(error("[sweep]\nscenario = \"none.toml\"\nkeys.seed = [1]\n").find(f + ":2: sweep.scenario: "), std::string::npos);
    EXPECT_FALSE(fs::exists(dir_ / "out" / "sweep.csv"));
}

TEST_F(Sweep, FailedCaseIsRecordedAndAReRunSkipsCompletedCases) {
    // time.dt = 1 s is far above the stable step: that case fails when it runs, the other does not
    const fs::path file = write("dt.toml", "[sweep]\nscenario = \"tiny_ucs.toml\"\nkeys.\"time.dt\" = [1.0e-7, 1.0]\n");
    const fs::path out = dir_ / "out";
    auto r = dembond("sweep " + q(file) + " --out " + q(out) + " --jobs 2");
    ASSERT_EQ(r.exit_code, 1) << r.output;  // a failed case: exit 1, the others done
    const auto csv = dembond::testing::read_csv(out / "sweep.csv");
    ASSERT_EQ(csv.rows.size(), 2u);
    EXPECT_EQ(csv.header[0], "time.dt");
    EXPECT_EQ(csv.rows[0][csv.column("status")], "ok");
    EXPECT_EQ(csv.rows[1][csv.column("status")], "failed");
    ASSERT_GT(csv.column("ucs"), 0);
    EXPECT_EQ(csv.rows[1][csv.column("ucs")], "");  // no properties for the failed case
    const fs::path ok_case = out / "time.dt=1e-07";
    const nlohmann::json props = json(ok_case / "properties.json");
    EXPECT_EQ(csv.rows[0][csv.column("ucs")], format_number(props["ucs"].get<double>()));
    EXPECT_EQ(csv.rows[0][csv.column("E50")], format_number(props["E50"].get<double>()));
    EXPECT_NE(json(out / "sweep.json")["cases"][1]["error"].get<std::string>().find("time.dt"), std::string::npos);
    const std::string first = dembond::testing::read_text(out / "sweep.csv");
    const auto written = fs::last_write_time(ok_case / "series.csv");
    // the re-run: the completed case is not run again, the failed one is, and the table is the same
    r = dembond("sweep " + q(file) + " --out " + q(out) + " --jobs 2");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("1 of 2 cases already complete"), std::string::npos) << r.output;
    EXPECT_EQ(fs::last_write_time(ok_case / "series.csv"), written);
    EXPECT_EQ(dembond::testing::read_text(out / "sweep.csv"), first);
    // a case whose folder holds another case's record (other overrides) is not taken as complete
    auto record = json(ok_case / "case.json");
    record["overrides"] = {"time.dt=2e-6"};
    dembond::testing::write_text(ok_case / "case.json", record.dump());
    r = dembond("sweep " + q(file) + " --out " + q(out) + " --jobs 2");
    EXPECT_EQ(r.output.find("cases already complete in"), std::string::npos) << r.output;
    EXPECT_NE(fs::last_write_time(ok_case / "series.csv"), written);
    EXPECT_EQ(dembond::testing::read_text(out / "sweep.csv"), first);  // the engine is deterministic
}

TEST_F(Sweep, MpiRanksGiveTheSameTableAsALocalRun) {
    if (!Farm::mpi_built()) GTEST_SKIP() << "dembond was built without MPI (libopenmpi-dev)";
    if (dembond::testing::run_command("command -v mpirun").exit_code != 0) GTEST_SKIP() << "no mpirun (openmpi-bin)";
    const fs::path file = write("t.toml", "[sweep]\nscenario = \"tiny_ucs.toml\"\nkeys.\"bonding.T\" = [5.0, 10.0, 20.0]\n");
    auto local = dembond("sweep " + q(file) + " --out " + q(dir_ / "local") + " --jobs 2");
    ASSERT_EQ(local.exit_code, 0) << local.output;
    // three ranks on this machine, rank 0 working too; as root, mpirun needs --allow-run-as-root.
    // LeakSanitizer (the sanitizer build) would report OpenMPI's own allocations at exit.
    const auto mpi = dembond("sweep " + q(file) + " --out " + q(dir_ / "mpi"),
                             "ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -np 3 ");
    ASSERT_EQ(mpi.exit_code, 0) << mpi.output;
    EXPECT_NE(mpi.output.find("3 cases over 3 MPI ranks"), std::string::npos) << mpi.output;
    EXPECT_EQ(dembond::testing::read_text(dir_ / "mpi" / "sweep.csv"), dembond::testing::read_text(dir_ / "local" / "sweep.csv"));
    EXPECT_EQ(dembond::testing::read_csv(dir_ / "mpi" / "sweep.csv").rows.size(), 3u);
}

/// Cases of the disturbed MPI sweeps: enough that they cannot all finish between the first
/// one and the disturbance on a quiet machine (a tiny case takes 0.2 s there; with twelve the
/// whole sweep had ended before the SIGINT came)
constexpr int kDisturbedCases = 60;

/// Under mpirun, a sweep of kDisturbedCases tiny cases (0.2-1 s each) over three ranks, disturbed by
/// `disturb` (shell text; $pid is timeout's, which passes SIGINT on to mpirun; each rank has
/// MARK set to this test's folder) once the first case has finished; the output ends with
/// "status=S", mpirun's exit status (124: it hung, and timeout stopped it after 120 s).
dembond::testing::CommandResult disturbed_mpi_sweep(const fs::path& dir, const std::string& disturb) {
    std::string seeds;
    for (int k = 1; k <= kDisturbedCases; ++k) seeds += (k > 1 ? ", " : "") + std::to_string(k);
    dembond::testing::write_text(dir / "many.toml", "[sweep]\nscenario = \"tiny_ucs.toml\"\nkeys.seed = [" + seeds + "]\n");
    const std::string q_out = shell_quote((dir / "out").string());
    // --foreground: without it timeout passes a SIGINT it gets on twice, to mpirun and to its
    // own process group (mpirun's too), and mpirun takes a second SIGINT as "kill the job now"
    // (SIGKILL to every rank): the test then failed on timing, 20-50 % of the runs
    return dembond::testing::run_command(fmt::format(
        "MARK={mark}; export MARK; ASAN_OPTIONS=detect_leaks=0 timeout --foreground -k 5 120 mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS "
        "-x MARK -np 3 {bin} sweep {file} --out {out} & pid=$!; "
        "for i in $(seq 1200); do grep -qs '\"status\": \"ok\"' {out}/*/summary.json && break; sleep 0.1; done; "
        "({disturb}) 2>/dev/null; "
        "wait $pid; echo \"status=$?\"",
        fmt::arg("mark", shell_quote(dir.string())), fmt::arg("bin", shell_quote(dembond::testing::dembond_binary())),
        fmt::arg("file", shell_quote((dir / "many.toml").string())), fmt::arg("out", q_out), fmt::arg("disturb", disturb)));
}

/// What a disturbed MPI sweep must leave: sweep.csv and sweep.json with every case, each "ok"
/// (with its folder's summary "ok") or "interrupted"; at least one of each. Returns how many
/// case folders hold a summary still "running".
int check_disturbed_sweep(const fs::path& out, const std::string& output) {
    EXPECT_TRUE(fs::exists(out / "sweep.csv")) << output;
    if (!fs::exists(out / "sweep.csv")) return -1;
    EXPECT_EQ(dembond::testing::read_csv(out / "sweep.csv").rows.size(), std::size_t(kDisturbedCases));
    const nlohmann::json summary = nlohmann::json::parse(dembond::testing::read_text(out / "sweep.json"));
    EXPECT_EQ(summary["cases"].size(), std::size_t(kDisturbedCases));
    int ok = 0, interrupted = 0;
    for (const auto& c : summary["cases"]) {
        const std::string status = c["status"];
        ok += status == "ok";
        interrupted += status == "interrupted";
        EXPECT_TRUE(status == "ok" || status == "interrupted") << c.dump();
        if (status == "ok") {  // what finished is kept
            const auto run = nlohmann::json::parse(dembond::testing::read_text(out / c["folder"].get<std::string>() / "summary.json"));
            EXPECT_EQ(run["status"], "ok") << c.dump();
            EXPECT_TRUE(fs::exists(out / c["folder"].get<std::string>() / "case.json")) << c.dump();
        }
    }
    EXPECT_GE(ok, 1) << output;
    EXPECT_GE(interrupted, 1) << output;
    int running = 0;
    for (const auto& e : fs::directory_iterator(out))
        if (e.is_directory() && fs::exists(e.path() / "summary.json"))
            running += nlohmann::json::parse(dembond::testing::read_text(e.path() / "summary.json"))["status"] == "running";
    return running;
}

TEST_F(Sweep, MpiInterruptStopsTheRanksKeepsWhatFinishedAndWritesTheTable) {
    // Ctrl-C under mpirun left no sweep.csv and the cases then running marked "running":
    // the ranks other than 0 had no handler, and mpirun's SIGTERM killed them mid-step
    if (!Farm::mpi_built()) GTEST_SKIP() << "dembond was built without MPI (libopenmpi-dev)";
    if (dembond::testing::run_command("command -v mpirun").exit_code != 0) GTEST_SKIP() << "no mpirun (openmpi-bin)";
    const auto r = disturbed_mpi_sweep(dir_, "kill -INT $pid");
    EXPECT_NE(r.output.find("status="), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("status=0\n"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("status=124\n"), std::string::npos) << "mpirun hung: " << r.output;
    EXPECT_EQ(check_disturbed_sweep(dir_ / "out", r.output), 0) << "a case left \"running\": " << r.output;
}

TEST_F(Sweep, MpiLostRankDoesNotHangTheFarmAndWhatFinishedIsKept) {
    // kill -9 of one rank: mpirun ends the job (SIGTERM to the others); rank 0 stops as on
    // Ctrl-C, waits a moment for the records of the cases still out and writes what it has
    if (!Farm::mpi_built()) GTEST_SKIP() << "dembond was built without MPI (libopenmpi-dev)";
    if (dembond::testing::run_command("command -v mpirun").exit_code != 0) GTEST_SKIP() << "no mpirun (openmpi-bin)";
    const auto r = disturbed_mpi_sweep(
        dir_, "for e in /proc/[0-9]*/environ; do tr '\\0' '\\n' < $e 2>/dev/null | grep -qxF \"MARK=$MARK\" && "
              "tr '\\0' '\\n' < $e | grep -qx OMPI_COMM_WORLD_RANK=1 && p=${e#/proc/} && kill -9 ${p%/environ}; done");
    EXPECT_EQ(r.output.find("status=124\n"), std::string::npos) << "mpirun hung: " << r.output;
    EXPECT_NE(r.output.find("status="), std::string::npos) << r.output;
    EXPECT_LE(check_disturbed_sweep(dir_ / "out", r.output), 1) << "only the killed rank's case may say \"running\": " << r.output;
}

TEST_F(Sweep, CalibrateRecoversThePropertiesOfARunWithKnownParameters) {
    // the "measured" rock: the tiny test with known micro-parameters
    const auto truth = dembond("run " + q(dir_ / "tiny_ucs.toml") + " --set bonding.E=8e8 --set bonding.T=12.0 --out " +
                               q(dir_ / "truth"));
    ASSERT_EQ(truth.exit_code, 0) << truth.output;
    const nlohmann::json props = json(dir_ / "truth" / "properties.json");
    const double E50 = props["E50"], ucs = props["ucs"];
    // started from the middle of the bounds on their log scales: E = 5e8, T = 10
    const fs::path file = write("cal.toml", fmt::format(R"([calibrate]
tests = ["tiny_ucs.toml"]
parameters."bonding.E" = {{ min = 1.0e8, max = 2.5e9, scale = "log" }}
parameters."bonding.T" = {{ min = 1.0, max = 100.0, scale = "log" }}
targets = {{ E50 = {}, ucs = {} }}
tolerance = 0.02
budget = 40
)",
                                                        E50, ucs));
    const auto r = dembond("calibrate " + q(file) + " --out " + q(dir_ / "cal") + " --jobs 2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json c = json(dir_ / "cal" / "calibration.json");
    EXPECT_TRUE(c["converged"].get<bool>());
    EXPECT_NEAR(c["achieved"]["E50"].get<double>(), E50, 0.05 * E50);
    EXPECT_NEAR(c["achieved"]["ucs"].get<double>(), ucs, 0.05 * ucs);
    EXPECT_LE(c["runs"].get<int>(), 40);
    EXPECT_EQ(c["history"].size(), c["runs"].get<std::size_t>());  // one test, one seed: a run per evaluation
    EXPECT_NE(c["history"][0]["parameters"]["bonding.E"].get<double>(), 8e8);
    // the parameters found are the known ones, near enough (the specimen's E50 ~ E, ucs ~ sqrt(E T))
    EXPECT_NEAR(c["best"]["bonding.E"].get<double>(), 8e8, 0.1 * 8e8);
    EXPECT_NEAR(c["best"]["bonding.T"].get<double>(), 12.0, 0.1 * 12.0);
    EXPECT_NE(c["certainty"]["summary"].get<std::string>().find("one seed"), std::string::npos);
    const std::string page = dembond::testing::read_text(dir_ / "cal" / "index.html");
    EXPECT_NE(page.find("Achieved against target"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir_ / "cal" / "convergence.png"));
}

/// A calibration of the tiny test's E and T to its own E50 and ucs (targets rounded off the
/// truth, so that 12 runs do not quite meet a 2 % tolerance on both).
constexpr const char* kTinyCalibration = R"([calibrate]
tests = ["tiny_ucs.toml"]
parameters."bonding.E" = { min = 1.0e8, max = 2.5e9, scale = "log" }
parameters."bonding.T" = { min = 1.0, max = 100.0, scale = "log" }
targets = { E50 = 1.2e10, ucs = 9.0e6 }
tolerance = 0.02
budget = 12
)";

TEST_F(Sweep, CalibrateResumeAsksForTheSamePointsAndReadsBackTheRunsMadeBefore) {
    const fs::path file = write("cal.toml", kTinyCalibration);
    ASSERT_EQ(dembond("calibrate " + q(file) + " --out " + q(dir_ / "whole") + " --jobs 1").exit_code, 1);  // budget spent
    // stopped after 5 of the 12 runs (as if interrupted), then taken up with the whole budget
    const auto part = dembond("calibrate " + q(file) + " --out " + q(dir_ / "part") + " --jobs 1 --set calibrate.budget=5");
    ASSERT_EQ(part.exit_code, 1) << part.output;
    EXPECT_EQ(json(dir_ / "part" / "calibration.json")["overrides"], nlohmann::json({"calibrate.budget=5"}));
    EXPECT_EQ(json(dir_ / "part" / "calibration.json")["history"].size(), 5u);
    const auto resumed = dembond("calibrate " + q(file) + " --out " + q(dir_ / "part") + " --jobs 1 --resume");
    ASSERT_EQ(resumed.exit_code, 1) << resumed.output;
    const nlohmann::json whole = json(dir_ / "whole" / "calibration.json"), taken_up = json(dir_ / "part" / "calibration.json");
    // the same search, to the bit: the records read back are the runs' own numbers
    EXPECT_EQ(taken_up["history"], whole["history"]);
    EXPECT_EQ(taken_up["best"], whole["best"]);
    EXPECT_EQ(taken_up["runs_read_back"], 5);
    EXPECT_EQ(whole["runs_read_back"], 0);
    EXPECT_NE(resumed.output.find("evaluation 5 (5 runs, read back)"), std::string::npos) << resumed.output;
    EXPECT_NE(resumed.output.find("evaluation 6 (6 runs)"), std::string::npos) << resumed.output;
    // nothing to take up: refused, and nothing written
    const auto none = dembond("calibrate " + q(file) + " --out " + q(dir_ / "none") + " --resume");
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_NE(none.output.find("no calibration.json there to resume"), std::string::npos) << none.output;
    EXPECT_FALSE(fs::exists(dir_ / "none" / "calibration.json"));
}

TEST_F(Sweep, CalibrateSetChangesATargetAndARatioTargetIsTheRatioOfItsNumbers) {
    const fs::path file = write("cal.toml", kTinyCalibration);
    // one evaluation, at the start, with the targets replaced from the command line: a ratio
    // no test gives itself, and a number
    const auto r = dembond("calibrate " + q(file) + " --out " + q(dir_ / "cal") + " --jobs 1 --set calibrate.budget=1" +
                           " --set 'calibrate.targets={ucs_over_E50 = 1.0e-3, E50_platen = 3.6e10}'");
    ASSERT_EQ(r.exit_code, 1) << r.output;
    const nlohmann::json c = json(dir_ / "cal" / "calibration.json");
    EXPECT_EQ(c["targets"], nlohmann::json({{"E50_platen", 3.6e10}, {"ucs_over_E50", 1.0e-3}}));
    const nlohmann::json props = json(dir_ / "cal" / "eval-001" / "tiny_ucs-seed-1" / "properties.json");
    EXPECT_DOUBLE_EQ(c["achieved"]["ucs_over_E50"].get<double>(), props["ucs"].get<double>() / props["E50"].get<double>());
    EXPECT_DOUBLE_EQ(c["achieved"]["E50_platen"].get<double>(), props["E50_platen"].get<double>());
    // not met, and said so: the platens' E50 is 100 times off and out of reach of E and T
    EXPECT_EQ(c["conflicts"]["out_of_reach"], nlohmann::json({"E50_platen", "ucs_over_E50"}));
    EXPECT_NE(r.output.find("E50_platen was never within the tolerance"), std::string::npos) << r.output;
    // --set changes only the [calibrate] table
    auto refused = [&](const std::string& set, const std::string& message) {
        const auto b = dembond("calibrate " + q(file) + " --out " + q(dir_ / "bad") + " --set " + shell_quote(set));
        EXPECT_EQ(b.exit_code, 2) << b.output;
        EXPECT_NE(b.output.find(message), std::string::npos) << b.output;
    };
    refused("bonding.E=3", "--set bonding.E=3: expected calibrate.KEY=VALUE");
    refused("calibrate.targets.ucs=abc", "--set calibrate.targets.ucs=abc: calibrate.targets.ucs: expected a number");
    refused("calibrate.targets.strength=1.0", "calibrate.targets.strength: no test gives this property, nor both numbers of a ratio");
}

TEST_F(Sweep, CalibrateOnTheLaboratorySuiteTargetsTheNumbersOfItsLabJson) {
    // the suite of one test (the tiny one), two seeds: an evaluation is the suite's folder with
    // its lab.json, and the achieved numbers are lab.json's (the mean of its per-seed values)
    const fs::path file = write("lab-cal.toml", R"([calibrate]
lab = { tests = ["tiny_ucs.toml"] }
parameters."bonding.E" = { min = 1.0e8, max = 2.5e9, scale = "log" }
parameters."bonding.T" = { min = 1.0, max = 100.0, scale = "log" }
targets = { E50 = 1.2e10, ucs = 9.0e6 }
seeds = [1, 2]
budget = 2
)");
    const auto r = dembond("calibrate " + q(file) + " --out " + q(dir_ / "cal") + " --jobs 2");
    ASSERT_EQ(r.exit_code, 1) << r.output;  // one evaluation: the budget
    const nlohmann::json c = json(dir_ / "cal" / "calibration.json");
    const nlohmann::json lab = json(dir_ / "cal" / "eval-001" / "lab.json");
    EXPECT_EQ(c["runs"], 2);
    EXPECT_EQ(c["lab"]["runs_per_evaluation"], 2);
    ASSERT_EQ(lab["per_seed"].size(), 2u);
    for (const char* name : {"ucs", "E50"}) {
        EXPECT_DOUBLE_EQ(c["achieved"][name].get<double>(), lab[name].get<double>()) << name;
        const double a = lab["per_seed"][0][name], b = lab["per_seed"][1][name];
        EXPECT_DOUBLE_EQ(c["history"][0]["spread"][name].get<double>(), std::abs(a - b) / std::sqrt(2.0)) << name;
    }
    EXPECT_TRUE(fs::exists(dir_ / "cal" / "eval-001" / "seed-2" / "tiny_ucs" / "properties.json"));
    // refused: both tests and lab; a name the shipped suite lacks
    auto refused = [&](const std::string& text, const std::string& message) {
        write("bad.toml", text);
        const auto b = dembond("calibrate " + q(dir_ / "bad.toml") + " --out " + q(dir_ / "bad"));
        EXPECT_EQ(b.exit_code, 2) << b.output;
        EXPECT_NE(b.output.find(message), std::string::npos) << b.output;
    };
    const std::string rest = "parameters.\"bonding.T\" = { min = 1.0, max = 100.0 }\ntargets = { ucs = 1.0e7 }\n";
    refused("[calibrate]\ntests = [\"tiny_ucs.toml\"]\nlab = {}\n" + rest, ":2: calibrate.tests: expected tests or lab, not both");
    refused("[calibrate]\nlab = { tests = [\"triaxial\"] }\n" + rest,
            ":2: calibrate.lab.tests: no experiment \"triaxial\" (expected one of: biaxial, ucs, brazilian, tension), or a file NAME.toml");
}

TEST(TargetConflicts, ThePairThatFightsItsParetoFrontAndTheTargetOutOfReach) {
    // a and b each met alone (evaluations 1, 2), never together; c never met; d met everywhere
    const std::vector<EvaluatedErrors> history = {
        {1, {0.01, 0.60, 0.50, 0.0}}, {2, {-0.50, 0.02, -0.50, 0.01}}, {3, {0.20, -0.25, 0.50, 0.0}},
        {4, {0.30, 0.30, 0.40, 0.0}}, {5, {NAN, NAN, NAN, NAN}}};
    const nlohmann::json c = target_conflicts({"a", "b", "c", "d"}, 0.05, history, true);
    EXPECT_EQ(c["out_of_reach"], nlohmann::json({"c"}));
    EXPECT_DOUBLE_EQ(c["targets"]["c"]["best_alone"].get<double>(), 0.40);
    EXPECT_EQ(c["targets"]["c"]["at_evaluation"], 4);
    // only (a, b) fights: a pair with c is no worse together than c alone; d fits with anything
    ASSERT_EQ(c["pairs"].size(), 1u);
    const nlohmann::json& ab = c["pairs"][0];
    EXPECT_EQ(ab["targets"], nlohmann::json({"a", "b"}));
    EXPECT_DOUBLE_EQ(ab["best_together"].get<double>(), 0.25);  // max(0.20, 0.25) at evaluation 3
    EXPECT_EQ(ab["at_evaluation"], 3);
    // (|a|, |b|): (0.01, 0.6), (0.2, 0.25), (0.5, 0.02) not dominated; (0.3, 0.3) is, by evaluation 3
    ASSERT_EQ(ab["pareto_front"].size(), 3u);
    EXPECT_EQ(ab["pareto_front"][0]["evaluation"], 1);
    EXPECT_EQ(ab["pareto_front"][1]["evaluation"], 3);
    EXPECT_EQ(ab["pareto_front"][2]["evaluation"], 2);
    EXPECT_DOUBLE_EQ(ab["pareto_front"][2]["a"].get<double>(), -0.50);  // signed: a 50 % low there
    EXPECT_NE(c["summary"].get<std::string>().find("a and b conflict"), std::string::npos) << c["summary"];
    EXPECT_NE(c["summary"].get<std::string>().find("c is out of reach"), std::string::npos) << c["summary"];
    // a search stopped by its budget does not call it a conflict
    const nlohmann::json early = target_conflicts({"a", "b", "c", "d"}, 0.05, history, false);
    EXPECT_NE(early["summary"].get<std::string>().find("a and b were not met together"), std::string::npos) << early["summary"];
    EXPECT_NE(early["summary"].get<std::string>().find("more evaluations may still meet them"), std::string::npos);
    EXPECT_EQ(target_conflicts({"a"}, 0.05, {{1, {0.01}}}, true)["pairs"].size(), 0u);
}

TEST_F(Sweep, BadCalibrateTableNamesFileLineAndKey) {
    const std::string f = (dir_ / "bad.toml").string();
    auto error = [&](const std::string& text) {
        write("bad.toml", text);
        const auto r = dembond("calibrate " + q(dir_ / "bad.toml") + " --out " + q(dir_ / "out"));
        EXPECT_EQ(r.exit_code, 2) << r.output;
        return r.output;
    };
    const std::string tests = "[calibrate]\ntests = [\"tiny_ucs.toml\"]\n";
    const std::string param = "parameters.\"bonding.T\" = { min = 1.0, max = 100.0, scale = \"log\" }\n";
    const std::string target = "targets = { ucs = 1.0e7 }\n";
    EXPECT_NE(error(tests + "parameters.\"bonding.T\" = { min = 10.0, max = 1.0 }\n" + target)
                  .find(f + ":3: calibrate.parameters.bonding.T.max: expected a number > min = 10, got 1"),
              std::string::npos);
    EXPECT_NE(error(tests + "parameters.\"bonding.T\" = { min = 0.0, max = 1.0, scale = \"log\" }\n" + target)
                  .find(f + ":3: calibrate.parameters.bonding.T.min: expected a number > 0, got 0"),
              std::string::npos);
    EXPECT_NE(error(tests + param).find(f + ":1: calibrate.targets: missing"), std::string::npos);
    EXPECT_NE(error(tests + param + target + "weights = { E50 = 1.0 }\n").find(f + ":5: calibrate.weights.E50: unknown key"),
              std::string::npos);
    EXPECT_NE(error(tests + param + target + "tolerance = 2.0\n").find(f + ":5: calibrate.tolerance: expected a number in (0, 1)"),
              std::string::npos);
    EXPECT_NE(error(tests + param + target + "method = \"newton\"\n").find(f + ":5: calibrate.method: expected one of"),
              std::string::npos);
    // seeds = [1, 1] ran both into one folder at once and reported zero noise "over 2 seeds"
    EXPECT_NE(error(tests + param + target + "seeds = [1, 2, 1]\n").find(f + ":5: calibrate.seeds: expected distinct seeds, got 1 twice"),
              std::string::npos);
    EXPECT_NE(error(tests + param + target + "seeds = [1, 1]\n").find(f + ":5: calibrate.seeds: expected distinct seeds, got 1 twice"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(dir_ / "out" / "calibration.json"));  // refused before anything ran
    EXPECT_NE(error("[calibrate]\ntests = [\"missing.toml\"]\n" + param + target).find(f + ":2: calibrate.tests: "),
              std::string::npos);
    EXPECT_NE(error(tests + "parameters.\"bonding.Tx\" = { min = 1.0, max = 2.0 }\n" + target).find(f + ":2: calibrate.tests: "),
              std::string::npos);  // a key the test lacks: found with the parameters at their start
    // a target no test gives: found after the first evaluation, at the target's line
    EXPECT_NE(error(tests + param + "targets = { strength = 1.0e7 }\nbudget = 3\n")
                  .find(f + ":4: calibrate.targets.strength: no test gives this property, nor both numbers of a ratio A_over_B (they give: "),
              std::string::npos);
}

TEST_F(Sweep, GridTooLargeIsRefusedBeforeItIsBuilt) {
    // three keys of 10,000 values each were built into 10^12 cases until std::bad_alloc
    write("huge.toml", R"([sweep]
scenario = "tiny_ucs.toml"
keys."bonding.T" = { min = 1.0, max = 100.0, count = 10000 }
keys."material.friction" = { min = 0.2, max = 0.6, count = 10000 }
keys.seed = { min = 1, max = 10000, count = 10000 }
)");
    const auto r = dembond("sweep " + q(dir_ / "huge.toml") + " --out " + q(dir_ / "out"), "timeout 60 ");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find((dir_ / "huge.toml").string() + ":4: sweep.keys.material.friction: the grid has 100000000 "
                            "cases with this key (10000 x 10000): at most 100000"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "sweep.csv"));
}

TEST_F(Sweep, CaseFolderNameLongerThanAFileSystemTakesIsRefused) {
    // ten keys of twelve-digit values name each case's folder with about 300 bytes: the reader
    // took it, and every case then failed when its folder was to be made (ENAMETOOLONG)
    write("long.toml", R"([sweep]
scenario = "tiny_ucs.toml"
keys."bonding.alpha" = [0.211111111111]
keys."bonding.crack_speed" = [100.111111111]
keys."bonding.E" = [511111111.111]
keys."bonding.gap_ratio" = [0.511111111111]
keys."bonding.nu" = [0.251111111111]
keys."bonding.T" = [10.1111111111]
keys."material.density" = [2650.11111111]
keys."material.friction" = [0.511111111111]
keys."material.kn" = [100000000.111]
keys."material.ks" = [50000000.1111]
)");
    const auto r = dembond("sweep " + q(dir_ / "long.toml") + " --out " + q(dir_ / "out"), "timeout 60 ");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find((dir_ / "long.toml").string() + ":"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(": a case's folder (KEY=VALUE joined by '_') is "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("bytes long with this key: at most 255"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "sweep.csv"));
}

TEST_F(Sweep, InterruptStartsNoFurtherCase) {
    // Ctrl-C in a sweep of 10,000 cases made a folder and a "set-up interrupted" summary for
    // each of the 6,497 not yet started; now only the cases begun have folders
    std::string seeds;
    for (int k = 1; k <= 200; ++k) seeds += (k > 1 ? ", " : "") + std::to_string(k);
    write("many.toml", "[sweep]\nscenario = \"tiny_ucs.toml\"\nkeys.seed = [" + seeds + "]\n");
    const fs::path out = dir_ / "out";
    const auto r = dembond("sweep " + q(dir_ / "many.toml") + " --out " + q(out) + " --jobs 1",
                           "timeout --preserve-status -s INT 3 ");
    EXPECT_EQ(r.exit_code, 130) << r.output;
    int folders = 0;
    for (const auto& e : fs::directory_iterator(out)) folders += e.is_directory();
    const nlohmann::json summary = json(out / "sweep.json");
    ASSERT_EQ(summary["cases"].size(), 200u);
    int not_started = 0;
    for (const auto& c : summary["cases"]) {
        if (c["error"] != "not started: stopped by Ctrl-C") continue;
        ++not_started;
        EXPECT_EQ(c["status"], "interrupted");
        EXPECT_FALSE(fs::exists(out / c["folder"].get<std::string>())) << c["folder"] << ": not started, yet a folder";
    }
    EXPECT_GE(not_started, 100) << "the sweep runs a few cases a second";
    EXPECT_EQ(folders, 200 - not_started) << "a folder for each case begun, and only those";
    EXPECT_FALSE(fs::exists(out / "seed=200"));
}

}  // namespace
