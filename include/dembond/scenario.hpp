// Scenario files (TOML): what to simulate, read and validated into typed definitions.
// The keys, their units and ranges are documented in docs/scenario.md; every error names
// the file, line, key, what was expected and its unit (docs/design.md, principle 6).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dembond/controls.hpp"
#include "dembond/materials.hpp"
#include "dembond/measure.hpp"

namespace dembond {

/// A scenario error: "FILE:LINE: KEY: MESSAGE".
class ScenarioError : public std::runtime_error {
public:
    ScenarioError(const std::string& file, int line, const std::string& key, const std::string& message);
    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& key() const { return key_; }

private:
    std::string file_;
    int line_;
    std::string key_;
};

/// A number drawn per disk or per bond: a constant, or uniform between min and max.
struct Distribution {
    Distribution() = default;
    Distribution(double lo, double hi) : min(lo), max(hi) {}
    double min = 0.0;
    double max = 0.0;
    /// A table of classes instead of a uniform range: each of `values` drawn with the
    /// probability in `cumulative` (increasing, the last one 1); min and max are the smallest
    /// and largest value. Empty: uniform between min and max.
    std::vector<double> values, cumulative;
    bool constant() const { return min == max; }
};

struct PackingSpec {
    enum class Kind { random, hex, file, deposition } kind = Kind::random;
    // random and deposition
    int count = 0;
    Distribution radius{1e-3, 1e-3};   ///< m
    double solid_fraction = 0.45;      ///< random: target area fraction of the periodic cell
    double aspect = 1.0;               ///< random: cell width / height
    // hex
    int nx = 0, ny = 0;
    double spacing = 0.0;              ///< m, centre distance of neighbours
    // hex and random
    bool periodic = true;
    // file: CSV with columns x, y, r (m)
    std::filesystem::path file;
    std::string scenario_file;         ///< file: the scenario that names it (for errors in its keys)
    std::optional<Vec2> cell;          ///< file: the periodic cell [Lx, Ly], m (default: spanned by the disks)
    Vec2 origin;                       ///< file: the cell's lower-left corner, m (subtracted from positions)
    /// A specimen cut out of the packing: the disks whose centre lies inside; the cut
    /// specimen is not periodic.
    struct Crop {
        enum class Shape { none, rectangle, disk } shape = Shape::none;
        double xmin = 0.0, xmax = 0.0, ymin = 0.0, ymax = 0.0;  ///< rectangle, m
        Vec2 centre;                                            ///< disk, m
        double radius = 0.0;                                    ///< disk, m
        /// disk: two flats across y, each this fraction of the diameter wide (a flattened
        /// Brazilian disk: the platens then bear on a face, not on one or two grains); 0: none
        double flats = 0.0;
        int line = 0;
    } crop;
    // deposition: disks dropped into a box of this width, settled under gravity
    double width = 0.0;                ///< m
    double gravity = 9.81;             ///< m/s^2
    int batch = 0;                     ///< disks per drop (0: one row's worth)
    double settle_damping = 0.7;       ///< local damping while settling
};

struct BondingSpec {
    bool enabled = false;
    double gap_ratio = 0.5;            ///< bond pairs whose gap is below gap_ratio * R
    double min_delta = 0.005;          ///< floor on the half-gap / R of touching pairs (eq. 1 needs delta > 0)
    BondMaterial material;
    Distribution alpha{0.5, 0.5};      ///< cement half-width / R
    Distribution initial_crack{0.0, 0.0};  ///< initial beta as a fraction of alpha
    /// Bonds with a disk in one of these groups never crack (a loaded boundary row tied to the
    /// sample, so that a test breaks the sample rather than its interface with the loading).
    std::vector<std::string> unbreakable_groups;
};

struct GroupSpec {
    std::string name;
    Region box;                        ///< disks whose centre lies inside at set-up
    bool has_box = false;              ///< any of xmin, xmax, ymin, ymax given
    std::vector<int> disks;            ///< or explicit disk indices
    /// or the disks whose centre lies within this distance (m) of the lowest (highest) centre
    /// of the packing at set-up: a specimen's end layer wherever the specimen was cut (0: none)
    double bottom_layer = 0.0, top_layer = 0.0;
    std::string disks_file;            ///< where `disks` is set, for an index past the packing
    int disks_line = 0;
};

struct WallSpec {
    std::string name;
    Vec2 point;
    Vec2 normal;
    bool snap = false;   ///< moved along its normal at set-up until it touches the outermost disk
    int line = 0;
};

/// A laboratory test (docs/lab.md): which specimen measures the series and properties.json
/// report, in rock mechanics' sign convention (compression positive).
struct LabSpec {
    enum class Test { none, biaxial, ucs, brazilian, direct_tension } test = Test::none;
    std::string loading_stage;          ///< strains and platen displacement count from this stage's start
    /// ucs, brazilian: the platen walls (normals -y and +y); direct_tension (and ucs, if they
    /// name groups): the grips, the [[group]]s of the end layers that the machine moves
    std::string top = "top";
    std::string bottom = "bottom";
    /// top and bottom are grips ([[group]]s whose disks the machine moves: direct_tension
    /// always, ucs when they name groups): rigid caps glued to the specimen's ends
    bool grips = false;
    /// `dembond lab`: the seeds on which the test is run, each on its own sample (empty: the
    /// scenario's seed)
    std::vector<int> seeds;
    /// The axial strain at which the residual strength is read (biaxial: the cell's; ucs:
    /// the platens', which keeps growing after the peak where the gauge's need not).
    double residual_strain = 0.01;
    int line = 0;
};

/// The name a test kind has in scenario files and properties.json ("" for none).
inline const char* lab_test_name(LabSpec::Test t) {
    switch (t) {
        case LabSpec::Test::biaxial: return "biaxial";
        case LabSpec::Test::ucs: return "ucs";
        case LabSpec::Test::brazilian: return "brazilian";
        case LabSpec::Test::direct_tension: return "direct_tension";
        case LabSpec::Test::none: break;
    }
    return "";
}

/// A stage's controls, with walls and groups still by name.
struct StageSpec {
    std::string name;
    Controls controls;
    std::vector<std::string> wall_names;        ///< parallel to controls.walls
    std::vector<std::string> prescribed_groups; ///< parallel to controls.prescribed
    StageEnd end;
    bool bond = false;                          ///< apply the [bonding] rule at the stage's start
    int line = 0;
    std::vector<std::string> force_groups = {}; ///< parallel to controls.forces
};

struct OutputSpec {
    std::int64_t series_every = 100;     ///< steps between series rows
    std::int64_t snapshot_every = 0;     ///< steps between snapshots (0: first and last frame of each stage)
    bool snapshots = true;
    std::string vtk_format = "binary";   ///< snapshot arrays: "binary" (zlib-compressed) or "ascii"
    std::int64_t checkpoint_every = 0;   ///< steps between checkpoints (0: none); --resume continues from the latest
    std::optional<std::pair<int, int>> probe;  ///< pair probe columns
    std::string probe_file;              ///< where `probe` is set, for an index past the packing
    int probe_line = 0;
    std::vector<std::string> columns;    ///< pick/rename series columns ("new=old" or "name"); empty: all
    /// Stage at whose start recording begins: the stages before it prepare the sample (e.g.
    /// bring it to rest) and write no series rows or snapshots, and at its start the clock
    /// (time and step) restarts at zero. Empty: record every stage.
    std::string record_from;
    /// Cluster table (cluster, size, gyration_radius, ...) written at the end of this stage;
    /// empty: none. E.g. the last stage before shear (paper §3.2).
    std::string cluster_report;
    std::string cluster_file = "clusters.csv";  ///< its file name in the run folder
};

/// How `dembond paper` treats the file: a plain run, a table of eq. 1, or a sweep of runs.
struct ExperimentSpec {
    enum class Kind { run, bond_stiffness, sweep } kind = Kind::run;
    std::string title;
    std::string figure;                  ///< the paper's figure numbers
    // bond_stiffness
    std::vector<double> alphas, deltas;
    int points = 51;
    // sweep: run the scenario once per value, with `set` = value applied like --set
    std::string sweep_key;               ///< "a.b.c" (set to the value) or "a.b.c=TEMPLATE" ({} replaced by the value)
    std::vector<std::string> sweep_more_keys;  ///< further keys set to the same value, in the same form
    std::string sweep_scale;             ///< optional scenario number the value is multiplied by, e.g. "bonding.crack_speed"
    std::string sweep_column;            ///< name of the column that holds the value (stack mode)
    std::vector<double> sweep_values;
    std::vector<std::string> sweep_labels;
    enum class Join { stack, columns } join = Join::stack;
    std::vector<std::string> join_columns;  ///< columns mode: columns suffixed by the label
    std::string join_key = "time";
    // a wave run (docs/waves.md): summary.json gets boundary_velocity (the prescribed velocity
    // of this group in the first recorded stage) and expected_wave_speed (the affine estimate
    // along wave_direction, include/dembond/wave_speed.hpp) at the start of recording
    std::string wave_group;              ///< a [[group]] name; empty: not a wave run
    Vec2 wave_direction{0.0, 1.0};       ///< direction of propagation (unit vector after reading)
};

struct Scenario {
    std::filesystem::path path;
    std::string name;
    std::uint64_t seed = 1;
    double dt = 0.0;                     ///< s; 0: the stable time step times dt_safety
    double dt_safety = 0.2;
    bool dt_force = false;               ///< allow a dt above the stable one
    std::string dt_file;                 ///< the file that sets time.dt, and its line (for the
    int dt_line = 0;                     ///< refusal of a dt above the stable one); 0: not in a file
    PackingSpec packing;
    DiskMaterial material;
    BondingSpec bonding;
    std::vector<GroupSpec> groups;
    std::vector<WallSpec> walls;
    std::vector<Region> regions;
    std::vector<StageSpec> stages;
    OutputSpec output;
    ExperimentSpec experiment;
    LabSpec lab;
    std::vector<std::string> overrides;  ///< the --set lines applied
    std::string definition;              ///< the merged tables as TOML text (the checkpoint's scenario fingerprint)
};

/// Why a cell control cannot act, as the [stage.cell] key and the message; none if it can: a
/// rate, stress, pressure, cap or servo tuning (servo_gain, servo_relax_steps,
/// servo_integral) that is not finite or out of its range (max_rate < 0), a stress servo with
/// neither a cap on its rate nor a gain (its rate is then unbounded: NaN on the second step),
/// a pressure servo beside a normal stress servo. The scenario reader and Python's
/// Simulation.set_cell both ask it, so that a control refused in a file is refused from a
/// script too.
struct CellControlProblem {
    std::string key, message;
};
std::optional<CellControlProblem> cell_control_problem(const CellControl& cell);

/// Reads and validates a scenario; `overrides` are "key.path=value" (TOML values) applied
/// on top of the file before validation. Throws ScenarioError.
Scenario load_scenario(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// The tables of the laws' keys of [material] and [bonding] as docs/scenario.md has them
/// (Markdown), made from the laws' declarations (include/dembond/parameters.hpp): `dembond
/// laws` prints them, and a test fails when docs/scenario.md differs.
std::string material_parameter_table();
std::string bond_parameter_table();

}  // namespace dembond
