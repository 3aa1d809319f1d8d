// Verlet half-list of candidate contact pairs built from a cell grid, so that its cost
// grows linearly with the number of disks. The grid lives in fractional coordinates of
// the simulation cell, so it works for sheared periodic cells too; pairs are found through
// Cell::minimum_image like everything else.
#pragma once

#include <cstdint>
#include <vector>

#include "dembond/world.hpp"

namespace dembond {

class NeighborList {
public:
    explicit NeighborList(double skin) : skin_(skin) {}

    /// Rebuilds the pair list when any pair may have closed the skin since the last
    /// build (non-affine displacements plus the cell's own deformation). Carries the
    /// contact history of surviving pairs over. Returns true if it rebuilt.
    bool update(World& world, bool force = false);

    double skin() const { return skin_; }
    std::int64_t rebuilds() const { return rebuilds_; }

private:
    bool needs_rebuild(const World& world) const;
    void build(World& world);
    void build_brute_force(const World& world, std::vector<std::int32_t>& pi, std::vector<std::int32_t>& pj) const;
    void build_cells(const World& world, std::vector<std::int32_t>& pi, std::vector<std::int32_t>& pj);

    double skin_;
    std::int64_t rebuilds_ = 0;
    std::vector<Vec2> reference_fractional_;  ///< fractional positions at the last build
    Mat2 reference_h_;
    double max_radius_ = 0.0;
    // grid scratch
    std::vector<std::int32_t> cell_start_, cell_disks_, disk_cell_;
};

}  // namespace dembond
