// Blow-up detection (docs/reliability.md): after every step, one pass over the disk arrays
// that stops a diverging run at the step where it goes wrong, naming the disk, the quantity
// and its value, instead of letting infinities and NaNs fill series.csv.
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "dembond/world.hpp"

namespace dembond {

struct HealthLimits {
    /// The most a disk may move in one step relative to the mean field (|v| dt), as a
    /// fraction of its radius. An explicit step that moves a disk by half its radius has
    /// left the range where the contact and bond springs are integrated stably.
    double max_step_fraction = 0.5;
    /// The same fraction bounds the other two motions a step can give a disk, which the
    /// displacement alone did not see (a wall driven through a sample ended "ok" with
    /// p = 2e303 Pa and spins of 32 rad per step): its spin, |omega| dt, the distance its rim
    /// turns in a step as a fraction of its radius; and the kick of its force, |F| dt^2 / m,
    /// and of its moment, |M| dt^2 / I, the displacement and rotation that one step's force
    /// and moment alone add in the next step. A spring integrated stably (omega_k dt < 2)
    /// gives |F| dt^2 / m = (omega_k dt)^2 overlap, so a kick above half the radius means an
    /// overlap of many radii at the stable step; this bounds the contact and bond forces, and
    /// with them the stress, which is their sum.
    /// Along an axis that is not periodic, a disk farther than this many times the initial
    /// extent of the packing (bounding box of the disks, at least the cell) from its centre
    /// has left the domain.
    double domain_factor = 1000.0;
};

/// Thrown when a check fails; the message names the step, the disk, the quantity and its value.
struct RunDiverged : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class HealthMonitor {
public:
    /// Takes the domain bound from the world as it is before the first step.
    explicit HealthMonitor(const World& w, HealthLimits limits = {});

    /// Every disk's position, velocity, angular velocity, force and moment finite, its step
    /// |v| dt, spin |omega| dt and kicks |F| dt^2 / m, |M| dt^2 / I within the limit (of its
    /// radius; in radians for the spins), and its position inside the bound of an open axis; and
    /// no two active walls that face each other crossed; else
    /// throws RunDiverged. One vectorisable pass; the slow search for the culprit only
    /// runs when the pass fails.
    void check_step(const World& w) const;

    /// The energy columns of a series row (ke, e_*, w_*) finite; else throws RunDiverged.
    void check_row(const World& w, const std::vector<std::string>& names, const std::vector<double>& values) const;

    /// Whether `name` is one of the energy columns check_row reads.
    static bool is_energy_column(const std::string& name);

    /// The domain bound (taken from the first world), for a checkpoint.
    template <class Out>
    void save(Out& out) const { out.put(lo_[0]), out.put(lo_[1]), out.put(hi_[0]), out.put(hi_[1]); }
    template <class In>
    void load(In& in) { in.get(lo_[0]), in.get(lo_[1]), in.get(hi_[0]), in.get(hi_[1]); }

private:
    [[noreturn]] void report(const World& w) const;
    HealthLimits limits_;
    double lo_[2], hi_[2];  ///< bound per axis; +-infinity along a periodic one
};

}  // namespace dembond
