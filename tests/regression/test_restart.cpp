// Exact checkpoint and restart (docs/reliability.md, include/dembond/checkpoint.hpp): a run
// killed with SIGKILL at random moments and resumed with `--resume` (again and again, with
// one or two threads) writes series.csv, breaks.csv, every snapshot frame, snapshots.pvd and
// final_packing.csv byte for byte as the run that was never interrupted (which itself wrote
// no checkpoint); SIGINT with a checkpoint is resumed exactly too; a checkpoint of another
// scenario, another version or a damaged one is refused with exit 2 and touches nothing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <random>
#include <thread>

#include "dembond/checkpoint.hpp"
#include "dembond/world.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

namespace fs = std::filesystem;
using testing::data_file;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Starts `dembond ARGS...` with its output in `log`; returns its process id.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
    const std::string bin = testing::dembond_binary();
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd >= 0) {
            ::dup2(fd, 1);
            ::dup2(fd, 2);
        }
        std::vector<char*> argv{const_cast<char*>(bin.c_str())};
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(bin.c_str(), argv.data());
        ::_exit(127);
    }
    return pid;
}

/// Waits for the process; its exit status, or 128 + signal.
int finish(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run(const std::vector<std::string>& args, const fs::path& log) { return finish(start(args, log)); }

/// The files that must be identical: the CSVs, the collection and every frame.
std::vector<std::string> compared_files(const fs::path& dir) {
    std::vector<std::string> names = {"series.csv", "breaks.csv", "snapshots.pvd", "final_packing.csv"};
    for (const auto& e : fs::directory_iterator(dir / "snapshots")) names.push_back("snapshots/" + e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

void expect_same_files(const fs::path& expected, const fs::path& got, const std::string& what) {
    const auto names = compared_files(expected);
    EXPECT_EQ(names, compared_files(got)) << what;
    for (const std::string& n : names) {
        if (!fs::exists(got / n)) continue;
        EXPECT_TRUE(testing::read_text(expected / n) == testing::read_text(got / n)) << what << ": " << n << " differs";
    }
}

class Restart : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        // the reference: never interrupted, and without checkpoints (writing them changes nothing)
        base_ = testing::fresh_dir("restart-base");
        const int rc = run({"run", scenario(), "--out", (base_ / "run").string(), "--set", "output.checkpoint_every=0"},
                           base_ / "log.txt");
        ASSERT_EQ(rc, 0) << testing::read_text(base_ / "log.txt");
        ASSERT_FALSE(fs::exists(base_ / "run" / kCheckpointFile));
        ASSERT_GT(testing::read_csv(base_ / "run" / "breaks.csv").rows.size(), 20u) << "bonds should break";
    }
    static void TearDownTestSuite() { fs::remove_all(base_); }
    void SetUp() override { dir_ = testing::fresh_dir("restart"); }
    void TearDown() override {
        if (!HasFailure()) fs::remove_all(dir_);
    }
    static std::string scenario() { return data_file("restart.toml").string(); }
    fs::path reference() const { return base_ / "run"; }
    std::string log_text() const { return fs::exists(dir_ / "log.txt") ? testing::read_text(dir_ / "log.txt") : ""; }

    static inline fs::path base_;
    fs::path dir_;
};

TEST_F(Restart, KilledAtRandomMomentsAndResumedGivesTheSameBytes) {
    std::random_device device;
    const unsigned seed = device();
    std::mt19937 rng(seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    int from_checkpoint = 0;  // resumes that found a checkpoint (the others start over)
    // 4 trials, and more (up to 16) until one kill has come after a checkpoint: a run takes a
    // fraction of a second, so on a fast or a busy machine 4 trials may all finish before it
    for (int trial = 0; trial < 4 || (from_checkpoint == 0 && trial < 16); ++trial) {
        const fs::path out = dir_ / ("run" + std::to_string(trial));
        // threads: the killed run and each resumed one draw 1 or 2 (the bits are the same)
        auto threads = [&] { return std::to_string(1 + rng() % 2); };
        std::vector<std::string> args = {"run", scenario(), "--out", out.string(), "--threads", threads()};
        int kills = 0, rc = -1;
        const auto t0 = Clock::now();
        while (seconds_since(t0) < 120.0) {
            const pid_t pid = start(args, dir_ / "log.txt");
            // kill it once a checkpoint is there (or at once, for a kill before the first), then
            // after a random delay
            const bool wait_for_checkpoint = rng() % 4 != 0;
            const auto t1 = Clock::now();
            while (wait_for_checkpoint && !fs::exists(out / kCheckpointFile) && seconds_since(t1) < 30.0 &&
                   ::waitpid(pid, nullptr, WNOHANG) == 0)
                std::this_thread::sleep_for(std::chrono::microseconds(500));
            std::this_thread::sleep_for(std::chrono::microseconds(rng() % 300000));
            if (kills < 3) {
                ::kill(pid, SIGKILL);
                ++kills;
            }
            rc = finish(pid);
            if (rc == 0) break;
            ASSERT_EQ(rc, 128 + SIGKILL) << log_text();
            from_checkpoint += fs::exists(out / kCheckpointFile);
            if (fs::exists(out)) args = {"run", scenario(), "--resume", out.string(), "--threads", threads()};
        }
        ASSERT_EQ(rc, 0) << log_text();
        expect_same_files(reference(), out, "trial " + std::to_string(trial) + " after " + std::to_string(kills) + " kills");
    }
    // at least one kill must land after a checkpoint, or the resume path went untested
    EXPECT_GE(from_checkpoint, 1) << "no kill came after a checkpoint";
}

TEST_F(Restart, InterruptedRunIsResumedExactly) {
    const fs::path out = dir_ / "run";
    const pid_t pid = start({"run", scenario(), "--out", out.string()}, dir_ / "log.txt");
    const auto t0 = Clock::now();
    while (!fs::exists(out / kCheckpointFile) && seconds_since(t0) < 30.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ::kill(pid, SIGINT);
    const int rc = finish(pid);
    if (rc == 0) GTEST_SKIP() << "the run ended before the interrupt";
    ASSERT_EQ(rc, 130) << log_text();
    ASSERT_EQ(run({"run", scenario(), "--resume", out.string()}, dir_ / "log.txt"), 0) << log_text();
    expect_same_files(reference(), out, "interrupted and resumed");
}

TEST_F(Restart, ResumeWithoutCheckpointStartsOver) {
    const fs::path out = dir_ / "run";
    fs::create_directories(out);
    ASSERT_EQ(run({"run", scenario(), "--resume", out.string()}, dir_ / "log.txt"), 0) << log_text();
    EXPECT_NE(log_text().find("holds no checkpoint: the run starts from the beginning"), std::string::npos) << log_text();
    expect_same_files(reference(), out, "started over");
    // no folder at all is an error
    EXPECT_EQ(run({"run", scenario(), "--resume", (dir_ / "missing").string()}, dir_ / "log.txt"), 2);
    EXPECT_NE(log_text().find("--resume: no run folder"), std::string::npos) << log_text();
    // --out may name the same folder (spelt another way), not another one
    EXPECT_EQ(run({"run", scenario(), "--resume", out.string(), "--out", (dir_ / "elsewhere").string()}, dir_ / "log.txt"), 2);
    EXPECT_NE(log_text().find("--out and --resume name different folders"), std::string::npos) << log_text();
    EXPECT_EQ(run({"run", scenario(), "--resume", out.string(), "--out", out.string() + "/"}, dir_ / "log.txt"), 0) << log_text();
    expect_same_files(reference(), out, "resumed with --out");
}

TEST_F(Restart, CheckpointOfAnotherScenarioVersionOrDamagedIsRefused) {
    const fs::path out = dir_ / "run";
    ASSERT_EQ(run({"run", scenario(), "--out", out.string()}, dir_ / "log.txt"), 0) << log_text();
    const fs::path ck = out / kCheckpointFile;
    const std::string good = testing::read_text(ck), series = testing::read_text(out / "series.csv");
    auto refused = [&](const std::vector<std::string>& extra, const std::string& message) {
        fs::remove(dir_ / "log.txt");
        std::vector<std::string> args = {"run", scenario(), "--resume", out.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        EXPECT_EQ(run(args, dir_ / "log.txt"), 2) << log_text();
        EXPECT_NE(log_text().find(message), std::string::npos) << "'" << log_text() << "' should say '" << message << "'";
        EXPECT_EQ(testing::read_text(out / "series.csv"), series) << "a refused resume touches no output";
    };
    refused({"--set", "seed=8"}, "written for another scenario");
    std::string other = good;
    other[8] = 99;  // the format version
    testing::write_text(ck, other);
    refused({}, "checkpoint format 99, this dembond reads format " + std::to_string(kCheckpointFormat));
    other = good;
    other[8 + 4 + 8] ^= 1;  // the first character of the dembond version
    testing::write_text(ck, other);
    refused({}, "written by dembond");
    other = good;
    other[8 + 4 + 8] = '\x01';  // a damaged version field: its raw bytes were printed
    other[8 + 4 + 9] = '\xff';
    testing::write_text(ck, other);
    refused({}, "corrupt: the dembond version it names is not text");
    EXPECT_EQ(log_text().find('\x01'), std::string::npos) << "no raw bytes in the message";
    other = good;
    other[other.size() - 100] ^= 0x10;  // a payload byte
    testing::write_text(ck, other);
    refused({}, "corrupt: the checksum does not match");
    testing::write_text(ck, good.substr(0, good.size() / 2));
    refused({}, "corrupt:");
    testing::write_text(ck, "not a checkpoint");
    refused({}, "not a dembond checkpoint");
    // the frames the checkpoint lists must be there: after snapshots/ was deleted a resume
    // wrote a snapshots.pvd naming frames that did not exist
    testing::write_text(ck, good);
    fs::remove_all(out / "snapshots");
    fs::remove(dir_ / "log.txt");
    EXPECT_NE(run({"run", scenario(), "--resume", out.string()}, dir_ / "log.txt"), 0) << log_text();
    EXPECT_NE(log_text().find("cannot resume: the checkpoint lists the snapshot " + (out / "snapshots" / "frame_00000.vtp").string() +
                              ", which is not there"),
              std::string::npos)
        << log_text();
}

TEST(Checkpoint, WorldRoundTripKeepsEveryBit) {
    World w = testing::random_packing(40, 1e-3, 1.5e-3, 0.5, 3);
    testing::randomize_velocities(w, 0.1, 3.0, 4);
    testing::add_linear_bond(w, 0, 1, 1e8, 5e7, 1.0);
    w.walls.push_back(Wall{"floor", {0.0, -0.1}, {0.0, 1.0}, {0.5, 0.25}, false, {1.0, -2.0}});
    w.wall_shear.assign(w.disks.size(), -0.0);
    w.wall_shear[3] = 1.5;
    w.pairs.i = {0, 0, 2};
    w.pairs.j = {1, 5, 3};
    w.pairs.shear_force = {0.5, 0.0, -2.0};
    w.pairs.rolling_moment = {-0.25, 0.0, 3e-3};
    w.disk_material.rolling_friction = 0.3;
    w.disk_material.rolling_stiffness_factor = 0.75;
    // a broken cement face (docs/cement-face.md), and its material's friction below
    w.faces.i = {2};
    w.faces.j = {3};
    w.faces.material = {1};
    w.faces.half_width = {0.5e-3};
    w.faces.rest_length = {2.05e-3};
    w.faces.kn = {1e8};
    w.faces.ks = {5e7};
    w.faces.shear_force = {-12.5};
    w.faces.moment = {-0.0};
    w.group_names = {"a", "b"};
    w.time = 0.125;
    w.step = 77;
    w.dt = 1e-6;
    w.bonds_broken = 5;
    w.fracture_work = 0.1;
    w.strain = Mat2{0.1, -0.2, 0.3, 0.4};
    w.breaks.push_back(BreakRecord{3, 0.5, 1, 2, {0.25, 0.75}, BreakMode::shear});
    w.bond_materials.push_back(BondMaterial{});
    w.bond_materials.back().law = TrentCement{.T = 3.0};
    w.bond_materials.back().face_friction = 0.45;
    w.bond_materials.push_back(BondMaterial{});
    w.bond_materials.back().law = LinearBondSprings{.tensile_strength = 12.0};
    CheckpointWriter out;
    save_world(out, w);
    CheckpointReader in(out.data(), "world");
    World r;
    load_world(in, r);
    in.finish();
    CheckpointWriter again;
    save_world(again, r);
    EXPECT_EQ(out.data(), again.data());
    EXPECT_EQ(r.cell.h().xx, w.cell.h().xx);
    EXPECT_EQ(r.cell.periodic(0), w.cell.periodic(0));
    EXPECT_EQ(std::signbit(r.wall_shear[0]), true) << "the sign of a zero is kept";
    EXPECT_EQ(r.pairs.rolling_moment, w.pairs.rolling_moment);
    EXPECT_EQ(r.disk_material.rolling_friction, 0.3);
    EXPECT_EQ(r.disk_material.rolling_stiffness_factor, 0.75);
    EXPECT_EQ(r.faces.i, w.faces.i);
    EXPECT_EQ(r.faces.material, w.faces.material);
    EXPECT_EQ(r.faces.rest_length, w.faces.rest_length);
    EXPECT_EQ(r.faces.shear_force, w.faces.shear_force);
    EXPECT_TRUE(std::signbit(r.faces.moment[0]));
    EXPECT_EQ(r.bond_materials[1].face_friction, 0.45);
    EXPECT_EQ(r.walls[0].name, "floor");
    EXPECT_FALSE(r.walls[0].active);
    EXPECT_EQ(r.breaks[0].mode, BreakMode::shear);
    ASSERT_EQ(r.bond_materials.size(), 3u);  // add_linear_bond's, then the two above
    EXPECT_EQ(std::get<TrentCement>(r.bond_materials[1].law).T, 3.0);
    EXPECT_EQ(std::get<LinearBondSprings>(r.bond_materials[2].law).tensile_strength, 12.0);
    // a section cut short, or with bytes left over, is an error
    CheckpointReader shorter(out.data().substr(0, out.data().size() - 3), "world");
    World s;
    EXPECT_THROW(load_world(shorter, s), CheckpointError);
    CheckpointReader longer(out.data() + "x", "world");
    load_world(longer, s);
    EXPECT_THROW(longer.finish(), CheckpointError);
}

TEST(Checkpoint, BondMaterialRecordKeepsItsLayoutAndRefusesAnUnknownLaw) {
    // One bond material and no breaks: the material's record (a model tag; E, nu, T,
    // crack_speed; damage_law, stress_measure; residual_ligament, kn, ks, kr,
    // tensile_strength; breakable; damping_ratio: 1 + 32 + 2 + 40 + 1 + 8 = 84 bytes, the
    // layout from before the law was a variant; format 3's face_friction, 8 bytes, at its end;
    // format 4's crack_friction, 8 bytes, after residual_ligament) ends just before the count
    // of breaks (8 bytes).
    for (const bool trent : {true, false}) {
        World w;
        BondMaterial m;
        if (trent) m.law = TrentCement{.T = 3.0, .crack_friction = 0.75};
        else m.law = LinearBondSprings{.kn = 2e8};
        m.face_friction = 0.25;
        w.bond_materials.push_back(m);
        CheckpointWriter out;
        save_world(out, w);
        std::string bytes = out.data();
        const std::size_t tag = bytes.size() - 8 - 100;
        double T = 0.0, kn = 0.0, face_friction = 0.0, crack_friction = -1.0;
        std::memcpy(&face_friction, bytes.data() + tag + 92, sizeof face_friction);
        EXPECT_EQ(face_friction, 0.25) << "face_friction after the old fields";
        std::memcpy(&T, bytes.data() + tag + 1 + 16, sizeof T);
        std::memcpy(&crack_friction, bytes.data() + tag + 1 + 32 + 2 + 8, sizeof crack_friction);
        std::memcpy(&kn, bytes.data() + tag + 1 + 32 + 2 + 16, sizeof kn);
        EXPECT_EQ(bytes[tag], trent ? 1 : 0) << "the tags: 0 linear, 1 trent";
        EXPECT_EQ(T, trent ? 3.0 : TrentCement{}.T) << "the law not held is stored as its defaults";
        EXPECT_EQ(kn, trent ? LinearBondSprings{}.kn : 2e8);
        EXPECT_EQ(crack_friction, trent ? 0.75 : 0.0) << "the Trent table's last key, before the linear law's";
        bytes[tag] = 7;
        CheckpointReader in(bytes, "world");
        World r;
        try {
            load_world(in, r);
            ADD_FAILURE() << "a bond material with model tag 7 was accepted";
        } catch (const CheckpointError& e) {
            EXPECT_NE(std::string(e.what()).find("a bond material has model tag 7: expected 0 (linear) or 1 (trent)"),
                      std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace dembond
