// The time step as a named pipeline (docs/design.md, principle 4), over one World.
//
//   integrate (leapfrog) -> deform cell, wrap, update neighbours -> clear forces
//   -> contacts -> bonds (with crack growth and breakage) -> walls and body forces
//   -> loading controls (cell servo) -> measurements
//
// See src/engine/simulation.cpp for the order inside one step and why.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dembond/controls.hpp"
#include "dembond/measure.hpp"
#include "dembond/world.hpp"
#include "dembond/servo.hpp"

namespace dembond {

class DamageFactorMemo;
class NeighborList;
class ServoPlant;
class StepPath;
class CheckpointWriter;
class CheckpointReader;

/// How often one servo loop of the present stage ran and how often its output sat at its cap.
struct ServoReport {
    std::string loop;            ///< "cell.xx", "cell.yy", "cell.xy", "cell.pressure" or "wall.NAME"
    std::int64_t steps = 0;
    std::int64_t capped_steps = 0;
    std::int64_t capped_after_settle = 0;  ///< of those, after the target was first reached
};

struct SimulationOptions {
    double skin_fraction = 0.3;  ///< Verlet skin as a fraction of the smallest radius
    int threads = 1;             ///< force evaluation threads; results are bit-identical for any count
    /// Run the plain serial reference loops (docs/design.md, principle 7) instead of the optimised,
    /// threaded path. Both give bit-identical results (tests/regression/test_determinism.cpp).
    bool reference = false;
    /// On the optimised path, use the AVX-512 kernels where the build targets a processor
    /// with them (-march=native): the same bits as the scalar loops, 8 pairs or 4 disks at a
    /// time. Off: the optimised scalar loops (tests run both).
    bool simd = true;
    /// Whether this build has the AVX-512 kernels at all (built with -march=native on a
    /// processor that has AVX-512); without them `simd` changes nothing.
    static bool simd_kernels_built();

    /// `base` with the test hooks of the environment applied (tests/CMakeLists.txt runs the
    /// suite three ways with them): DEMBOND_REFERENCE_PATH=1 sets `reference`, DEMBOND_THREADS=N
    /// sets `threads` (an integer in [1, 256], else std::invalid_argument naming the variable),
    /// DEMBOND_SIMD=0 clears `simd`. The only place the library reads them; the CLI and the
    /// tests call it, a Simulation never does.
    static SimulationOptions from_environment(SimulationOptions base);
    static SimulationOptions from_environment();  ///< the defaults with the hooks applied
};

class Simulation {
public:
    Simulation(World world, SimulationOptions options = {});
    ~Simulation();
    Simulation(Simulation&&) noexcept;
    Simulation& operator=(Simulation&&) noexcept;

    World& world() { return world_; }
    const World& world() const { return world_; }

    /// The controls of the current stage. Resets the servos' memory (integrals and counts).
    void set_controls(const Controls& controls);
    const Controls& controls() const { return controls_; }

    /// Largest stable time step: sqrt(m/k) over the stiffest spring of each disk, for
    /// translation and rotation, contacts and bonds (docs/model.md §2), times `safety`.
    double stable_time_step(double safety) const;

    /// Advances the world by one step of world().dt.
    void step();

    /// The stress sums of eq. 6 from the last force evaluation.
    const StressSums& stress_sums() const { return stress_; }
    /// Average stress of eq. 6 (tension positive), total and parts, over measurement_volume.
    Mat2 average_stress() const;
    Mat2 average_contact_stress() const;
    Mat2 average_bond_stress() const;
    std::size_t touching_pairs() const { return touching_; }
    /// The servo loops of the present stage: steps run and steps at the cap.
    std::vector<ServoReport> servo_reports() const;
    /// Length along each controlled wall (parallel to Controls::walls) of the disks touching
    /// it at the last control step, m (0 for walls without a stress servo).
    const std::vector<double>& wall_contact_lengths() const { return wall_lengths_; }

    /// Re-evaluates forces at the current state without advancing (after set-up or edits).
    void refresh_forces();
    std::int64_t neighbor_rebuilds() const;

    /// A checkpoint's part (src/run/stage/checkpoint.cpp): the World, the servo loops' memory, the
    /// neighbour list's reference and the last stresses. load_state restores it after
    /// set_controls with the stage's controls; the next steps give the same bits.
    void save_state(CheckpointWriter& out) const;
    void load_state(CheckpointReader& in);

    /// The step's path (src/engine/step_path.hpp: the reference loops or the fast path), for
    /// tests that reach into it.
    StepPath& path() { return *path_; }

private:
    /// Stage 3: the path's contacts and bonds, then the walls. `advance`: a step's force
    /// evaluation (displacement increments dt v, dissipated energies counted); else the forces
    /// of the present configuration (no increments, no energies).
    void compute_forces(bool advance);
    void wall_forces(double dt);
    void applied_force_work();
    void control_cell();
    struct PlantNeed {
        bool plant = false, components = false;
    };
    PlantNeed plant_need() const;
    void control_walls(double dt);
    /// The memo of the exact damage law's factors (made when first needed), or null when no
    /// bond material uses that law.
    DamageFactorMemo* exact_damage_memo();

    World world_;
    SimulationOptions options_;
    Controls controls_;
    std::unique_ptr<NeighborList> neighbors_;
    std::unique_ptr<StepPath> path_;           ///< the reference loops or the fast path, chosen once
    StressSums stress_;
    std::size_t touching_ = 0;
    std::vector<std::uint8_t> prescribed_;     ///< per disk: index+1 of its prescribed-velocity control, 0 if free
    std::vector<Vec2> applied_;                ///< per disk: its share of the stage's group forces (empty: none)
    std::vector<std::uint8_t> bond_broken_;    ///< scratch flags for this step's breaks
    std::unique_ptr<DamageFactorMemo> damage_memo_;  ///< derived, never saved: see exact_damage_memo
    std::unique_ptr<ServoPlant> plant_;        ///< the cell servos' plant and its scratch (derived, never saved)
    bool plant_pair_terms_given_ = false;      ///< the last force pass wrote the plant's pair terms (compute_forces)
    std::array<ServoLoop, 4> cell_loops_;      ///< xx, yy, xy, pressure
    std::vector<ServoLoop> wall_loops_;        ///< parallel to controls_.walls
    std::vector<double> wall_lengths_;         ///< parallel to controls_.walls
};

}  // namespace dembond
