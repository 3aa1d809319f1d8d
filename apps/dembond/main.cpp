// dembond: the command line, thin over the library.
//   dembond run FILE.toml [--out DIR] [--set key.path=value ...] [--threads N] [--resume DIR]
//   dembond check FILE.toml [--set ...]
//   dembond paper [--only NAME,NAME...] [--out DIR] [--threads N] [--jobs N]
//   dembond lab [--only NAME,NAME...] [--out DIR] [--threads N] [--jobs N]
//   dembond sweep FILE.toml [--out DIR] [--jobs N] [--threads N]     (also under mpirun)
//   dembond calibrate FILE.toml [--out DIR] [--set calibrate.KEY=VALUE ...] [--resume] [--jobs N] [--threads N]
//   dembond bench hex2d|lattice-bonded|biaxial-bonded [--steps S] [--threads N] [--cells N] [--disks N] [--reference] [--no-simd]
//   dembond --version
// Exit status (README.md): 0 ok, 1 a run failed, 2 bad input, 64 a usage error, 130 interrupted.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <iostream>

#include "bench/bench.hpp"
#include "dembond_commit.hpp"  // DEMBOND_COMMIT, written at build time (cmake/write_commit.cmake)
#include "dembond/batch.hpp"
#include "dembond/experiment.hpp"
#include "dembond/generate.hpp"
#include "dembond/lab_suite.hpp"
#include "dembond/output.hpp"
#include "dembond/run.hpp"
#include "dembond/scenario.hpp"
#include "dembond/simulation.hpp"
#include "dembond/sweep.hpp"
#include "dembond/calibrate.hpp"
#include "dembond/output_dir.hpp"
#include "dembond/spawn.hpp"

namespace fs = std::filesystem;
using namespace dembond;

namespace {

/// Where the shipped experiments and the report scripts are: $DEMBOND_SOURCE_DIR if set; else,
/// for an installed binary (`cmake --install`), PREFIX/share/dembond beside it
/// (DEMBOND_DATA_FROM_BIN, relative to the binary's folder), found by the binary's own path,
/// so that a moved prefix works too; else the source tree it was built from.
fs::path source_dir() {
    if (const char* env = std::getenv("DEMBOND_SOURCE_DIR")) return env;
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = (self.parent_path() / DEMBOND_DATA_FROM_BIN).lexically_normal();
        if (fs::is_regular_file(installed / "report" / "make_report.py", ec)) return installed;
    }
    return DEMBOND_SOURCE_DIR;
}

bool stderr_is_terminal() { return isatty(STDERR_FILENO) != 0; }

/// A command line that names no command, an unknown one, or options it does not take
/// (sysexits.h's EX_USAGE): apart from 2, a scenario or packing that is bad input.
constexpr int kExitUsage = 64;

std::string version_text() {
    return fmt::format("dembond {} (commit {}, {} build, SIMD: {})", DEMBOND_VERSION, DEMBOND_COMMIT, DEMBOND_BUILD_TYPE,
                       SimulationOptions::simd_kernels_built() ? "AVX-512 kernels" : "none, scalar loops");
}

/// The command line parsed; returns the exit status if the program should stop here (help,
/// version, a usage error), else -1. An unknown command is named as such, with the list.
int parse_command_line(CLI::App& app, int argc, char** argv) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (argc == 1) {
        fmt::print(stderr, "error: no command given; the commands are: {} (dembond --help)\n", fmt::join(names, ", "));
        return kExitUsage;
    }
    if (argv[1][0] != '-' && std::find(names.begin(), names.end(), argv[1]) == names.end()) {
        fmt::print(stderr, "error: unknown command \"{}\"; the commands are: {} (dembond --help)\n", argv[1],
                   fmt::join(names, ", "));
        return kExitUsage;
    }
    try {
        app.parse(argc, argv);
        return -1;
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);  // prints the help, the version or the error
        return rc == 0 ? 0 : kExitUsage;
    }
}

int cmd_check(const std::string& file, const std::vector<std::string>& sets, const SimulationOptions& engine) {
    try {
        const Scenario s = load_scenario(file, sets);
        if (s.experiment.kind == ExperimentSpec::Kind::bond_stiffness) {
            // a table of eq. 1: there is no packing to build (building one crashed, then failed)
            fmt::print("{}: ok: bond-stiffness table, {} alphas x {} deltas, {} points\n", file, s.experiment.alphas.size(),
                       s.experiment.deltas.size(), s.experiment.points);
            return 0;
        }
        World w = build_world(s);
        Simulation sim(std::move(w), engine);
        const double stable = sim.stable_time_step(s.dt_safety);
        choose_time_step(s, stable);  // the run's refusal of a dt above the stable one
        // each cementing stage re-takes the step (or refuses time.dt) on the sample as it is then
        const std::vector<CementingStep> cementing = predict_cementing_steps(s, sim.world());
        fmt::print("{}: ok: {} disks, {} bonds, {} stages, stable time step {:g} s\n", file, sim.world().disks.size(),
                   sim.world().bonds.size(), s.stages.size(), stable);
        for (const CementingStep& c : cementing)
            fmt::print("  stage {}: cementing the set-up sample makes {} bonds; stable time step {:g} s, dt {:g} s "
                       "(taken again when the stage begins)\n",
                       c.stage, c.bonds, c.stable_dt, c.dt);
        return 0;
    } catch (const std::bad_alloc&) {  // not bad input: the machine's limit (it was exit 2, "std::bad_alloc")
        fmt::print(stderr, "error: {}: {}\n", file, out_of_memory_message());
        return 1;
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 2;
    }
}

int cmd_run(const std::string& file, std::string out, const std::vector<std::string>& sets,
            const SimulationOptions& engine, const std::string& resume) {
    Scenario s;
    try {
        s = load_scenario(file, sets);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 2;
    }
    if (!resume.empty()) {  // --resume DIR: the run folder with the checkpoint (docs/reliability.md)
        std::string why;
        std::error_code ec;
        if (!fs::is_directory(resume))
            why = fmt::format("no run folder {}", resume);
        else if (!out.empty() && !fs::equivalent(out, resume, ec))
            why = "--out and --resume name different folders";
        else if (s.experiment.kind != ExperimentSpec::Kind::run)
            why = "a sweep or a table cannot be resumed: run it again";
        if (!why.empty()) {
            fmt::print(stderr, "error: --resume: {}\n", why);
            return 2;
        }
        out = resume;
        if (!fs::exists(fs::path(resume) / "checkpoint.bin"))
            fmt::print(stderr, "warning: {} holds no checkpoint: the run starts from the beginning\n", resume);
    }
    const fs::path dir = out.empty() ? fs::path("out") / s.name : fs::path(out);
    std::optional<OutputDirLock> lock;  // a second run into this folder is refused
    if (!claim_output_dir(dir, lock)) return 2;
    RunOptions o;
    o.out_dir = dir;
    o.simulation = engine;
    o.resume = !resume.empty();
    const bool tty = stderr_is_terminal();
    if (tty) o.on_progress = [](const Progress& p) { fmt::print(stderr, "\r\033[K{}", format_progress(p)); };
    install_interrupt_handler();
    // a sweep or a table runs as `dembond paper` would run it (one folder per case)
    const RunResult r = s.experiment.kind == ExperimentSpec::Kind::run ? run_scenario(s, o) : run_experiment(file, sets, o);
    if (tty) fmt::print(stderr, "\r\033[K");
    for (const std::string& warning : r.warnings) fmt::print(stderr, "warning: {}\n", warning);
    if (r.status == "failed") {
        fmt::print(stderr, "error: {}\n", r.error);
        return r.scenario_error || r.folder_refused ? 2 : 1;
    }
    fmt::print("{}: {} in {:.2f} s, outputs in {}\n", s.name, r.status, r.wall_seconds, dir.string());
    return r.status == "ok" ? 0 : 130;
}

/// `dembond paper` and `dembond lab`: a batch of experiment files, then its report.
struct Batch {
    std::string command;                  ///< "paper" or "lab"
    std::vector<fs::path> files;
    fs::path folder;                      ///< where the files live (for messages)
    fs::path report;                      ///< the report script, relative to the source folder
    std::vector<BatchCase> study = {};    ///< `paper --full`: the seed and size study's runs, in DIR/study
    nlohmann::json study_manifest = {};   ///< written to DIR/study/study.json: what made the study
};

/// Runs the cases into `dir` (locked), then `before_report` (the lab's card), then the report.
int run_and_report(const Batch& batch, const std::vector<BatchCase>& cases, std::size_t experiments, const fs::path& dir,
                   const SimulationOptions& engine, int jobs, const std::function<void()>& before_report = {}) {
    const fs::path src = source_dir();
    const bool tty = stderr_is_terminal();
    const auto t0 = std::chrono::steady_clock::now();
    // DIR/study/study.json says "this batch ran the study": written by --full, removed otherwise
    // (else the report would show an earlier --full's study as this run's)
    try {
        if (!batch.study.empty()) {
            fs::create_directories(dir / "study");
            write_file_atomically(dir / "study" / "study.json", batch.study_manifest.dump(1) + "\n");
        } else {
            fs::remove(dir / "study" / "study.json");
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}: {}\n", (dir / "study" / "study.json").string(), e.what());
        return 1;
    }
    const std::vector<RunResult> results = run_batch(cases, {engine, jobs, tty});
    int failed = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
        if (tty || results[k].status != "ok")
            fmt::print("{:<20} {:<12} {:6.1f} s {}\n", cases[k].label, results[k].status, results[k].wall_seconds,
                       results[k].error);
        for (const std::string& warning : results[k].warnings)
            fmt::print(stderr, "warning: {}: {}\n", cases[k].label, warning);
        failed += results[k].status != "ok";
    }
    if (before_report && !stop_requested()) {
        try {
            before_report();
        } catch (const std::exception& e) {
            fmt::print(stderr, "error: {}\n", e.what());
            ++failed;
        }
    }
    // the report: figures and index.html, started without a shell (src/run/farm/spawn.cpp): any
    // folder name is passed as it is, absolute, so that it never starts with '-' (`--out
    // --help` reached the script as its option: it printed its usage and exited 0), and
    // after "--", which ends the script's options
    std::error_code ec;
    const fs::path report_dir = fs::absolute(dir, ec);
    std::vector<std::string> cmd = {python_program(), (src / batch.report).string(), "--source-dir", src.string()};
    // the paper's report records which binary made the runs (claims.json, compared with the stored one)
    if (batch.command == "paper") cmd.insert(cmd.end(), {"--dembond-version", version_text()});
    cmd.insert(cmd.end(), {"--", (ec ? dir : report_dir).string()});
    std::string why;
    if (!fs::exists(src / batch.report)) {
        why = batch.report.string() + " missing";
    } else {
        try {
            if (const int rc = run_program(cmd); rc != 0) why = fmt::format("{} {} exited with {}", cmd[0], cmd[1], rc);
            // an exit status of 0 is not a report: the page must be there
            else if (!fs::is_regular_file(dir / "index.html")) why = fmt::format("{} {} wrote no {}", cmd[0], cmd[1], (dir / "index.html").string());
        } catch (const std::exception& e) {
            why = e.what();
        }
    }
    if (!why.empty()) {
        fmt::print(stderr, "error: the report could not be made ({})\n", why);
        ++failed;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("{}: {} experiments{}, {} failed, {:.1f} s; report: {}\n", batch.command, experiments,
               batch.study.empty() ? "" : fmt::format(" and {} study runs", batch.study.size()), failed, wall,
               (dir / "index.html").string());
    if (stop_requested()) return 130;
    return failed ? 1 : 0;
}

int cmd_batch(const Batch& batch, const std::string& only, const std::string& out, const SimulationOptions& engine,
              int jobs) {
    std::vector<fs::path> files;
    try {
        files = pick_experiments(batch.files, only);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {} (in {})\n", e.what(), batch.folder.string());
        return 2;
    }
    if (files.empty()) {
        fmt::print(stderr, "error: no experiments under {}\n", batch.folder.string());
        return 2;
    }
    const fs::path dir = out.empty() ? fs::path("out") / batch.command : fs::path(out);
    std::optional<OutputDirLock> lock;  // a second batch into this folder is refused
    if (!claim_output_dir(dir, lock)) return 2;
    install_interrupt_handler();
    // the study's runs first: each is longer than any experiment of the batch
    std::vector<BatchCase> cases = batch.study;
    for (const auto& f : files) cases.push_back({f, {}, dir / f.stem(), f.stem().string()});
    return run_and_report(batch, cases, files.size(), dir, engine, jobs);
}

/// `dembond lab [FILE ...] [--material FILE] [--seeds ...]`: the samples, then every test on
/// every seed, then lab.json and the report (include/dembond/lab_suite.hpp).
int cmd_lab(std::vector<std::string> tests, const std::string& material, const std::vector<int>& seeds,
            const std::string& only, const std::string& out, const SimulationOptions& engine, int jobs) {
    const fs::path src = source_dir();
    Batch batch{"lab", lab_experiments(src), src / "experiments/lab", "report/make_lab_report.py"};
    const fs::path dir = out.empty() ? fs::path("out") / "lab" : fs::path(out);
    std::optional<LabSuite> suite;
    try {
        LabSuiteOptions o;
        if (tests.empty())
            o.tests = pick_experiments(batch.files, only);
        else
            for (const std::string& t : tests) o.tests.push_back(fs::absolute(t));
        o.material = material.empty() ? fs::path() : fs::absolute(material);
        o.seeds = seeds;
        o.prepare = src / "experiments/lab/prepare.toml";
        suite.emplace(o, dir);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 2;
    }
    std::optional<OutputDirLock> lock;  // a second lab into this folder is refused
    if (!claim_output_dir(dir, lock)) return 2;
    install_interrupt_handler();
    // the samples first (the cut specimens are cut from them), then the tests
    const std::vector<BatchCase> samples = suite->sample_cases();
    const std::vector<RunResult> made = run_batch(samples, {engine, jobs, stderr_is_terminal()});
    for (std::size_t k = 0; k < samples.size(); ++k)
        if (made[k].status != "ok") {
            fmt::print(stderr, "error: {}: {}\n", samples[k].label, made[k].error);
            return stop_requested() ? 130 : 1;
        }
    std::vector<BatchCase> cases;
    try {
        cases = suite->test_cases();
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 1;
    }
    return run_and_report(batch, cases, cases.size(), dir, engine, jobs, [&] { suite->write_card(); });
}

/// `dembond bench`'s options, into `bo` and `no_simd`.
CLI::App* add_bench_command(CLI::App& app, bench::BenchOptions& bo, bool& no_simd) {
    CLI::App* benchmark = app.add_subcommand("bench", "throughput benchmark against peer codes (docs/performance.md)");
    benchmark->add_option("problem", bo.problem, "hex2d (the LAMMPS problem), lattice-bonded (the bonded lattice) or biaxial-bonded (a cemented sample sheared)")
        ->check(CLI::IsMember({"hex2d", "lattice-bonded", "biaxial-bonded"}));
    benchmark->add_option("--steps", bo.steps, "timed steps (default 2000)")->check(CLI::Range(0, 100000000));
    benchmark->add_option("--warmup", bo.warmup, "untimed steps first (default 100 / 200)")->check(CLI::Range(0, 100000000));
    benchmark->add_option("--threads", bo.threads, "force evaluation threads")->check(CLI::Range(1, 256));
    benchmark->add_option("--cells", bo.cells, "lattice side (default 316 hex cells / 200 disks)")->check(CLI::Range(3, 100000));
    benchmark->add_option("--disks", bo.disks, "biaxial-bonded: disks (default 20000)")->check(CLI::Range(50, 10000000));
    benchmark->add_option("--skin", bo.skin, "Verlet skin as a fraction of the radius");
    benchmark->add_flag("--generator-order", bo.generator_order, "biaxial-bonded: disks in the random generator's order (by radius), not in rows");
    benchmark->add_option("--write-sample", bo.write_sample,
                          "biaxial-bonded: write the timed sample (after the warm-up) to this folder as disks.csv, bonds.csv, cell.csv, for bench/peers/esys-biaxial.py");
    benchmark->add_flag("--reference", bo.reference, "run the plain serial reference path");
    benchmark->add_flag("--no-simd", no_simd, "fast path without its AVX-512 kernels (the scalar loops)");
    return benchmark;
}

/// `dembond bench`: one benchmark, its line and its JSON on stdout.
int cmd_bench(bench::BenchOptions bo, bool no_simd) {
    try {
        bo.simd = !no_simd;
        const bench::BenchResult r = bench::run_bench(bo);
        fmt::print("{}: {} disks, {} bonds, {} steps in {:.3f} s with {} thread(s): {:.4g} particle-steps/s, "
                   "peak memory {:.0f} bytes/disk\n",
                   r.problem, r.particles, r.bonds, r.steps, r.seconds, r.threads, r.particle_steps_per_s,
                   r.particles ? double(r.peak_rss_bytes) / double(r.particles) : 0.0);
        fmt::print("{}\n", r.json());
        return 0;
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 2;
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"dembond: 2D distinct elements with Trent bonds (cemented granular material)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", version_text(), "print the version, the commit, the build type and the SIMD kernels");
    std::string file, out, only, resume;
    std::vector<std::string> sets;
    int threads = 1, jobs = 0;
    // `--out ''` fell back to out/NAME without a word: an empty folder is a usage error
    const CLI::Validator folder_name(
        [](std::string& value) { return value.empty() ? std::string("an empty folder name; leave --out out for the default") : std::string(); },
        "FOLDER");

    auto* run = app.add_subcommand("run", "run a scenario file");
    run->add_option("file", file, "scenario file (TOML)")->required();
    run->add_option("--out", out, "output folder (default out/NAME)")->check(folder_name);
    run->add_option("--set", sets, "override a scenario key: key.path=value (TOML value)");
    run->add_option("--threads", threads, "force evaluation threads (results are identical for any count)")
        ->check(CLI::Range(1, 256));
    run->add_option("--resume", resume, "continue the run in this folder from its checkpoint ([output] checkpoint_every)");

    auto* check = app.add_subcommand("check", "validate a scenario file without running it");
    check->add_option("file", file, "scenario file (TOML)")->required();
    check->add_option("--set", sets, "override a scenario key: key.path=value");

    auto* paper = app.add_subcommand("paper", "run the paper's experiments and write the report");
    paper->add_option("--only", only, "comma-separated experiment names");
    paper->add_option("--out", out, "output folder (default out/paper)")->check(folder_name);
    paper->add_option("--threads", threads, "threads per experiment")->check(CLI::Range(1, 256));
    paper->add_option("--jobs", jobs, "experiments run at once (default: the number of cores)")->check(CLI::Range(0, 256));
    bool full = false;
    ShearStudy study;
    paper->add_flag("--full", full, "also the seed and size study of the shear claims (20 runs of 2000 disks, hours of CPU; docs/quasi-static.md)");
    paper->add_option("--study-seeds", study.seeds, "--full: the seeds (default 1 2 3 4 5)")->expected(1, 1000)->delimiter(',');
    paper->add_option("--study-disks", study.disks, "--full: disks per sample (default 2000)")->check(CLI::Range(50, 10000000));
    paper->add_option("--study-gamma", study.gamma, "--full: shear strain at which shear stops (default 0.8)")->check(CLI::Range(0.01, 10.0));

    std::vector<std::string> lab_tests;
    std::string material;
    std::vector<int> lab_seeds;
    auto* lab = app.add_subcommand("lab", "run the laboratory tests (biaxial, ucs, brazilian, tension) on one cement: lab.json and the report");
    lab->add_option("files", lab_tests, "test scenarios to run instead of the shipped ones (each with a [lab] table)");
    lab->add_option("--material", material, "a material card: its [packing], [material] and [bonding] replace the tests' own");
    lab->add_option("--seeds", lab_seeds, "seeds, each on its own prepared sample (default: each test's [lab] seeds)")
        ->delimiter(',')
        ->check(CLI::Range(0, 2147483647));
    lab->add_option("--only", only, "comma-separated test names of the shipped suite (biaxial, ucs, brazilian, tension)");
    lab->add_option("--out", out, "output folder (default out/lab)")->check(folder_name);
    lab->add_option("--threads", threads, "threads per test")->check(CLI::Range(1, 256));
    lab->add_option("--jobs", jobs, "tests run at once (default: the number of cores)")->check(CLI::Range(0, 256));

    auto* sweep = app.add_subcommand("sweep", "run a scenario over a grid of key values ([sweep]); under mpirun over the ranks");
    sweep->add_option("file", file, "file with a [sweep] table (TOML)")->required();
    sweep->add_option("--out", out, "output folder (default out/sweep-STEM)")->check(folder_name);
    sweep->add_option("--jobs", jobs, "cases run at once (default: the number of cores; one per rank under mpirun)")
        ->check(CLI::Range(0, 256));
    sweep->add_option("--threads", threads, "threads per case")->check(CLI::Range(1, 256));

    auto* calibrate = app.add_subcommand("calibrate", "fit micro-parameters to target properties ([calibrate])");
    calibrate->add_option("file", file, "file with a [calibrate] table (TOML)")->required();
    calibrate->add_option("--out", out, "output folder (default out/calibrate-STEM)")->check(folder_name);
    calibrate->add_option("--jobs", jobs, "runs at once (default: the number of cores)")->check(CLI::Range(0, 256));
    calibrate->add_option("--threads", threads, "threads per run")->check(CLI::Range(1, 256));
    calibrate->add_option("--set", sets, "override a key of the [calibrate] table: calibrate.KEY=VALUE (e.g. calibrate.targets.ucs=2.0e6)");
    bool resume_calibration = false;
    calibrate->add_flag("--resume", resume_calibration, "take up the calibration in the output folder: the runs made before are read back");

    bench::BenchOptions bo;
    bool no_simd = false;
    auto* benchmark = add_bench_command(app, bo, no_simd);

    auto* laws = app.add_subcommand("laws", "print the laws' keys of [material] and [bonding] (docs/scenario.md's tables)");

    if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
    if (*benchmark) return cmd_bench(bo, no_simd);
    // the engine's options: --threads, then the test hooks of the environment (DEMBOND_THREADS, ...)
    SimulationOptions engine;
    engine.threads = threads;
    try {
        engine = SimulationOptions::from_environment(engine);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 2;
    }
    if (*laws) {
        fmt::print("[material]\n\n{}\n[bonding]\n\n{}", material_parameter_table(), bond_parameter_table());
        return 0;
    }
    if (*run) return cmd_run(file, out, sets, engine, resume);
    if (*check) return cmd_check(file, sets, engine);
    if (*sweep) return sweep_command(file, out, {engine, jobs, stderr_is_terminal()});
    if (*calibrate)
        return calibrate_command({file, out, sets, resume_calibration}, {engine, jobs, stderr_is_terminal()}, source_dir());
    if (*paper) {
        const fs::path src = source_dir();
        Batch batch{"paper", paper_experiments(src), src / "experiments/paper", "report/make_report.py"};
        if (full) {
            batch.study = shear_study_cases(src, (out.empty() ? fs::path("out") / "paper" : fs::path(out)) / "study", study);
            const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
            char date[32];
            std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
            batch.study_manifest = {{"command", fmt::format("dembond paper --full --study-seeds {} --study-disks {} --study-gamma {}",
                                                            fmt::join(study.seeds, ","), study.disks, study.gamma)},
                                    {"version", version_text()}, {"started", date}, {"seeds", study.seeds},
                                    {"disks", study.disks}, {"gamma", study.gamma}};
        }
        return cmd_batch(batch, only, out, engine, jobs);
    }
    if (*lab) return cmd_lab(lab_tests, material, lab_seeds, only, out, engine, jobs);
    return 2;
}
