#include "neighbors/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

namespace dembond {

bool NeighborList::needs_rebuild(const World& world) const {
    const auto& d = world.disks;
    if (reference_fractional_.size() != d.size()) return true;
    // The cell's deformation since the build, F - I with F = h h_ref^-1, changes a branch
    // vector of length l by at most |F - I| l (Frobenius norm bounds the spectral one).
    const Mat2 F = world.cell.h() * reference_h_.inverse();
    const Mat2 G = F - Mat2::identity();
    const double cell_part = std::sqrt(G.xx * G.xx + G.xy * G.xy + G.yx * G.yx + G.yy * G.yy) *
                             (2.0 * max_radius_ + skin_);
    double max_move2 = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        // non-affine displacement: where the disk is against where the cell carried it
        const Vec2 moved = world.cell.minimum_image(d.position[k] - world.cell.cartesian(reference_fractional_[k]));
        max_move2 = std::max(max_move2, norm2(moved));
    }
    return 2.0 * std::sqrt(max_move2) + cell_part >= skin_;
}

bool NeighborList::update(World& world, bool force) {
    if (!force && !needs_rebuild(world)) return false;
    build(world);
    return true;
}

void NeighborList::build(World& world) {
    const auto& d = world.disks;
    const std::size_t n = d.size();
    max_radius_ = 0.0;
    for (double r : d.radius) max_radius_ = std::max(max_radius_, r);
    reference_h_ = world.cell.h();
    reference_fractional_.resize(n);
    for (std::size_t k = 0; k < n; ++k) reference_fractional_[k] = world.cell.fractional(d.position[k]);

    std::vector<std::int32_t> pi, pj;
    build_cells(world, pi, pj);

    // Carry the contact history over: both lists are sorted by (i, j).
    auto& old = world.pairs;
    std::vector<double> shear(pi.size(), 0.0);
    std::size_t o = 0;
    for (std::size_t k = 0; k < pi.size() && o < old.size(); ++k) {
        while (o < old.size() && (old.i[o] < pi[k] || (old.i[o] == pi[k] && old.j[o] < pj[k]))) ++o;
        if (o < old.size() && old.i[o] == pi[k] && old.j[o] == pj[k]) shear[k] = old.shear_force[o];
    }
    old.i = std::move(pi);
    old.j = std::move(pj);
    old.shear_force = std::move(shear);
    ++rebuilds_;
}

void NeighborList::build_brute_force(const World& world, std::vector<std::int32_t>& pi,
                                     std::vector<std::int32_t>& pj) const {
    const auto& d = world.disks;
    const std::size_t n = d.size();
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const Vec2 b = world.cell.minimum_image(d.position[j] - d.position[i]);
            const double reach = d.radius[i] + d.radius[j] + skin_;
            if (norm2(b) < reach * reach) {
                pi.push_back(static_cast<std::int32_t>(i));
                pj.push_back(static_cast<std::int32_t>(j));
            }
        }
}

void NeighborList::build_cells(const World& world, std::vector<std::int32_t>& pi,
                               std::vector<std::int32_t>& pj) {
    const auto& d = world.disks;
    const std::size_t n = d.size();
    if (n < 2) return;
    const Cell& cell = world.cell;
    const double cutoff = 2.0 * max_radius_ + skin_;

    // Grid extent per axis in fractional coordinates: [0, 1) along a periodic axis, the
    // disks' range along an open one. Grid spacing at least `cutoff` in real distance.
    double lo[2], extent[2];
    int nc[2];
    bool wrap[2];
    for (int a = 0; a < 2; ++a) {
        wrap[a] = cell.periodic(a);
        const double width = cell.perpendicular_width(a);
        if (wrap[a]) {
            lo[a] = 0.0;
            extent[a] = 1.0;
            nc[a] = static_cast<int>(std::floor(width / cutoff));
        } else {
            double smin = 1e300, smax = -1e300;
            for (std::size_t k = 0; k < n; ++k) {
                const double s = a == 0 ? reference_fractional_[k].x : reference_fractional_[k].y;
                smin = std::min(smin, s);
                smax = std::max(smax, s);
            }
            lo[a] = smin;
            extent[a] = std::max(smax - smin, 1e-300);
            nc[a] = std::max(1, static_cast<int>(std::floor(extent[a] * width / cutoff)));
        }
        // Along a periodic axis the 3 neighbouring cells must be distinct; also keep the
        // grid no larger than about the number of disks.
        if (wrap[a] && nc[a] < 3) {
            build_brute_force(world, pi, pj);
            return;
        }
        nc[a] = std::min(nc[a], std::max(1, static_cast<int>(2 * std::sqrt(static_cast<double>(n)))));
        if (wrap[a] && nc[a] < 3) nc[a] = 3;  // still valid: cells only get larger than the cutoff
    }

    const int ncells = nc[0] * nc[1];
    disk_cell_.resize(n);
    cell_start_.assign(static_cast<std::size_t>(ncells) + 1, 0);
    for (std::size_t k = 0; k < n; ++k) {
        int c[2];
        for (int a = 0; a < 2; ++a) {
            double s = (a == 0 ? reference_fractional_[k].x : reference_fractional_[k].y) - lo[a];
            if (wrap[a]) s -= std::floor(s);
            c[a] = std::clamp(static_cast<int>(s / extent[a] * nc[a]), 0, nc[a] - 1);
        }
        disk_cell_[k] = c[0] + nc[0] * c[1];
        ++cell_start_[static_cast<std::size_t>(disk_cell_[k]) + 1];
    }
    for (int c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_disks_.resize(n);
    {
        std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t k = 0; k < n; ++k) cell_disks_[fill[disk_cell_[k]]++] = static_cast<std::int32_t>(k);
    }

    std::vector<std::int32_t> found;
    for (std::size_t i = 0; i < n; ++i) {
        const int ci = disk_cell_[i];
        const int cx = ci % nc[0], cy = ci / nc[0];
        found.clear();
        for (int dy = -1; dy <= 1; ++dy) {
            int y = cy + dy;
            if (wrap[1]) y = (y + nc[1]) % nc[1];
            else if (y < 0 || y >= nc[1]) continue;
            for (int dx = -1; dx <= 1; ++dx) {
                int x = cx + dx;
                if (wrap[0]) x = (x + nc[0]) % nc[0];
                else if (x < 0 || x >= nc[0]) continue;
                const int c = x + nc[0] * y;
                for (int s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
                    const std::int32_t j = cell_disks_[s];
                    if (static_cast<std::size_t>(j) <= i) continue;
                    const Vec2 b = cell.minimum_image(d.position[j] - d.position[i]);
                    const double reach = d.radius[i] + d.radius[j] + skin_;
                    if (norm2(b) < reach * reach) found.push_back(j);
                }
            }
        }
        std::sort(found.begin(), found.end());
        found.erase(std::unique(found.begin(), found.end()), found.end());
        for (std::int32_t j : found) {
            pi.push_back(static_cast<std::int32_t>(i));
            pj.push_back(j);
        }
    }
}

}  // namespace dembond
