// Measurements of the assembly (docs/model.md §10, §13): the average stress of eq. 6 with its
// contact and bond parts, strains, energies, region velocities and clusters.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "dembond/world.hpp"

namespace dembond {

/// An axis-aligned rectangle in which the mean disk velocity is measured.
struct Region {
    std::string name;
    // unbounded where a side is not given
    double xmin = -std::numeric_limits<double>::infinity(), xmax = std::numeric_limits<double>::infinity();
    double ymin = -std::numeric_limits<double>::infinity(), ymax = std::numeric_limits<double>::infinity();
    bool contains(Vec2 p) const { return p.x >= xmin && p.x < xmax && p.y >= ymin && p.y < ymax; }
};

/// The two parts of eq. 6, summed over pairs as l (x) F with l the branch vector from the
/// first disk to the second and F the force on the first disk; divided by the volume this
/// is the average stress, tension positive (the per-particle sum of eq. 6).
struct StressSums {
    Mat2 contact;
    Mat2 bond;
};

/// Connected components of the intact-bond graph (docs/model.md §13).
struct Clusters {
    std::vector<std::int32_t> id;      ///< per disk: cluster number, or -1 if in no cluster of >= 2 disks
    std::vector<std::int32_t> sizes;   ///< per cluster number
    std::size_t count() const { return sizes.size(); }
};
Clusters find_clusters(const World& world);

/// Size and shape of one cluster (paper §3.2 ties the over-consolidated peak to more compact
/// clusters). Positions are unwrapped along the cluster's bonds with the cell's minimum image,
/// so a cluster cut by a periodic boundary is measured whole.
struct ClusterShape {
    std::int32_t size = 0;         ///< disks
    double gyration_radius = 0.0;  ///< m: sqrt(mean |x - centre|^2) over the disk centres
    Vec2 centre;                   ///< m: mean of the unwrapped centres, wrapped into the cell
    bool spans = false;            ///< a loop of bonds wraps around the periodic cell (percolates)
};
/// One entry per cluster number of `clusters` (same order).
std::vector<ClusterShape> cluster_shapes(const World& world, const Clusters& clusters);

/// Area over which eq. 6 is averaged: the cell area if any axis is periodic, else the
/// box between the active walls along each axis that has a pair of them, else the
/// bounding box of the disks.
double measurement_volume(const World& world);

/// Gap between a wall and the disk nearest to it along its normal, m: min over the disks of
/// (x - point) . normal - r (negative: an overlap; +inf without disks).
double wall_gap(const DiskArrays& disks, const Wall& wall);

double kinetic_energy(const World& world);
double bond_energy(const World& world);
/// Strain energy stored in the disk-disk contacts, J/m: the normal spring's integral over the
/// overlap and the shear spring's from its history, for the material's contact law.
double contact_energy(const World& world);
/// Mean velocity (with the mean field) of the disks whose centre lies in the region; 0 if none.
Vec2 region_mean_velocity(const World& world, const Region& region);

}  // namespace dembond
