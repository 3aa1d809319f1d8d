// Phase::integration (FastPath::integrate, integrate_disks): ReferencePath::integrate over disk
// ranges on the threads, with the damping and boundary work summed per block and then over the
// blocks in order, and the periodic wrap and the neighbour list's displacement test in the same
// pass. The AVX-512 kernel takes groups of 4 disks where it can (simd::IntegrateGroups).
#include <algorithm>
#include <cmath>

#include "engine/fast/common.hpp"
#include "engine/fast_path.hpp"
#include "engine/kernels.hpp"
#include "engine/simd.hpp"
#include "neighbors/neighbor_list.hpp"

namespace dembond {

namespace {

using namespace kernels;
using fast::B;

// ReferencePath::integrate for the disks [k0, k1), which start at a block boundary. kPlain: no
// prescribed disk, no local damping, no gravity (the common case, without their branches).
template <bool kPlain, CellKind K, bool kTrack>
IntegrateOut integrate_range(const IntegrateArgs& args, std::size_t k0, std::size_t k1) {
    const IntegrateArgs a = args;  // locals: nothing the loop stores can alias them
    Vec2* __restrict x = a.x;
    Vec2* __restrict v = a.v;
    double* __restrict w = a.w;
    double* __restrict th = a.th;
    const Vec2* __restrict f = a.f;
    const double* __restrict mo = a.mo;
    const double* __restrict im = a.im;
    const double* __restrict ii = a.ii;
    const double dt = a.dt, alpha = a.alpha, im0 = a.im0;
    const Mat2 L = a.L;
    const bool zero_L = is_zero(L);
    const Cell cell = a.cell;
    IntegrateOut out;
    simd::IntegrateGroups<kPlain, K, kTrack> groups(a);
    for (std::size_t b0 = k0; b0 < k1; b0 += B) {
        const std::size_t b1 = std::min(k1, b0 + B);
        double damping = 0.0, boundary = 0.0;
        groups.start_block(b0);
        for (std::size_t k = b0; k < b1; ++k) {
            if (groups.take(a, k, b1, out, damping)) {
                k += 3;
                continue;
            }
            out.nonuniform += im[k] != im0;
            Vec2 fk = f[k];
            // f + g m: with g = +0 and a finite positive mass, g m is +0 and needs no division
            if (a.no_gravity && im[k] > 1e-300 && im[k] < 1e300) fk = fk + Vec2{0.0, 0.0};
            else fk = fk + a.g * (1.0 / im[k]);
            double mom = mo[k];
            if constexpr (kPlain) {
                v[k] = velocity_step(v[k], fk, dt, im[k]);
                w[k] = spin_step(w[k], mom, dt, ii[k]);
            } else {
                if (a.pre[k]) {
                    const PrescribedVelocity& pv = a.pv[a.pre[k] - 1];
                    v[k] = pv.velocity;
                    w[k] = pv.omega;
                    // the agent holding the velocity supplies -f: its work on the assembly
                    boundary -= (dot(fk, pv.velocity) + mom * pv.omega) * dt;
                } else if (alpha > 0.0) {
                    const Vec2 fd{local_damping(alpha, fk.x, v[k].x), local_damping(alpha, fk.y, v[k].y)};
                    const double md = local_damping(alpha, mom, w[k]);
                    fk += fd;
                    mom += md;
                    const Vec2 v_new = velocity_step(v[k], fk, dt, im[k]);
                    const double w_new = spin_step(w[k], mom, dt, ii[k]);
                    damping -= damping_work(damping_power(fd.x, v[k].x, v_new.x), damping_power(fd.y, v[k].y, v_new.y),
                                            damping_spin_power(md, w[k], w_new), dt);
                    v[k] = v_new;
                    w[k] = w_new;
                } else {
                    v[k] = velocity_step(v[k], fk, dt, im[k]);
                    w[k] = spin_step(w[k], mom, dt, ii[k]);
                }
            }
            Vec2 xk = x[k] + plus_gradient(zero_L, v[k], L, x[k]) * dt;
            th[k] += w[k] * dt;
            if constexpr (K != CellKind::open) xk = cell.wrap_as<K>(xk);
            x[k] = xk;
            if constexpr (kTrack)
                out.max_move2 = std::max(out.max_move2, NeighborList::displacement2<K>(cell, xk, a.ref[k]));
        }
        a.block_damping[b0 / B] = damping;
        a.block_boundary[b0 / B] = boundary;
    }
    groups.finish(out);
    return out;
}

template <bool kPlain, CellKind K>
IntegrateOut integrate_kind(const IntegrateArgs& a, bool track, std::size_t k0, std::size_t k1) {
    return track ? integrate_range<kPlain, K, true>(a, k0, k1) : integrate_range<kPlain, K, false>(a, k0, k1);
}

// The cell's kind after this step's deformation decides the wrap and the images; an open
// cell is not wrapped (ReferencePath::integrate wraps only periodic cells).
template <bool kPlain>
IntegrateOut integrate_dispatch(const IntegrateArgs& a, bool track, std::size_t k0, std::size_t k1) {
    switch (a.cell.kind()) {
        case CellKind::open: return integrate_kind<kPlain, CellKind::open>(a, track, k0, k1);
        case CellKind::periodic_box: return integrate_kind<kPlain, CellKind::periodic_box>(a, track, k0, k1);
        default: return integrate_kind<kPlain, CellKind::general>(a, track, k0, k1);
    }
}

}  // namespace

void FastPath::integrate(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                         NeighborList& neighbors) {
    const double max_move2 = integrate_disks(world, controls, prescribed, neighbors);
    if (max_move2 >= 0.0) neighbors.update_with(world, max_move2);
    else neighbors.update(world);
}

double FastPath::integrate_disks(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                                 const NeighborList& neighbors) {
    auto& d = world.disks;
    const std::size_t n = d.size();
    IntegrateArgs a{};
    a.dt = world.dt;
    a.L = world.velocity_gradient;
    a.alpha = controls.local_damping;
    a.g = controls.gravity;
    a.no_gravity = a.g.x == 0.0 && a.g.y == 0.0 && !std::signbit(a.g.x) && !std::signbit(a.g.y);
    const Mat2& L = a.L;
    const bool deform = world.cell.any_periodic() || L.xx != 0.0 || L.xy != 0.0 || L.yx != 0.0 || L.yy != 0.0;
    a.cell = world.cell;
    if (deform) a.cell.deform(L, a.dt);
    const bool track = neighbors.tracks(world);
    const bool plain = controls.prescribed.empty() && !(a.alpha > 0.0) && a.no_gravity;

    const std::size_t nb = fast::blocks_of(n);
    block_damping_.assign(nb, 0.0);
    block_boundary_.assign(nb, 0.0);
    const int ranges = fast::range_count(threads_, n);
    range_max_.assign(static_cast<std::size_t>(ranges), 0.0);
    range_nonuniform_.assign(static_cast<std::size_t>(ranges), 0);
    fast::point_at_disks(a, d);
    a.th = d.theta.data();
    a.f = d.force.data();
    a.mo = d.moment.data();
    a.ii = d.inv_inertia.data();
    a.pre = prescribed.data();
    a.pv = controls.prescribed.data();
    a.ref = neighbors.reference_fractional().data();
    a.im0 = n ? d.inv_mass[0] : 0.0;
    a.simd = simd_;
    a.block_damping = block_damping_.data();
    a.block_boundary = block_boundary_.data();

    parallel_ranges(pool_.get(), ranges, [&](int r) {
        const std::size_t k0 = range_start(n, ranges, r, B), k1 = range_start(n, ranges, r + 1, B);
        const IntegrateOut o = plain ? integrate_dispatch<true>(a, track, k0, k1) : integrate_dispatch<false>(a, track, k0, k1);
        range_max_[r] = o.max_move2;
        range_nonuniform_[r] = o.nonuniform;
    });

    double damping = 0.0, boundary = 0.0;
    for (std::size_t b = 0; b < nb; ++b) {
        damping += block_damping_[b];
        boundary += block_boundary_[b];
    }
    world.damping_work += damping;
    world.boundary_work += boundary;
    std::size_t nonuniform = 0;
    for (std::size_t c : range_nonuniform_) nonuniform += c;
    uniform_mass_ = nonuniform == 0 ? 1 : 0;
    for (auto& wall : world.walls) {
        if (!wall.active) continue;
        // work done by the wall on the disks: minus the disks' force on it, times its motion
        world.boundary_work -= dot(wall.force, wall.velocity) * a.dt;
        wall.point += wall.velocity * a.dt;
    }
    if (deform) {
        world.cell = a.cell;
        const Mat2 sym{L.xx, 0.5 * (L.xy + L.yx), 0.5 * (L.xy + L.yx), L.yy};
        world.strain += sym * a.dt;
    }
    if (!track) return -1.0;
    double max_move2 = 0.0;
    for (double m : range_max_) max_move2 = std::max(max_move2, m);
    return max_move2;
}

}  // namespace dembond
