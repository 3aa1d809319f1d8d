// The `dembond` command line and its outputs (docs/output-format.md, docs/scenario.md):
// `dembond check` and `dembond run` on good and bad scenario files (exit status 2 with a
// message naming file, line, key, expectation and unit), a two-stage run's series.csv,
// summary.json, breaks.csv and VTK snapshots, binary and ASCII (read by tests/data/check_vtk.py),
// the exit status of each kind of outcome, no -0 in text outputs, and Ctrl-C leaving complete
// files behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fcntl.h>
#include <set>
#include <thread>

#include "support/builders.hpp"

namespace dembond {
namespace {

namespace fs = std::filesystem;
using testing::data_file;
using testing::shell_quote;

testing::CommandResult dembond(const std::string& args) {
    return testing::run_command(shell_quote(testing::dembond_binary()) + " " + args);
}

void expect_contains(const std::string& text, const std::string& part) {
    EXPECT_NE(text.find(part), std::string::npos) << "'" << text << "' should contain '" << part << "'";
}

class Cli : public ::testing::Test {
protected:
    void SetUp() override { dir_ = testing::fresh_dir("cli"); }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

// ---- errors -------------------------------------------------------------------------------

TEST_F(Cli, CheckAcceptsAGoodScenario) {
    const auto r = dembond("check " + shell_quote(data_file("two_stage.toml").string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    expect_contains(r.output, "ok: 60 disks");
    expect_contains(r.output, "2 stages");
}

TEST_F(Cli, CheckAcceptsEveryShippedScenario) {
    // every experiment and example in the repository is a valid file: `dembond check` must
    // neither crash (bond-stiffness.toml, which has no packing, once did) nor refuse it
    std::vector<fs::path> files;
    for (const char* folder : {"experiments/paper", "experiments/lab", "examples"}) {
        const fs::path dir = fs::path(DEMBOND_SOURCE_DIR) / folder;
        if (!fs::exists(dir)) continue;
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().extension() == ".toml") files.push_back(e.path());
    }
    ASSERT_FALSE(files.empty());
    for (const auto& f : files) {
        const auto r = dembond("check " + shell_quote(f.string()));
        EXPECT_LT(r.exit_code, 128) << f << " crashed: " << r.output;
        EXPECT_EQ(r.exit_code, 0) << f << ": " << r.output;
    }
}

TEST_F(Cli, OutOfRangeValueNamesFileLineKeyAndUnit) {
    const std::string file = data_file("bad_kn.toml").string();
    for (const char* cmd : {"check ", "run "}) {
        const std::string out = cmd[0] == 'r' ? " --out " + shell_quote((dir_ / "out").string()) : "";
        const auto r = dembond(cmd + shell_quote(file) + out);
        EXPECT_EQ(r.exit_code, 2) << cmd << r.output;
        expect_contains(r.output, file + ":9: material.kn: expected a number > 0 N/m^2, got -3 N/m^2");
    }
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "a bad scenario creates no output";
}

TEST_F(Cli, UnknownKeyWrongTypeAndMissingKey) {
    // the same scenario with one fault at a time; line 4 is the faulty one
    const std::string head = "name = \"t\"\n[packing]\ngenerator = \"random\"\n";
    const std::string tail = "radius = 1e-3\nsolid_fraction = 0.3\n[[stage]]\nname = \"a\"\nsteps = 5\n";
    struct Case {
        std::string line4, expected;
    };
    const Case cases[] = {
        {"count = 10\ncolour = \"red\"\n", ":5: packing.colour: unknown key"},
        {"count = \"ten\"\n", ":4: packing.count: expected an integer in [0, 100000000], got the string \"ten\""},
        {"", ":2: packing.count: missing: expected an integer >= 1"},
    };
    int k = 0;
    for (const Case& c : cases) {
        const auto file = dir_ / ("case" + std::to_string(k++) + ".toml");
        testing::write_text(file, head + c.line4 + tail);
        const auto r = dembond("check " + shell_quote(file.string()));
        EXPECT_EQ(r.exit_code, 2) << r.output;
        expect_contains(r.output, file.string() + c.expected);
    }
}

TEST_F(Cli, MissingScenarioFile) {
    const std::string file = (dir_ / "nowhere.toml").string();
    for (const char* cmd : {"check ", "run "}) {
        const auto r = dembond(cmd + shell_quote(file));
        EXPECT_EQ(r.exit_code, 2) << r.output;
        expect_contains(r.output, file);
        expect_contains(r.output, "file not found");
    }
}

TEST_F(Cli, MissingPackingFile) {
    const std::string file = data_file("missing_packing_file.toml").string();
    const auto r = dembond("check " + shell_quote(file));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, file + ":5: packing.file: file not found");
    expect_contains(r.output, "no_such_file.csv");
}

TEST_F(Cli, BadNumberInThePackingFile) {
    const auto r = dembond("check " + shell_quote(data_file("bad_packing_file.toml").string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, data_file("bad_disks.csv").string() + ":4: y: expected a number in m");
}

TEST_F(Cli, BadSetOverrides) {
    const std::string file = shell_quote(data_file("two_stage.toml").string());
    auto r = dembond("check " + file + " --set material.kn");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "--set material.kn: expected key.path=value");
    r = dembond("check " + file + " --set material.kn=-5");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "material.kn: expected a number > 0 N/m^2, got -5 N/m^2");
    r = dembond("check " + file + " --set stage.squash.steps=5");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "no element \"squash\" in stage");
    r = dembond("run " + file + " --set material.friction=lots --out " + shell_quote((dir_ / "o").string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "material.friction: expected a number >= 0, got the string \"lots\"");
    EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(Cli, TimeStepAboveTheStableOneIsRefusedUnlessForced) {
    const std::string file = data_file("dt_too_large.toml").string();
    auto r = dembond("check " + shell_quote(file));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, file + ":10: time.dt: 5e-06 s is above the stable time step");
    expect_contains(r.output, "time.force");
    r = dembond("run " + shell_quote(file) + " --out " + shell_quote((dir_ / "out").string()));
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_LT(r.exit_code, 128) << "no crash";
    expect_contains(r.output, "time.dt: 5e-06 s is above the stable time step");
    EXPECT_FALSE(fs::exists(dir_ / "out" / "series.csv")) << "nothing ran";
    r = dembond("check " + shell_quote(file) + " --set time.force=true");
    EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(Cli, UnknownUntilQuantityIsFoundByCheck) {
    // a typo in a later stage's end must not surface only after the first stage has run
    const auto scenario = dir_ / "typo.toml";
    testing::write_text(scenario, testing::read_text(data_file("two_stage.toml")) +
                                      "\n[[stage]]\nname = \"third\"\nuntil = { quantity = \"presure\", above = 1.0 }\n");
    auto r = dembond("check " + shell_quote(scenario.string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "presure");
    r = dembond("run " + shell_quote(scenario.string()) + " --out " + shell_quote((dir_ / "out").string()));
    EXPECT_NE(r.exit_code, 0) << r.output;
    expect_contains(r.output, "presure");
    EXPECT_FALSE(fs::exists(dir_ / "out" / "series.csv")) << "nothing should run before the error is reported";
}

TEST_F(Cli, OutputFolderThatCannotBeWritten) {
    testing::write_text(dir_ / "plain-file", "x");
    const std::string out = (dir_ / "plain-file" / "run").string();
    const auto r = dembond("run " + shell_quote(data_file("two_stage.toml").string()) + " --out " + shell_quote(out));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "cannot create the output folder " + out);
}

// ---- exit status (README.md: 0 ok, 1 a run failed, 2 bad input, 64 a usage error, 130 interrupted;
// 130 is InterruptLeavesCompleteFiles's) --------------------------------------------------------

TEST_F(Cli, UsageErrorsExit64) {
    const std::string file = shell_quote(data_file("two_stage.toml").string());
    const std::vector<std::string> usage_errors{"", "run", "run " + file + " --threads 0", "run " + file + " --bogus", "check",
                                                "frobnicate x.toml", "--no-such-option"};
    for (const std::string& args : usage_errors) {
        const auto r = dembond(args);
        EXPECT_EQ(r.exit_code, 64) << "dembond " << args << ": " << r.output;
    }
    auto r = dembond("frobnicate x.toml");
    expect_contains(r.output, "unknown command \"frobnicate\"; the commands are: run, check, paper, lab, sweep, calibrate, bench");
    r = dembond("");
    expect_contains(r.output, "no command given; the commands are: run, check");
    EXPECT_FALSE(fs::exists("x.toml"));
}

TEST_F(Cli, HelpAndVersionExit0) {
    auto r = dembond("--help");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    expect_contains(r.output, "check");
    r = dembond("run --help");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    r = dembond("--version");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    // "dembond 0.1.0 (commit 0123456789ab, Release build, SIMD: ...)"
    expect_contains(r.output, "dembond 0.");
    expect_contains(r.output, "commit ");
    expect_contains(r.output, " build, SIMD: ");
    // the commit is the checkout's at build time, not at configure time (cmake/write_commit.cmake)
    const auto head = testing::run_command("git -C " + shell_quote(DEMBOND_SOURCE_DIR) + " rev-parse --short=12 HEAD 2>/dev/null");
    if (head.exit_code == 0 && head.output.size() >= 12) expect_contains(r.output, "commit " + head.output.substr(0, 12));
}

TEST_F(Cli, TheSameBadInputExits2InCheckAndRun) {
    // a random packing too dense to place (random sequential addition jams near 0.54 for many
    // equal disks): bad input, not a failed run (`run` exited 1 here, `check` 2)
    const std::string file = shell_quote(data_file("two_stage.toml").string()) +
                             " --set packing.solid_fraction=0.54 --set packing.count=2000 --set packing.radius=1e-3";
    const auto c = dembond("check " + file);
    EXPECT_EQ(c.exit_code, 2) << c.output;
    expect_contains(c.output, "packing: random packing: could not place disk");
    const auto r = dembond("run " + file + " --out " + shell_quote((dir_ / "o").string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "packing: random packing: could not place disk");
    for (const char* bad : {"bad_kn.toml", "missing_packing_file.toml", "bad_packing_file.toml", "dt_too_large.toml"}) {
        const std::string f = shell_quote(data_file(bad).string());
        EXPECT_EQ(dembond("check " + f).exit_code, 2) << bad;
        EXPECT_EQ(dembond("run " + f + " --out " + shell_quote((dir_ / bad).string())).exit_code, 2) << bad;
    }
}

TEST_F(Cli, ARunThatFailsExits1) {
    // the scenario is sound; the run diverges at its first step (test_robustness.cpp has the others)
    const auto r = dembond("run " + shell_quote(data_file("two_stage.toml").string()) + " --out " +
                           shell_quote((dir_ / "o").string()) + " --set 'stage.compact.gravity=[0, 1e300]'");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    expect_contains(r.output, "error: the run diverged at step 1");
}

TEST_F(Cli, NoNegativeZeroInTextOutputs) {
    // this run's series.csv and summary.json held -0 (e.g. "e12" while nothing sheared, "-0.0" in
    // the final values): a signed zero of the arithmetic, written as 0
    const fs::path out = dir_ / "run";
    const auto r = dembond("run " + shell_quote(data_file("two_stage.toml").string()) + " --out " +
                           shell_quote(out.string()) + " --set output.snapshots=false");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char* name : {"series.csv", "summary.json", "final_packing.csv", "breaks.csv"}) {
        const std::string text = testing::read_text(out / name);
        for (std::size_t at = text.find("-0"); at != std::string::npos; at = text.find("-0", at + 1)) {
            // "-0" as a whole number ("-0", "-0.0"), not "-0.25" or "1e-05"
            std::size_t end = at + 2;
            while (end < text.size() && (text[end] == '0' || text[end] == '.')) ++end;
            const bool whole = (at == 0 || std::string(",[: \n").find(text[at - 1]) != std::string::npos) &&
                               (end == text.size() || std::string(",]}\n ").find(text[end]) != std::string::npos);
            EXPECT_FALSE(whole) << name << " has a -0 at byte " << at << ": " << text.substr(at > 20 ? at - 20 : 0, 40);
        }
    }
}

// ---- a two-stage run and its outputs -------------------------------------------------------

TEST_F(Cli, TwoStageRunWritesTheDocumentedOutputs) {
    const fs::path out = dir_ / "run";
    const auto r = dembond("run " + shell_quote(data_file("two_stage.toml").string()) + " --out " + shell_quote(out.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    expect_contains(r.output, "two-stage: ok");

    // summary.json
    const nlohmann::json s = nlohmann::json::parse(testing::read_text(out / "summary.json"));
    EXPECT_EQ(s.at("status"), "ok");
    EXPECT_EQ(s.at("name"), "two-stage");
    EXPECT_EQ(s.at("disks"), 60);
    EXPECT_GT(s.at("bonds_initial").get<int>(), 0);
    EXPECT_EQ(s.at("steps"), 600);
    const double dt = s.at("dt").get<double>();
    EXPECT_NEAR(s.at("simulated_time").get<double>(), 600 * dt, 1e-12 * 600 * dt);
    ASSERT_EQ(s.at("stages").size(), 2u);
    EXPECT_EQ(s["stages"][0]["name"], "compact");
    EXPECT_EQ(s["stages"][1]["name"], "shear");
    for (int k = 0; k < 2; ++k) {
        EXPECT_EQ(s["stages"][k]["steps"], 300);
        EXPECT_EQ(s["stages"][k]["end_reason"], "steps");
    }
    for (const char* key : {"scenario", "parameters", "wall_seconds", "error"}) EXPECT_TRUE(s.contains(key)) << key;
    for (const char* key : {"p", "ke", "bonds_intact", "contacts", "vx_left"}) EXPECT_TRUE(s.at("final").contains(key)) << key;

    // series.csv: header, documented columns in the documented order, complete rows
    const testing::Csv csv = testing::read_csv(out / "series.csv");
    ASSERT_GE(csv.header.size(), 3u);
    EXPECT_EQ(csv.header[0], "step");
    EXPECT_EQ(csv.header[1], "time");
    EXPECT_EQ(csv.header[2], "stage");
    const std::vector<std::string> documented = {
        "ev",     "e11",        "e22",        "e12",       "gamma",     "p",          "p_contact",
        "p_bond", "s11",        "s22",        "s12",       "tau",       "volume",     "ke",
        "e_bond", "w_fracture", "w_surface",  "w_damping", "w_boundary", "bonds_intact", "bonds_broken",
        "clusters", "contacts", "vx_left",    "vy_left"};
    int previous = 2;
    for (const auto& name : documented) {
        const int c = csv.column(name);
        EXPECT_GT(c, previous) << name << " missing or out of the documented order";
        previous = std::max(previous, c);
    }
    EXPECT_TRUE(csv.ends_with_newline);
    // a row at step 0, then every 50 steps to 600 (the stage ends fall on rows)
    ASSERT_EQ(csv.rows.size(), 13u);
    for (std::size_t k = 0; k < csv.rows.size(); ++k) {
        ASSERT_EQ(csv.rows[k].size(), csv.header.size()) << "row " << k;
        const int step = std::stoi(csv.rows[k][0]);
        EXPECT_EQ(step, 50 * static_cast<int>(k));
        EXPECT_NEAR(std::stod(csv.rows[k][1]), step * dt, 1e-9 * (step + 1) * dt);
        EXPECT_EQ(csv.rows[k][2], step <= 300 ? "compact" : "shear") << "row " << k;
        for (std::size_t c = 3; c < csv.header.size(); ++c) {
            ASSERT_FALSE(csv.rows[k][c].empty()) << csv.header[c];
            EXPECT_TRUE(std::isfinite(std::stod(csv.rows[k][c]))) << csv.header[c] << " row " << k;
        }
    }
    // the strains are the integrals of the prescribed rates: ev = 2 * 5 /s * 300 dt after
    // the compaction; then e12 = 5 /s * 300 dt and gamma = 2 e12
    EXPECT_NEAR(csv.number(6, "ev"), 10.0 * 300 * dt, 1e-9);
    EXPECT_NEAR(csv.number(12, "e12"), 5.0 * 300 * dt, 1e-9);
    EXPECT_NEAR(csv.number(12, "gamma"), std::hypot(csv.number(12, "e11") - csv.number(12, "e22"), 2.0 * 5.0 * 300 * dt),
                1e-9);
    EXPECT_EQ(csv.number(0, "bonds_intact"), s.at("bonds_initial").get<double>());

    // breaks.csv: the header only (linear bonds of infinite strength)
    const testing::Csv breaks = testing::read_csv(out / "breaks.csv");
    EXPECT_EQ(breaks.header, (std::vector<std::string>{"step", "time", "i", "j", "x", "y", "mode"}));
    EXPECT_TRUE(breaks.rows.empty());

    // snapshots: the first frame, every 200 steps, and the last frame of each stage
    ASSERT_TRUE(fs::exists("/usr/bin/python3"));
    const auto v = testing::run_command("/usr/bin/python3 " + shell_quote(data_file("check_vtk.py").string()) + " " +
                                        shell_quote(out.string()) + " 60");
    ASSERT_EQ(v.exit_code, 0) << v.output;
    const nlohmann::json frames = nlohmann::json::parse(v.output);
    EXPECT_EQ(frames.at("frames"), 5);
    EXPECT_EQ(frames.at("steps"), (std::vector<int>{0, 200, 300, 400, 600}));
    EXPECT_EQ(frames.at("bonds")[0], s.at("bonds_initial"));
    EXPECT_GT(frames.at("lines")[0].get<int>(), frames.at("bonds")[0].get<int>())
        << "some bonds cross the periodic boundary: each is drawn as two halves";
    EXPECT_EQ(frames.at("format")[0], "binary");
    EXPECT_NEAR(frames.at("times")[4].get<double>(), 600 * dt, 1e-12);
}

TEST_F(Cli, AsciiSnapshotsHoldTheBinaryOnesValues) {
    // [output] vtk_format = "ascii": the same datasets as the default binary frames, every
    // value equal to Float32 precision (tests/data/check_vtk.py's comparison)
    const std::string file = shell_quote(data_file("two_stage.toml").string());
    for (const char* format : {"binary", "ascii"}) {
        const auto r = dembond("run " + file + " --out " + shell_quote((dir_ / format).string()) +
                               " --set 'output.vtk_format=\"" + format + "\"'");
        ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    const auto v = testing::run_command("/usr/bin/python3 " + shell_quote(data_file("check_vtk.py").string()) + " " +
                                        shell_quote((dir_ / "ascii").string()) + " 60 " +
                                        shell_quote((dir_ / "binary").string()));
    ASSERT_EQ(v.exit_code, 0) << v.output;
    EXPECT_EQ(nlohmann::json::parse(v.output).at("format")[0], "ascii");
    const auto bad = dembond("check " + file + " --set 'output.vtk_format=\"xml\"'");
    EXPECT_EQ(bad.exit_code, 2) << bad.output;
    expect_contains(bad.output, "output.vtk_format");
}

// `dembond bench biaxial-bonded --write-sample DIR` (bench/peers/esys-biaxial.py reads DIR):
// named in the bench's help, the result line the same as without it but for the clocks and the
// memory, the three files in DIR and nothing else; refused for the other problems.
TEST_F(Cli, BenchWriteSampleLeavesTheResultLineAlone) {
    auto r = dembond("bench --help");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    expect_contains(r.output, "--write-sample");
    const std::string args = "bench biaxial-bonded --disks 300 --steps 20 --warmup 5";
    auto last_json = [](const std::string& output) {
        const auto end = output.find_last_not_of('\n');
        const auto begin = output.rfind('\n', end);
        nlohmann::json j = nlohmann::json::parse(output.substr(begin == std::string::npos ? 0 : begin + 1));
        for (const char* clock : {"seconds", "cpu_seconds", "particle_steps_per_s", "particle_steps_per_cpu_s",
                                  "peak_rss_bytes", "bytes_per_particle", "setup_seconds"})
            j.erase(clock);
        return j;
    };
    const auto plain = dembond(args);
    ASSERT_EQ(plain.exit_code, 0) << plain.output;
    const fs::path sample = dir_ / "sample";
    const auto written = dembond(args + " --write-sample " + shell_quote(sample.string()));
    ASSERT_EQ(written.exit_code, 0) << written.output;
    const nlohmann::json a = last_json(plain.output), b = last_json(written.output);
    EXPECT_EQ(a.dump(), b.dump());
    EXPECT_EQ(a.at("particles"), 300);
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(sample)) names.insert(e.path().filename().string());
    EXPECT_EQ(names, (std::set<std::string>{"bonds.csv", "cell.csv", "disks.csv"}));
    EXPECT_EQ(testing::read_csv(sample / "disks.csv").rows.size(), 300u);
    EXPECT_EQ(testing::read_csv(sample / "cell.csv").rows.size(), 1u);
    EXPECT_GT(testing::read_csv(sample / "bonds.csv").rows.size(), 300u);  // about 2 bonds per disk

    const fs::path other = dir_ / "other";
    r = dembond("bench hex2d --cells 4 --steps 1 --write-sample " + shell_quote(other.string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "--write-sample: only for biaxial-bonded");
    EXPECT_FALSE(fs::exists(other));
}

TEST_F(Cli, SetOverridesTheRun) {
    const fs::path out = dir_ / "run";
    const auto r = dembond("run " + shell_quote(data_file("two_stage.toml").string()) + " --out " +
                           shell_quote(out.string()) + " --set stage.compact.steps=20 --set stage.1.steps=30 " +
                           "--set output.snapshots=false");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json s = nlohmann::json::parse(testing::read_text(out / "summary.json"));
    EXPECT_EQ(s["stages"][0]["steps"], 20);
    EXPECT_EQ(s["stages"][1]["steps"], 30);
    EXPECT_FALSE(fs::exists(out / "snapshots.pvd"));
    const auto overrides = s.at("parameters").at("overrides");
    EXPECT_EQ(overrides.size(), 3u);
}

// ---- Ctrl-C ------------------------------------------------------------------------------

TEST_F(Cli, InterruptLeavesCompleteFiles) {
    const fs::path out = dir_ / "run";
    const fs::path log = dir_ / "log.txt";
    const std::string bin = testing::dembond_binary(), file = data_file("long_run.toml").string();
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            ::dup2(fd, 1);
            ::dup2(fd, 2);
        }
        ::execl(bin.c_str(), bin.c_str(), "run", file.c_str(), "--out", out.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    // wait until the run is well under way (a few rows written), at most 30 s (sanitizers)
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    std::size_t rows = 0;
    while (elapsed() < 30.0) {
        if (fs::exists(out / "series.csv")) rows = testing::read_csv(out / "series.csv").rows.size();
        if (rows >= 5) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ASSERT_EQ(::kill(pid, SIGINT), 0);
    int status = 0;
    pid_t done = 0;
    while ((done = ::waitpid(pid, &status, WNOHANG)) == 0 && elapsed() < 60.0)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (done == 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        FAIL() << "dembond did not stop after SIGINT";
    }
    const std::string output = fs::exists(log) ? testing::read_text(log) : std::string();
    ASSERT_GE(rows, 5u) << "the run should have started: " << output;
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ": " << output;
    EXPECT_EQ(WEXITSTATUS(status), 130) << output;

    const nlohmann::json s = nlohmann::json::parse(testing::read_text(out / "summary.json"));
    EXPECT_EQ(s.at("status"), "interrupted");
    ASSERT_EQ(s.at("stages").size(), 1u);
    EXPECT_EQ(s["stages"][0]["end_reason"], "interrupted");
    const std::int64_t steps = s.at("steps").get<std::int64_t>();
    EXPECT_GT(steps, 0);
    EXPECT_LT(steps, 1000000000);

    const testing::Csv csv = testing::read_csv(out / "series.csv");
    EXPECT_TRUE(csv.ends_with_newline) << "the last row is complete";
    ASSERT_FALSE(csv.rows.empty());
    long long previous = -1;
    for (std::size_t k = 0; k < csv.rows.size(); ++k) {
        ASSERT_EQ(csv.rows[k].size(), csv.header.size()) << "row " << k;
        const long long step = std::stoll(csv.rows[k][0]);
        EXPECT_GT(step, previous) << "row " << k << ": one row per output step";
        previous = step;
    }
    EXPECT_EQ(previous, steps) << "the last row is the state at the interruption";
    // the snapshots are complete too
    const auto v = testing::run_command("/usr/bin/python3 " + shell_quote(data_file("check_vtk.py").string()) + " " +
                                        shell_quote(out.string()) + " 200");
    EXPECT_EQ(v.exit_code, 0) << v.output;
}

}  // namespace
}  // namespace dembond
