// Robustness of the CLI (docs/reliability.md): bad indices and environment values are errors
// with a message, not crashes; a diverging run stops at the step where it goes wrong with a
// message naming the disk and the quantity, exit 1 and summary.json "failed"; write errors
// are errors; the output folder is locked and cleaned; names are plain; inputs are regular
// files; signals stop the run cleanly.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <cmath>
#include <fcntl.h>
#include <thread>

#include "dembond/output.hpp"
#include "dembond/run.hpp"
#include "dembond/scenario.hpp"
#include "run/stage/health.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

namespace fs = std::filesystem;
using testing::data_file;
using testing::shell_quote;

testing::CommandResult dembond(const std::string& args, const std::string& env = "") {
    return testing::run_command(env + (env.empty() ? "" : " ") + shell_quote(testing::dembond_binary()) + " " + args);
}

void expect_contains(const std::string& text, const std::string& part) {
    EXPECT_NE(text.find(part), std::string::npos) << "'" << text << "' should contain '" << part << "'";
}

nlohmann::json read_summary(const fs::path& dir) { return nlohmann::json::parse(testing::read_text(dir / "summary.json")); }

/// No "*.tmp" left anywhere under dir.
void expect_no_tmp_files(const fs::path& dir) {
    if (!fs::exists(dir)) return;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        EXPECT_NE(e.path().extension(), ".tmp") << e.path() << " left behind";
}

class Robustness : public ::testing::Test {
protected:
    void SetUp() override { dir_ = testing::fresh_dir("robust"); }
    void TearDown() override { fs::remove_all(dir_); }
    std::string scenario() const { return shell_quote(data_file("two_stage.toml").string()); }
    std::string out(const std::string& name) const { return " --out " + shell_quote((dir_ / name).string()); }
    fs::path dir_;
};

// ---- 1. indices and the environment --------------------------------------------------------

TEST_F(Robustness, ProbeIndexPastTheDiskCountIsAnError) {
    // 60 disks: 60 and 99999 are past the end (99999 crashed the series sampler, 60 read past it)
    for (const char* probe : {"[0, 99999]", "[0, 60]", "[60, 0]"}) {
        const std::string set = std::string(" --set 'output.probe=") + probe + "'";
        for (const char* cmd : {"check ", "run "}) {
            const auto r = dembond(cmd + scenario() + set + (cmd[0] == 'r' ? out("o") : ""));
            EXPECT_EQ(r.exit_code, 2) << cmd << probe << ": " << r.output;
            expect_contains(r.output, "output.probe: disk index");
            expect_contains(r.output, "out of range: the packing has 60 disks");
        }
        EXPECT_FALSE(fs::exists(dir_ / "o" / "series.csv")) << "nothing ran";
    }
    // the last disk is a valid probe
    const auto r = dembond("check " + scenario() + " --set 'output.probe=[0, 59]'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(Robustness, ProbeIndexInTheFileNamesFileAndLine) {
    const fs::path file = dir_ / "probe.toml";
    std::string text = testing::read_text(data_file("two_stage.toml"));
    const auto at = text.find("[output]\n");
    ASSERT_NE(at, std::string::npos);
    text.insert(at + 9, "probe = [0, 99999]\n");
    testing::write_text(file, text);
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at) + 9, '\n'));
    const auto r = dembond("check " + shell_quote(file.string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, file.string() + ":" + std::to_string(line) + ": output.probe: disk index 99999 out of range");
}

TEST_F(Robustness, HugeOrFractionalIndicesAreRefusedBeforeTheCast) {
    // 1e20 was cast to int (undefined behaviour: "index -2147483648")
    struct Case {
        std::string set, expected;
    };
    const Case cases[] = {
        {"output.probe=[0, 1e20]", "output.probe: expected an array of numbers, each a number in [0, 2.14748e+09]"},
        {"output.probe=[0, 1.5]", "output.probe: expected whole disk indices, got 1.5"},
        {"output.probe=[0, inf]", "output.probe: expected an array of numbers"},
    };
    for (const Case& c : cases) {
        const auto r = dembond("check " + scenario() + " --set '" + c.set + "'");
        EXPECT_EQ(r.exit_code, 2) << c.set << ": " << r.output;
        expect_contains(r.output, c.expected);
        EXPECT_EQ(r.output.find("-2147483648"), std::string::npos) << r.output;
    }
    // a group's disks: the same checks, and the index against the packing
    const fs::path file = dir_ / "group.toml";
    for (const char* disks : {"[1e20]", "[60]"}) {
        testing::write_text(file, testing::read_text(data_file("two_stage.toml")) + "\n[[group]]\nname = \"g\"\ndisks = " +
                                      disks + "\n");
        const auto r = dembond("check " + shell_quote(file.string()));
        EXPECT_EQ(r.exit_code, 2) << disks << ": " << r.output;
        expect_contains(r.output, file.string() + ":");
        expect_contains(r.output, "disks");
        EXPECT_EQ(r.output.find("-2147483648"), std::string::npos) << r.output;
    }
}

TEST_F(Robustness, ThreadsFromTheEnvironmentAreChecked) {
    for (const char* value : {"100000", "0", "-3", "two", "4x"}) {
        for (const char* cmd : {"check ", "run "}) {
            const auto r = dembond(cmd + scenario() + (cmd[0] == 'r' ? out("o") : ""),
                                   std::string("DEMBOND_THREADS=") + value);
            EXPECT_NE(r.exit_code, 0) << value << ": " << r.output;
            EXPECT_LT(r.exit_code, 128) << value << " crashed: " << r.output;
            expect_contains(r.output, std::string("DEMBOND_THREADS=") + value + ": expected an integer in [1, 256]");
        }
    }
    const auto r = dembond("check " + scenario(), "DEMBOND_THREADS=2");
    EXPECT_EQ(r.exit_code, 0) << r.output;
}

// ---- 2. blow-up detection -------------------------------------------------------------------

/// A run that must fail with exit 1, a message, and summary.json "failed" with the same message.
void expect_diverged(const testing::CommandResult& r, const fs::path& dir, const std::string& part) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    expect_contains(r.output, "error: the run diverged at step ");
    expect_contains(r.output, part);
    const auto s = read_summary(dir);
    EXPECT_EQ(s["status"], "failed");
    const std::string error = s["error"];
    expect_contains(r.output, error);
    expect_contains(error, part);
    expect_no_tmp_files(dir);
}

TEST_F(Robustness, HugeGravityStopsAtTheFirstStep) {
    const auto r = dembond("run " + scenario() + out("o") + " --set 'stage.compact.gravity=[0, 1e300]'");
    expect_diverged(r, dir_ / "o", "disk ");
    expect_contains(r.output, "at step 1 ");
    expect_contains(r.output, "of its radius in one step");
}

TEST_F(Robustness, HugeBondStiffnessIsCaughtInTheSeriesOrTheStep) {
    // the stable step shrinks with kn, so the state stays finite for a while; the energies in
    // the series row are what goes first (w_damping = nan, ke = inf)
    const auto r = dembond("run " + scenario() + out("o") + " --set bonding.kn=1e300");
    expect_diverged(r, dir_ / "o", "not finite");
}

TEST_F(Robustness, TrentBondWithHugeModulusIsCaught) {
    const auto r = dembond("run " + scenario() + out("o") + " --set bonding.model=trent --set bonding.E=1e300");
    expect_diverged(r, dir_ / "o", "");
}

TEST_F(Robustness, DiskGivenAHugeVelocity) {
    const fs::path file = dir_ / "fast.toml";
    testing::write_text(file, testing::read_text(data_file("two_stage.toml")) +
                                  "\n[[stage.prescribed]]\ngroup = \"g\"\nvelocity = [1e300, 0]\n"
                                  "\n[[group]]\nname = \"g\"\ndisks = [7]\n");
    const auto r = dembond("run " + shell_quote(file.string()) + out("o"));
    expect_diverged(r, dir_ / "o", "disk 7: ");
}

TEST_F(Robustness, TimeStepFarAboveTheStableOneIsCaught) {
    // ten times the stable step (1.6432e-6 s), forced: the undamped sample blows up within a
    // few steps and the per-step displacement check stops it long before anything is infinite
    const auto r = dembond("run " + scenario() + out("o") +
                           " --set time.dt=1.6432e-5 --set time.force=true --set stage.compact.local_damping=0"
                           " --set stage.shear.local_damping=0");
    expect_diverged(r, dir_ / "o", "of its radius in one step");
    const auto csv = testing::read_csv(dir_ / "o" / "series.csv");
    for (std::size_t k = 0; k < csv.rows.size(); ++k) EXPECT_TRUE(std::isfinite(csv.number(k, "ke"))) << k;
}

TEST_F(Robustness, WallDrivenThroughTheSampleIsCaught) {
    // it ended "ok" with p = 2e303 Pa (the sample's volume, between walls that had crossed,
    // clamped to 1e-300 m^2), ke = 4e7 J/m and spins of 32 rad per step: the displacement
    // check alone did not see it; the walls' check stops it when they cross, before any row
    // with such a stress
    const auto r = dembond("run " + shell_quote(data_file("wall_through.toml").string()) + out("o"));
    expect_diverged(r, dir_ / "o", "the walls bottom and top have crossed");
    const auto csv = testing::read_csv(dir_ / "o" / "series.csv");
    for (std::size_t k = 0; k < csv.rows.size(); ++k) EXPECT_LT(std::abs(csv.number(k, "p")), 1e30) << k;
}

// `check` said "ok: ... stable time step 0 s" (exit 0) for values whose mass or stiffness
// is beyond double precision, and `run` then failed; both refuse them now, before anything runs.
TEST_F(Robustness, CheckRefusesWhatTheRunCannotStep) {
    for (const char* set : {"material.kn=1e308", "packing.radius=1e-300", "material.density=1e-300"}) {
        for (const char* cmd : {"check ", "run "}) {
            const auto r = dembond(std::string(cmd) + scenario() + " --set " + set + (cmd[0] == 'r' ? out("o") : ""));
            EXPECT_EQ(r.exit_code, 2) << cmd << set << ": " << r.output;
            expect_contains(r.output, "two_stage.toml: the stable time step is 0 s");
        }
        EXPECT_FALSE(fs::exists(dir_ / "o" / "series.csv")) << set << ": nothing ran";
    }
}

TEST_F(Robustness, TheDefaultStepDoesNotTripTheChecks) {
    const auto r = dembond("run " + scenario() + out("o") + " --set stage.compact.local_damping=0 --set stage.shear.local_damping=0");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(read_summary(dir_ / "o")["status"], "ok");
}

TEST(HealthMonitor, NamesTheDiskTheQuantityAndTheValue) {
    World w = testing::make_world(Cell::rectangle(1.0, 1.0, false, false));
    w.dt = 1e-3;
    for (int k = 0; k < 5; ++k) testing::add_disk(w, {0.1 + 0.2 * k, 0.5}, 0.05);
    const HealthMonitor h(w);
    h.check_step(w);  // at rest: fine
    auto message = [&](World& bad) -> std::string {
        try {
            h.check_step(bad);
        } catch (const RunDiverged& e) {
            return e.what();
        }
        return "";
    };
    {
        World b = w;
        b.disks.force[3].y = NAN;
        expect_contains(message(b), "disk 3: force.y = nan (not finite)");
    }
    {
        World b = w;
        b.disks.moment[2] = INFINITY;
        expect_contains(message(b), "disk 2: moment = inf (not finite)");
    }
    {
        World b = w;
        b.disks.velocity[4] = {30.0, 0.0};  // 0.03 m in one step, 0.6 of the radius
        expect_contains(message(b), "disk 4: moved 0.6 of its radius in one step");
        b.disks.velocity[4] = {20.0, 0.0};  // 0.4 of the radius: fine
        EXPECT_EQ(message(b), "");
    }
    {
        // a disk spinning 0.6 rad per step: its rim moves 0.6 of its radius (32 rad per step
        // once ran on to "ok"); 0.4 is fine
        World b = w;
        b.disks.omega[2] = 600.0;
        expect_contains(message(b), "disk 2: its rim moved 0.6 of its radius in one step: it spins 0.6 rad per step");
        b.disks.omega[2] = -400.0;
        EXPECT_EQ(message(b), "");
    }
    {
        // a force whose one step moves the disk 0.6 of its radius (dt^2 F / m): an overlap of
        // many radii, as when a wall is driven through the sample (p = 2e303 Pa ended "ok")
        World b = w;
        const double mass = 1.0 / b.disks.inv_mass[1];
        b.disks.force[1] = {0.0, -0.6 * 0.05 * mass / (w.dt * w.dt)};
        expect_contains(message(b), "disk 1: its force alone moves it 0.6 of its radius in one step");
        b.disks.force[1] = {0.4 * 0.05 * mass / (w.dt * w.dt), 0.0};
        EXPECT_EQ(message(b), "");
        b.disks.force[1] = {1e300, 1e300};  // finite, its square is not: still caught
        expect_contains(message(b), "disk 1: its force alone moves it");
        const double inertia = 1.0 / b.disks.inv_inertia[0];
        b = w;
        b.disks.moment[0] = 0.6 * inertia / (w.dt * w.dt);
        expect_contains(message(b), "disk 0: its moment alone turns its rim 0.6 of its radius in one step");
    }
    {
        World b = w;
        Wall bottom, top;
        bottom.name = "bottom", bottom.point = {0.0, 0.0}, bottom.normal = {0.0, 1.0};
        top.name = "top", top.point = {0.0, 1.0}, top.normal = {0.0, -1.0};
        b.walls = {bottom, top};
        EXPECT_EQ(message(b), "");
        b.walls[1].point.y = -0.01;  // driven through the sample, past the bottom wall
        expect_contains(message(b), "the walls bottom and top have crossed: the gap between them is -0.01 m");
        b.walls[1].active = false;
        EXPECT_EQ(message(b), "");
    }
    {
        World b = w;
        b.disks.position[1].x = 5000.0;  // the packing spans 1 m: far outside the open domain
        expect_contains(message(b), "disk 1: position.x = 5000 m left the domain");
    }
    {
        World p = testing::make_world(Cell::rectangle(1.0, 1.0, true, true));
        p.dt = 1e-3;
        testing::add_disk(p, {0.5, 0.5}, 0.05);
        const HealthMonitor hp(p);
        p.disks.position[0].x = 5000.0;  // no bound along a periodic axis
        EXPECT_NO_THROW(hp.check_step(p));
    }
    const std::vector<std::string> names = {"p", "ke", "w_damping", "e_bond"};
    EXPECT_NO_THROW(h.check_row(w, names, {NAN, 1.0, 2.0, 3.0})) << "only energies are checked";
    EXPECT_THROW(h.check_row(w, names, {0.0, 1.0, NAN, 3.0}), RunDiverged);
    EXPECT_THROW(h.check_row(w, names, {0.0, INFINITY, 0.0, 3.0}), RunDiverged);
}

// ---- 3. write errors ------------------------------------------------------------------------
// /dev/full fails every write with ENOSPC, and RLIMIT_FSIZE of 0 every growth of a file with
// EFBIG: each stands for a full disk, without root or a mount. (A link to /dev/full planted
// where dembond writes did too, until dembond stopped writing through links.)

bool have_dev_full() { return fs::exists("/dev/full"); }

/// While it lives, no file of this process may grow (RLIMIT_FSIZE 0, SIGXFSZ ignored: a write
/// fails with EFBIG), as on a full disk; the limit and the handler are put back after.
class NoFileGrowth {
public:
    NoFileGrowth() {
        ok_ = ::getrlimit(RLIMIT_FSIZE, &old_) == 0;
        rlimit none = old_;
        none.rlim_cur = 0;
        handler_ = std::signal(SIGXFSZ, SIG_IGN);
        ok_ = ok_ && ::setrlimit(RLIMIT_FSIZE, &none) == 0;
    }
    ~NoFileGrowth() {
        ::setrlimit(RLIMIT_FSIZE, &old_);
        std::signal(SIGXFSZ, handler_);
    }
    bool ok() const { return ok_; }

private:
    rlimit old_{};
    void (*handler_)(int) = nullptr;
    bool ok_ = false;
};

TEST(Writers, FailuresAreErrorsAndLeaveNoTemporaryFile) {
    const fs::path dir = testing::fresh_dir("writers");
    // the target is a non-empty folder: the rename fails
    fs::create_directories(dir / "busy" / "x");
    try {
        write_file_atomically(dir / "busy", "text");
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        expect_contains(e.what(), "cannot write " + (dir / "busy").string() + ": ");
    }
    EXPECT_FALSE(fs::exists(dir / "busy.tmp"));
    // a folder that does not exist
    EXPECT_THROW(write_file_atomically(dir / "nowhere" / "f.json", "text"), std::runtime_error);
    // a link at the .tmp is not written through (the file it points to, outside, is kept)
    testing::write_text(dir / "outside.txt", "precious");
    fs::create_symlink(dir / "outside.txt", dir / "full.json.tmp");
    try {
        write_file_atomically(dir / "full.json", "text");
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        expect_contains(e.what(), "cannot write " + (dir / "full.json").string() + ": it is a symbolic link");
    }
    EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "full.json.tmp"))) << "the .tmp is removed";
    EXPECT_FALSE(fs::exists(dir / "full.json"));
    EXPECT_EQ(testing::read_text(dir / "outside.txt"), "precious");
    {
        // no file may grow, as on a full disk: the write itself fails
        std::string error;
        {
            const NoFileGrowth full;
            ASSERT_TRUE(full.ok());
            try {
                write_file_atomically(dir / "big.json", "text");
            } catch (const std::runtime_error& e) {
                error = e.what();
            }
        }
        expect_contains(error, "cannot write " + (dir / "big.json").string() + ": File too large");
        EXPECT_FALSE(fs::exists(dir / "big.json.tmp"));
        EXPECT_FALSE(fs::exists(dir / "big.json"));
    }
    if (have_dev_full()) {
        try {
            CsvWriter csv("/dev/full", {"a", "b"});  // the header row is written and flushed at once
            ADD_FAILURE() << "no error";
        } catch (const std::runtime_error& e) {
            expect_contains(e.what(), "cannot write /dev/full: No space left on device");
        }
    }
    fs::remove_all(dir);
}

TEST_F(Robustness, WriteErrorMidRunIsAnErrorAndSummarySaysFailed) {
    // the second snapshot frame cannot be written (a folder where its .tmp goes; this was a
    // link to /dev/full, which dembond no longer writes through): the run stops, summary.json
    // says why
    const fs::path o = dir_ / "o";
    fs::create_directories(o / "snapshots" / "frame_00001.vtp.tmp");
    const auto r = dembond("run " + scenario() + " --out " + shell_quote(o.string()));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    const std::string expected = "cannot write " + (o / "snapshots" / "frame_00001.vtp").string() + ": Is a directory";
    expect_contains(r.output, "error: " + expected);
    const auto s = read_summary(o);
    EXPECT_EQ(s["status"], "failed");
    EXPECT_EQ(s["error"], expected);
    expect_no_tmp_files(o);
    EXPECT_TRUE(fs::exists(o / "snapshots" / "frame_00000.vtp"));
}

// With 4 KB left on the disk the command's own check of the folder passed, the lock file took
// the last block, and the run's second check threw out of run_scenario: an uncaught
// std::runtime_error, exit 134. A folder that cannot be written is refused with exit 2 and
// the system's reason, wherever the check fails. No file may grow here (the limit of
// RLIMIT_FSIZE, with SIGXFSZ ignored: a write fails with EFBIG), which stands for a full disk.
TEST_F(Robustness, OutputFolderThatCannotBeWrittenIsRefusedWithTheReason) {
    const fs::path o = dir_ / "o";
    const auto r = dembond("run " + scenario() + " --out " + shell_quote(o.string()), "trap '' XFSZ; ulimit -f 0;");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "error: cannot write into the output folder " + o.string() + ": File too large");
    // the run's own check, after the command's (run_scenario is what `dembond run` calls)
    const Scenario s = load_scenario(data_file("two_stage.toml"));
    RunOptions options;
    options.out_dir = dir_ / "lib";
    fs::create_directories(options.out_dir);
    RunResult result;
    std::string thrown;
    {
        const NoFileGrowth full;
        ASSERT_TRUE(full.ok());
        try {
            result = run_scenario(s, options);
        } catch (const std::exception& e) {
            thrown = e.what();
        }
    }
    EXPECT_EQ(thrown, "") << "run_scenario threw";
    EXPECT_EQ(result.status, "failed");
    EXPECT_TRUE(result.folder_refused);
    expect_contains(result.error, "cannot write into the output folder " + options.out_dir.string() + ": File too large");
    EXPECT_FALSE(fs::exists(options.out_dir / "series.csv"));
}

TEST_F(Robustness, SummaryThatCannotBeWrittenIsAnErrorNotAnAbort) {
    const fs::path o = dir_ / "o";
    fs::create_directories(o / "summary.json.tmp");  // was a link to /dev/full
    const auto r = dembond("run " + scenario() + " --out " + shell_quote(o.string()));
    EXPECT_EQ(r.exit_code, 1) << r.output;  // was SIGABRT (134)
    expect_contains(r.output, "error: cannot write " + (o / "summary.json").string() + ": Is a directory");
    expect_no_tmp_files(o);
    EXPECT_FALSE(fs::exists(o / "summary.json"));
}

// A link at DIR/series.csv, DIR/breaks.csv or DIR/.dembond.lock was written through: the
// file it pointed to, outside the folder, was overwritten. Those are refused now; a link at
// a file written through a rename (summary.json, final_packing.csv) is replaced, itself.
TEST_F(Robustness, LinksInTheOutputFolderAreNotWrittenThrough) {
    const fs::path victim = dir_ / "outside.txt";
    testing::write_text(victim, "precious");
    for (const char* name : {"series.csv", "breaks.csv", ".dembond.lock", "summary.json", "final_packing.csv"}) {
        const fs::path o = dir_ / (std::string("o-") + name);
        fs::create_directories(o);
        fs::create_symlink(victim, o / name);
        const auto r = dembond("run " + scenario() + " --out " + shell_quote(o.string()));
        EXPECT_EQ(testing::read_text(victim), "precious") << name << " was written through";
        const std::string n = name;
        if (n == "summary.json" || n == "final_packing.csv") {
            EXPECT_EQ(r.exit_code, 0) << name << ": " << r.output;
            EXPECT_FALSE(fs::is_symlink(o / name)) << name << ": the link is replaced by the file";
            continue;
        }
        EXPECT_EQ(r.exit_code, n == ".dembond.lock" ? 2 : 1) << name << ": " << r.output;
        expect_contains(r.output, (o / name).string() + ": it is a symbolic link: dembond does not write through a link");
        EXPECT_TRUE(fs::is_symlink(o / name)) << name << ": the user's link is left alone";
    }
}

// ---- 4. the output folder ---------------------------------------------------------------------

/// `dembond run FILE --out DIR [extra...]` in the background, its output in a log file.
class Background {
public:
    Background(const fs::path& file, const fs::path& out, const fs::path& log, std::vector<std::string> extra = {})
        : log_(log), t0_(std::chrono::steady_clock::now()) {
        const std::string bin = testing::dembond_binary();
        std::vector<std::string> args = {bin, "run", file.string(), "--out", out.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        pid_ = fork();
        if (pid_ == 0) {
            const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd >= 0) {
                ::dup2(fd, 1);
                ::dup2(fd, 2);
            }
            std::vector<char*> argv;
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(bin.c_str(), argv.data());
            ::_exit(127);
        }
    }
    ~Background() {
        if (pid_ > 0 && !done_) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
    }
    double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
    /// Waits (at most 30 s) until series.csv in `out` has `rows` rows.
    bool wait_rows(const fs::path& out, std::size_t rows) const {
        while (elapsed() < 30.0) {
            if (fs::exists(out / "series.csv") && testing::read_csv(out / "series.csv").rows.size() >= rows) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return false;
    }
    void signal(int sig) const { ::kill(pid_, sig); }
    /// Waits at most `seconds` for the exit; the exit code, 128 + signal, or -1 if still running.
    int wait(double seconds) {
        const double until = elapsed() + seconds;
        int status = 0;
        while (elapsed() < until) {
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                done_ = true;
                return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return -1;
    }
    std::string output() const { return fs::exists(log_) ? testing::read_text(log_) : std::string(); }
    pid_t pid() const { return pid_; }

private:
    fs::path log_;
    std::chrono::steady_clock::time_point t0_;
    pid_t pid_ = -1;
    bool done_ = false;
};

TEST_F(Robustness, ASecondRunIntoAFolderInUseIsRefused) {
    const fs::path o = dir_ / "o";
    Background first(data_file("long_run.toml"), o, dir_ / "log.txt");
    ASSERT_TRUE(first.wait_rows(o, 2)) << first.output();
    const std::string before = testing::read_text(o / "summary.json");
    const auto r = dembond("run " + scenario() + " --out " + shell_quote(o.string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "error: the output folder " + o.string() + " is in use by another dembond run (process " +
                                  std::to_string(first.pid()) + ")");
    EXPECT_EQ(read_summary(o)["status"], "running") << "the running run's files are left alone";
    EXPECT_EQ(read_summary(o)["name"], "long-run");
    first.signal(SIGINT);
    EXPECT_EQ(first.wait(60.0), 130) << first.output();
    // the lock went with the process: the folder can be used again
    const auto again = dembond("run " + scenario() + " --out " + shell_quote(o.string()));
    EXPECT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(read_summary(o)["name"], "two-stage");
}

TEST_F(Robustness, ANewRunRemovesTheEarlierRunsOutputsOnly) {
    const fs::path o = dir_ / "o";
    auto r = dembond("run " + scenario() + " --out " + shell_quote(o.string()) +
                     " --set output.snapshot_every=50 --set output.cluster_report=shear");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_TRUE(fs::exists(o / "snapshots" / "frame_00012.vtp"));
    ASSERT_TRUE(fs::exists(o / "clusters.csv"));
    testing::write_text(o / "notes.txt", "mine");
    testing::write_text(o / "snapshots" / "frame_notes.txt", "mine too");
    r = dembond("run " + scenario() + " --out " + shell_quote(o.string()) + " --set output.snapshots=false");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_FALSE(fs::exists(o / "snapshots" / "frame_00000.vtp")) << "no stale frames";
    EXPECT_FALSE(fs::exists(o / "snapshots.pvd"));
    EXPECT_FALSE(fs::exists(o / "clusters.csv"));
    EXPECT_TRUE(fs::exists(o / "series.csv"));
    EXPECT_TRUE(fs::exists(o / "notes.txt")) << "not dembond's: kept";
    EXPECT_TRUE(fs::exists(o / "snapshots" / "frame_notes.txt")) << "not dembond's: kept";
    // without other files the snapshots folder goes too
    fs::remove(o / "snapshots" / "frame_notes.txt");
    r = dembond("run " + scenario() + " --out " + shell_quote(o.string()) + " --set output.snapshot_every=100");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = dembond("run " + scenario() + " --out " + shell_quote(o.string()) + " --set output.snapshots=false");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_FALSE(fs::exists(o / "snapshots"));
}

// `[output] cluster_file = "series.csv"` replaced the run's series with the cluster table,
// exit 0. Each name a run owns in its folder is refused by check and run, before anything runs.
TEST_F(Robustness, ClusterFileMayNotTakeANameTheRunOwns) {
    const fs::path o = dir_ / "o";
    for (const char* name : {"series.csv", "breaks.csv", ".dembond.lock", "summary.json", "final_packing.csv",
                             "properties.json", "checkpoint.bin", "snapshots.pvd", "snapshots", "series.csv.tmp", "sweep.csv",
                             ".", ".."}) {
        const std::string set = " --set " + shell_quote(std::string("output.cluster_file=\"") + name + "\"");
        for (const char* cmd : {"check ", "run "}) {
            const auto r = dembond(cmd + scenario() + set + (cmd[0] == 'r' ? " --out " + shell_quote(o.string()) : ""));
            EXPECT_EQ(r.exit_code, 2) << cmd << name << ": " << r.output;
            expect_contains(r.output, "output.cluster_file: ");
        }
        EXPECT_FALSE(fs::exists(o / "series.csv")) << name << ": nothing ran";
    }
    const auto r = dembond("check " + scenario() + " --set 'output.cluster_file=\"breaks.csv\"'");
    expect_contains(r.output, "\"breaks.csv\" is one of the files dembond writes into the output folder");
    EXPECT_TRUE(is_reserved_output_name("summary.json.tmp"));
    EXPECT_FALSE(is_reserved_output_name("clusters.csv"));
    EXPECT_FALSE(is_reserved_output_name("my_series.csv"));
}

// ---- 5. names and processes -------------------------------------------------------------------

TEST_F(Robustness, NamesThatBecomeFoldersArePlain) {
    for (const char* name : {"", "/tmp/x", "../up", "a/b", ".."}) {
        const auto r = dembond("check " + scenario() + " --set 'name=\"" + name + "\"'");
        EXPECT_EQ(r.exit_code, 2) << name << ": " << r.output;
        expect_contains(r.output, "name: expected a plain name");
    }
    // in the file: file and line
    const fs::path file = dir_ / "named.toml";
    std::string text = testing::read_text(data_file("two_stage.toml"));
    text.replace(text.find("name = \"two-stage\""), 18, "name = \"../escape\"");
    testing::write_text(file, text);
    auto r = dembond("check " + shell_quote(file.string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, file.string() + ":4: name: expected a plain name");
    // a sweep's labels become sub-folders
    const fs::path sweep = dir_ / "sweep.toml";
    testing::write_text(sweep, testing::read_text(data_file("two_stage.toml")) +
                                   "\n[experiment]\nkind = \"sweep\"\nkey = \"material.friction\"\nvalues = [0.1, 0.2]\n"
                                   "labels = [\"low\", \"../../high\"]\n");
    r = dembond("check " + shell_quote(sweep.string()));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "experiment.labels: expected a plain name");
    expect_contains(r.output, "../../high");
}

// From the minor list: `--set material.bogus=5` named the scenario's line 1, not the
// override; `--out ''` fell back to out/NAME without a word; a control character from a TOML
// escape (NUL included) reached the folder name and cut the messages that printed it.
TEST_F(Robustness, OverridesEmptyFoldersAndControlCharactersAreNamed) {
    auto r = dembond("check " + scenario() + " --set material.bogus=5");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    expect_contains(r.output, "error: --set material.bogus=5: material.bogus: unknown key");
    r = dembond("run " + scenario() + " --out ''");
    EXPECT_EQ(r.exit_code, 64) << r.output;
    expect_contains(r.output, "--out: an empty folder name");
    for (const char* escape : {"\\u0000", "\\u0001", "\\n", "\\u007f"}) {
        r = dembond("check " + scenario() + " --set 'name=\"a" + escape + "b\"'");
        EXPECT_EQ(r.exit_code, 2) << escape << ": " << r.output;
        expect_contains(r.output, "name: expected a plain name");
        expect_contains(r.output, "it contains a control character");
    }
    expect_contains(r.output, "got \"a\\x7Fb\"");
}

TEST_F(Robustness, PaperOutputFolderIsNotInterpretedByAShell) {
    // the report was started through std::system with the folder in single quotes
    const fs::path pwned = dir_ / "pwned";
    const std::string out = (dir_ / "x").string() + "'; touch " + pwned.string() + "; echo '";
    const auto r = dembond("paper --only bond-stiffness --out " + shell_quote(out));
    EXPECT_LT(r.exit_code, 128) << r.output;
    EXPECT_FALSE(fs::exists(pwned)) << "a shell ran the folder name: " << r.output;
    EXPECT_TRUE(fs::exists(fs::path(out) / "bond-stiffness" / "summary.json")) << r.output;
}

TEST_F(Robustness, PaperOutputFolderStartingWithADashIsAFolderNotAnOption) {
    // `--out --help` reached the report script as its option: it printed its usage and
    // exited 0, with no index.html, and paper exited 0
    const auto r = testing::run_command("cd " + shell_quote(dir_.string()) + " && " +
                                        shell_quote(testing::dembond_binary()) + " paper --only bond-stiffness --out --help");
    EXPECT_EQ(r.output.find("usage:"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(dir_ / "--help" / "bond-stiffness" / "summary.json")) << r.output;
    // exit 0 only with the page (the report needs matplotlib; without it paper exits 1)
    if (r.exit_code == 0) EXPECT_TRUE(fs::exists(dir_ / "--help" / "index.html")) << r.output;
    else expect_contains(r.output, "error: the report could not be made");
}

// ---- 6. input files ----------------------------------------------------------------------------

TEST_F(Robustness, NonFiniteNumbersAreRefusedForPhysicalKeys) {
    for (const char* key : {"material.kn", "material.density", "bonding.E", "bonding.T", "packing.radius",
                            "stage.compact.cell.rate_xx", "stage.compact.duration"}) {
        for (const char* value : {"inf", "-inf", "nan"}) {
            const auto r = dembond("check " + scenario() + " --set " + key + "=" + value);
            EXPECT_EQ(r.exit_code, 2) << key << "=" << value << ": " << r.output;
            expect_contains(r.output, "expected a number");
        }
    }
    // an unbounded side of a region stays allowed
    const auto r = dembond("check " + scenario() + " --set region.left.ymax=inf");
    EXPECT_EQ(r.exit_code, 0) << r.output;
}

// ---- 7. signals ----------------------------------------------------------------------------------

TEST_F(Robustness, HangupStopsTheRunCleanly) {
    const fs::path o = dir_ / "o";
    Background run(data_file("long_run.toml"), o, dir_ / "log.txt");
    ASSERT_TRUE(run.wait_rows(o, 3)) << run.output();
    run.signal(SIGHUP);
    EXPECT_EQ(run.wait(60.0), 130) << run.output();
    const auto s = read_summary(o);
    EXPECT_EQ(s["status"], "interrupted");
    EXPECT_EQ(s["stages"][0]["end_reason"], "interrupted");
    EXPECT_TRUE(testing::read_csv(o / "series.csv").ends_with_newline);
    expect_no_tmp_files(o);
}

TEST_F(Robustness, SecondInterruptExitsAtOnce) {
    const fs::path o = dir_ / "o";
    Background run(data_file("long_run.toml"), o, dir_ / "log.txt");
    ASSERT_TRUE(run.wait_rows(o, 3)) << run.output();
    run.signal(SIGINT);
    run.signal(SIGINT);
    EXPECT_EQ(run.wait(60.0), 130) << "Ctrl-C's status, not a crash: " << run.output();
}

}  // namespace
}  // namespace dembond
