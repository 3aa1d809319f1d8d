#include "neighbors/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "core/parallel.hpp"

namespace dembond {

namespace {
// Disks per thread below which the neighbour search stays on one thread.
constexpr std::size_t kMinDisksPerThread = 4096;
}  // namespace

bool NeighborList::rebuild_due(const World& world, double max_move2) const {
    // The cell's deformation since the build, F - I with F = h h_ref^-1, changes a branch
    // vector of length l by at most |F - I| l (Frobenius norm bounds the spectral one).
    const Mat2 F = world.cell.h() * reference_h_.inverse();
    const Mat2 G = F - Mat2::identity();
    const double cell_part = std::sqrt(G.xx * G.xx + G.xy * G.xy + G.yx * G.yx + G.yy * G.yy) *
                             (2.0 * max_radius_ + skin_);
    return 2.0 * std::sqrt(max_move2) + cell_part >= skin_;
}

bool NeighborList::needs_rebuild(const World& world) const {
    if (!tracks(world)) return true;
    double max_move2 = 0.0;
    for (std::size_t k = 0; k < world.disks.size(); ++k) max_move2 = std::max(max_move2, displacement2(world, k));
    return rebuild_due(world, max_move2);
}

bool NeighborList::update(World& world, bool force) {
    if (!force && !needs_rebuild(world)) return false;
    build(world);
    return true;
}

bool NeighborList::update_with(World& world, double max_move2) {
    if (tracks(world) && !rebuild_due(world, max_move2)) return false;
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

    if (n >= 2 && make_grid(world)) {
        build_grid(world);
    } else {
        std::vector<std::int32_t> pi, pj;
        if (n >= 2) build_brute_force(world, pi, pj);
        // Carry the contact history over: both lists are sorted by (i, j).
        auto& old = world.pairs;
        std::vector<double> shear(pi.size(), 0.0), rolling(pi.size(), 0.0);
        std::size_t o = 0;
        for (std::size_t k = 0; k < pi.size() && o < old.size(); ++k) {
            while (o < old.size() && (old.i[o] < pi[k] || (old.i[o] == pi[k] && old.j[o] < pj[k]))) ++o;
            if (o < old.size() && old.i[o] == pi[k] && old.j[o] == pj[k]) {
                shear[k] = old.shear_force[o];
                rolling[k] = old.rolling_moment[o];
            }
        }
        old.i = std::move(pi);
        old.j = std::move(pj);
        old.shear_force = std::move(shear);
        old.rolling_moment = std::move(rolling);
    }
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

bool NeighborList::make_grid(const World& world) {
    const std::size_t n = world.disks.size();
    const Cell& cell = world.cell;
    const double cutoff = 2.0 * max_radius_ + skin_;

    // Grid extent per axis in fractional coordinates: [0, 1) along a periodic axis, the
    // disks' range along an open one. Grid spacing at least `cutoff` in real distance.
    for (int a = 0; a < 2; ++a) {
        wrap_[a] = cell.periodic(a);
        const double width = cell.perpendicular_width(a);
        if (wrap_[a]) {
            lo_[a] = 0.0;
            extent_[a] = 1.0;
            nc_[a] = static_cast<int>(std::floor(width / cutoff));
        } else {
            double smin = 1e300, smax = -1e300;
            for (std::size_t k = 0; k < n; ++k) {
                const double s = a == 0 ? reference_fractional_[k].x : reference_fractional_[k].y;
                smin = std::min(smin, s);
                smax = std::max(smax, s);
            }
            lo_[a] = smin;
            extent_[a] = std::max(smax - smin, 1e-300);
            nc_[a] = std::max(1, static_cast<int>(std::floor(extent_[a] * width / cutoff)));
        }
        // Along a periodic axis the 3 neighbouring cells must be distinct; also keep the
        // grid no larger than about the number of disks.
        if (wrap_[a] && nc_[a] < 3) return false;
        nc_[a] = std::min(nc_[a], std::max(1, static_cast<int>(2 * std::sqrt(static_cast<double>(n)))));
        if (wrap_[a] && nc_[a] < 3) nc_[a] = 3;  // still valid: cells only get larger than the cutoff
    }

    // Counting sort of the disks by cell; within a cell they stay in index order.
    auto cell_of = [&](std::size_t k) {
        int c[2];
        for (int a = 0; a < 2; ++a) {
            double s = (a == 0 ? reference_fractional_[k].x : reference_fractional_[k].y) - lo_[a];
            if (wrap_[a]) s -= std::floor(s);
            c[a] = std::clamp(static_cast<int>(s / extent_[a] * nc_[a]), 0, nc_[a] - 1);
        }
        return c[0] + nc_[0] * c[1];
    };
    const int ncells = nc_[0] * nc_[1];
    cell_start_.assign(static_cast<std::size_t>(ncells) + 1, 0);
    for (std::size_t k = 0; k < n; ++k) ++cell_start_[static_cast<std::size_t>(cell_of(k)) + 1];
    for (int c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_disks_.resize(n);
    {
        std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t k = 0; k < n; ++k) cell_disks_[fill[cell_of(k)]++] = static_cast<std::int32_t>(k);
    }
    return true;
}

void NeighborList::find_partners(const World& world, std::size_t i, std::vector<std::int32_t>& found) const {
    const auto& d = world.disks;
    const Cell& cell = world.cell;
    int c[2];
    for (int a = 0; a < 2; ++a) {
        double s = (a == 0 ? reference_fractional_[i].x : reference_fractional_[i].y) - lo_[a];
        if (wrap_[a]) s -= std::floor(s);
        c[a] = std::clamp(static_cast<int>(s / extent_[a] * nc_[a]), 0, nc_[a] - 1);
    }
    const Vec2 xi = d.position[i];
    const double ri = d.radius[i];
    found.clear();
    for (int dy = -1; dy <= 1; ++dy) {
        int y = c[1] + dy;
        if (wrap_[1]) y = (y + nc_[1]) % nc_[1];
        else if (y < 0 || y >= nc_[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
            int x = c[0] + dx;
            if (wrap_[0]) x = (x + nc_[0]) % nc_[0];
            else if (x < 0 || x >= nc_[0]) continue;
            const int cc = x + nc_[0] * y;
            for (int s = cell_start_[cc]; s < cell_start_[cc + 1]; ++s) {
                const std::int32_t j = cell_disks_[s];
                if (static_cast<std::size_t>(j) <= i) continue;
                const Vec2 b = cell.minimum_image(d.position[j] - xi);
                const double reach = ri + d.radius[j] + skin_;
                if (norm2(b) < reach * reach) found.push_back(j);
            }
        }
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
}

// The new list replaces the old one in its own arrays, disk by disk in index order, with
// the history of surviving pairs merged in (both lists are sorted by (i, j)): the entries
// of disk i are written once the old entries of disks up to i have been read, and wait in a
// small queue while the new list runs ahead of the old one. So a rebuild needs no second
// copy of the list (the peak memory per disk stays low; docs/performance.md). The disks are
// split into ranges searched in parallel: the first range works in place, the others into
// buffers appended afterwards; the list is the same for any number of threads.
namespace {
// The entries of a range's new list that wait to be written: appended in order, read from head.
struct PairQueue {
    std::vector<std::int32_t> i, j;
    std::vector<double> shear, rolling;
    std::size_t head = 0;
    std::size_t size() const { return i.size() - head; }
    void push(std::int32_t a, std::int32_t b, double h, double m) {
        i.push_back(a);
        j.push_back(b);
        shear.push_back(h);
        rolling.push_back(m);
    }
    void reserve(std::size_t n) {
        i.reserve(n);
        j.reserve(n);
        shear.reserve(n);
        rolling.reserve(n);
    }
    // drops what was read once it is most of the queue (the queue stays short)
    void compact() {
        if (head <= 4096 || head * 2 <= i.size()) return;
        const auto read = static_cast<std::ptrdiff_t>(head);
        i.erase(i.begin(), i.begin() + read);
        j.erase(j.begin(), j.begin() + read);
        shear.erase(shear.begin(), shear.begin() + read);
        rolling.erase(rolling.begin(), rolling.begin() + read);
        head = 0;
    }
};

void write_pair(PairArrays& P, std::size_t w, std::int32_t i, std::int32_t j, double shear, double rolling) {
    P.i[w] = i;
    P.j[w] = j;
    P.shear_force[w] = shear;
    P.rolling_moment[w] = rolling;
}
}  // namespace

void NeighborList::build_grid(World& world) {
    const std::size_t n = world.disks.size();
    const std::size_t threads = pool_ ? static_cast<std::size_t>(pool_->threads()) : 1;
    const int ranges = static_cast<int>(std::clamp<std::size_t>(n / kMinDisksPerThread, 1, threads));
    std::vector<std::size_t> first(static_cast<std::size_t>(ranges) + 1);
    for (int r = 0; r <= ranges; ++r) first[r] = range_start(n, ranges, r);
    if (world.pairs.size() == 0) first_build(world, first);
    else rebuild(world, first);
}

// First build: count, size the arrays exactly, fill.
void NeighborList::first_build(World& world, const std::vector<std::size_t>& first) {
    auto& P = world.pairs;
    const int ranges = static_cast<int>(first.size()) - 1;
    std::vector<std::size_t> count(static_cast<std::size_t>(ranges) + 1, 0);
    parallel_ranges(pool_, ranges, [&](int r) {
        std::vector<std::int32_t> found;
        std::size_t c = 0;
        for (std::size_t i = first[r]; i < first[r + 1]; ++i) {
            find_partners(world, i, found);
            c += found.size();
        }
        count[r + 1] = c;
    });
    for (int r = 0; r < ranges; ++r) count[r + 1] += count[r];
    P.i.resize(count[ranges]);
    P.j.resize(count[ranges]);
    P.shear_force.assign(count[ranges], 0.0);
    P.rolling_moment.assign(count[ranges], 0.0);
    parallel_ranges(pool_, ranges, [&](int r) {
        std::vector<std::int32_t> found;
        std::size_t w = count[r];
        for (std::size_t i = first[r]; i < first[r + 1]; ++i) {
            find_partners(world, i, found);
            for (std::int32_t j : found) {
                P.i[w] = static_cast<std::int32_t>(i);
                P.j[w] = j;
                ++w;
            }
        }
    });
}

// A rebuild: each range merges its disks' new partners with the old entries' history; range 0
// writes in place, behind its reading, the others into queues appended afterwards in range order.
void NeighborList::rebuild(World& world, const std::vector<std::size_t>& first) {
    auto& P = world.pairs;
    const int ranges = static_cast<int>(first.size()) - 1;
    // Where the old entries of each range begin (the old list is sorted by i).
    std::vector<std::size_t> old_first(static_cast<std::size_t>(ranges) + 1);
    for (int r = 0; r <= ranges; ++r)
        old_first[r] = r == ranges ? P.size()
                                   : static_cast<std::size_t>(std::lower_bound(P.i.begin(), P.i.end(),
                                                                               static_cast<std::int32_t>(first[r])) -
                                                              P.i.begin());
    std::vector<PairQueue> queue(static_cast<std::size_t>(ranges));
    std::size_t written = 0;  // entries of range 0 already in place
    parallel_ranges(pool_, ranges, [&](int r) {
        PairQueue& out = queue[r];
        if (r > 0) {
            const std::size_t expected = old_first[r + 1] - old_first[r];
            out.reserve(expected + expected / 16 + 16);
        }
        std::vector<std::int32_t> found;
        std::vector<double> carried, carried_rolling;
        std::size_t o = old_first[r], w = old_first[r];  // w: in-place write position (range 0 only)
        const std::size_t old_end = old_first[r + 1];
        for (std::size_t i = first[r]; i < first[r + 1]; ++i) {
            find_partners(world, i, found);
            while (o < old_end && static_cast<std::size_t>(P.i[o]) < i) ++o;
            std::size_t e = o;
            while (e < old_end && static_cast<std::size_t>(P.i[e]) == i) ++e;
            carried.assign(found.size(), 0.0);
            carried_rolling.assign(found.size(), 0.0);
            for (std::size_t q = o, f = 0; f < found.size(); ++f) {
                while (q < e && P.j[q] < found[f]) ++q;
                if (q < e && P.j[q] == found[f]) {
                    carried[f] = P.shear_force[q];
                    carried_rolling[f] = P.rolling_moment[q];
                }
            }
            o = e;  // the old entries of disk i are read: their slots may be overwritten
            for (std::size_t f = 0; f < found.size(); ++f) {
                if (r == 0 && out.size() == 0 && w < o)
                    write_pair(P, w++, static_cast<std::int32_t>(i), found[f], carried[f], carried_rolling[f]);
                else
                    out.push(static_cast<std::int32_t>(i), found[f], carried[f], carried_rolling[f]);
            }
            if (r == 0) {
                for (; out.size() > 0 && w < o; ++out.head)
                    write_pair(P, w++, out.i[out.head], out.j[out.head], out.shear[out.head], out.rolling[out.head]);
                out.compact();
            }
        }
        if (r == 0) written = w;
    });

    // Append what waited, in range order.
    std::size_t total = written;
    for (const PairQueue& b : queue) total += b.size();
    if (total > P.i.capacity()) {
        const std::size_t capacity = total + total / 32;
        P.i.reserve(capacity);
        P.j.reserve(capacity);
        P.shear_force.reserve(capacity);
        P.rolling_moment.reserve(capacity);
    }
    P.i.resize(total);
    P.j.resize(total);
    P.shear_force.resize(total);
    P.rolling_moment.resize(total);
    std::size_t w = written;
    for (const PairQueue& b : queue) {
        const auto h = static_cast<std::ptrdiff_t>(b.head), at = static_cast<std::ptrdiff_t>(w);
        std::copy(b.i.begin() + h, b.i.end(), P.i.begin() + at);
        std::copy(b.j.begin() + h, b.j.end(), P.j.begin() + at);
        std::copy(b.shear.begin() + h, b.shear.end(), P.shear_force.begin() + at);
        std::copy(b.rolling.begin() + h, b.rolling.end(), P.rolling_moment.begin() + at);
        w += b.size();
    }
}

}  // namespace dembond
