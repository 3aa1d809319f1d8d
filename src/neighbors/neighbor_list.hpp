// Verlet half-list of candidate contact pairs built from a cell grid, so that its cost
// grows linearly with the number of disks. The grid lives in fractional coordinates of
// the simulation cell, so it works for sheared periodic cells too; pairs are found through
// Cell::minimum_image like everything else.
#pragma once

#include <cstdint>
#include <vector>

#include "dembond/world.hpp"

namespace dembond {

class ThreadPool;
class CheckpointWriter;
class CheckpointReader;

class NeighborList {
public:
    explicit NeighborList(double skin) : skin_(skin) {}

    /// Rebuilds the pair list when any pair may have closed the skin since the last
    /// build (non-affine displacements plus the cell's own deformation). Carries the
    /// contact history of surviving pairs over. Returns true if it rebuilt.
    bool update(World& world, bool force = false);

    /// The same decision as update() from the largest squared displacement of the disks
    /// computed elsewhere (the threaded path folds it into the integration loop):
    /// max_move2 = max over disks of displacement2(world, k).
    bool update_with(World& world, double max_move2);
    /// The squared non-affine displacement of disk k since the last build: where the disk
    /// is against where the cell carried its position at the build.
    double displacement2(const World& world, std::size_t k) const {
        return displacement2(world.cell, world.disks.position[k], k);
    }
    /// The same for disk k at position x in the cell `cell`.
    double displacement2(const Cell& cell, Vec2 x, std::size_t k) const {
        return displacement2(cell, x, reference_fractional_[k]);
    }
    /// The same from the disk's fractional position at the build (reference_fractional()),
    /// in a cell of kind K.
    template <CellKind K = CellKind::general>
    static double displacement2(const Cell& cell, Vec2 x, Vec2 reference_fractional) {
        return norm2(cell.minimum_image_as<K>(x - cell.cartesian(reference_fractional)));
    }
    /// Fractional positions of the disks at the last build.
    const std::vector<Vec2>& reference_fractional() const { return reference_fractional_; }
    /// Whether the list was built for this many disks (else displacement2 is meaningless).
    bool tracks(const World& world) const { return reference_fractional_.size() == world.disks.size(); }

    /// Threads for the neighbour search (the list is the same for any count); null: one.
    void set_pool(ThreadPool* pool) { pool_ = pool; }

    double skin() const { return skin_; }
    std::int64_t rebuilds() const { return rebuilds_; }

    /// The reference of the rebuild test and the rebuild count, for a checkpoint (the pair
    /// list itself is in the World): src/run/stage/checkpoint.cpp.
    void save(CheckpointWriter& out) const;
    void load(CheckpointReader& in);

private:
    bool needs_rebuild(const World& world) const;
    bool rebuild_due(const World& world, double max_move2) const;
    void build(World& world);
    void build_brute_force(const World& world, std::vector<std::int32_t>& pi, std::vector<std::int32_t>& pj) const;
    /// Sets up the cell grid; false if the cells would be too few for it (use brute force).
    bool make_grid(const World& world);
    /// Candidates j > i of disk i within reach, sorted, into `found`.
    void find_partners(const World& world, std::size_t i, std::vector<std::int32_t>& found) const;
    void build_grid(World& world);
    /// build_grid's two cases over the disk ranges [first[r], first[r + 1]): a list made from
    /// nothing, and a list made again with the history of the pairs that stay.
    void first_build(World& world, const std::vector<std::size_t>& first);
    void rebuild(World& world, const std::vector<std::size_t>& first);

    double skin_;
    ThreadPool* pool_ = nullptr;
    std::int64_t rebuilds_ = 0;
    std::vector<Vec2> reference_fractional_;  ///< fractional positions at the last build
    Mat2 reference_h_;
    double max_radius_ = 0.0;
    // grid (valid during a build)
    double lo_[2] = {0.0, 0.0}, extent_[2] = {1.0, 1.0};
    int nc_[2] = {1, 1};
    bool wrap_[2] = {false, false};
    std::vector<std::int32_t> cell_start_, cell_disks_;
};

}  // namespace dembond
