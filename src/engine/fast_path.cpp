// See fast_path.hpp. The per-item arithmetic is in kernels.hpp (and kernels_avx512.hpp, 8 items
// at a time); this file runs it over ranges of disks, pairs and bonds and adds the forces and
// sums in the serial loops' order, so that the results are the same bits for any thread count.
#include "engine/fast_path.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "engine/cement_faces.hpp"
#include "engine/kernels.hpp"
#include "engine/kernels_avx512.hpp"
#include "contact/linear_contact.hpp"
#include "core/parallel.hpp"
#include "neighbors/neighbor_list.hpp"

namespace dembond {

namespace {

using namespace kernels;

constexpr std::size_t B = kReductionBlock;
// Disks per range below which one range (one thread) does the work.
constexpr std::size_t kMinDisksPerRange = 2 * kReductionBlock;

std::size_t blocks_of(std::size_t n) { return (n + B - 1) / B; }

int range_count(int threads, std::size_t n) {
    return static_cast<int>(std::clamp<std::size_t>(n / kMinDisksPerRange, 1, static_cast<std::size_t>(threads)));
}

struct RangeSums {
    Mat2 stress;
    double dissipated = 0.0, friction = 0.0;
};

// The accumulation of a range's touching pairs, in pair order: the force and moment of the
// current first disk held in registers, the sums per block of first disks.
struct PairAccumulator {
    PairAccumulator(Vec2* f, double* m, Mat2* bs, double* bd, double* bf)
        : force(f), moment(m), block_stress(bs), block_dissipated(bd), block_friction(bf) {}
    Vec2* __restrict force;
    double* __restrict moment;
    Mat2* block_stress;
    double* block_dissipated;
    double* block_friction;
    std::int32_t current = -1;  // the disk whose force and moment are held in fi, mi
    Vec2 fi;
    double mi = 0.0;
    std::size_t block = 0;
    bool have_block = false;
    RangeSums sums;

    void flush_block() {
        block_stress[block] = sums.stress;
        block_dissipated[block] = sums.dissipated;
        block_friction[block] = sums.friction;
        sums = RangeSums{};
    }
    // before a pair whose first disk is i
    void first_disk(std::int32_t i) {
        if (i == current) return;
        if (current >= 0) {
            force[current] = fi;
            moment[current] = mi;
        }
        current = i;
        fi = force[i];
        mi = moment[i];
        const std::size_t bi = static_cast<std::size_t>(i) / B;
        if (!have_block || bi != block) {
            if (have_block) flush_block();
            block = bi;
            have_block = true;
        }
    }
    void finish() {
        if (current >= 0) {
            force[current] = fi;
            moment[current] = mi;
        }
        if (have_block) flush_block();
    }
};

// The pairs [k0, k1) owned by a range whose disks end at disk_end: forces on both disks (on
// the second only if the range owns it), histories, and the block sums. The AVX-512 kernels
// are the linear law's; a Hertz-Mindlin contact takes the scalar loop (its law has a square
// root and a power per pair, and no vector form yet: docs/adding-a-law.md).
template <bool kEnergy, CellKind K, ContactModel M>
std::size_t contact_range(const ContactSetup& setup, std::size_t k0, std::size_t k1, std::size_t disk_end,
                          double* __restrict history, Vec2* __restrict force, double* __restrict moment,
                          Mat2* block_stress, double* block_dissipated, double* block_friction) {
    const ContactSetup s = setup;  // a local copy: nothing the loop stores can alias it
    PairAccumulator acc(force, moment, block_stress, block_dissipated, block_friction);
    std::size_t touching = 0;
#if DEMBOND_AVX512
    if constexpr (K != CellKind::general && M == ContactModel::linear) {
        // the kernel has no rolling resistance yet: such pairs take the scalar loop
        if (s.simd && !s.rolling.on()) {
            ContactStage st;
            for (std::size_t c0 = k0; c0 < k1; c0 += ContactStage::kChunk) {
                const std::size_t c1 = std::min(k1, c0 + ContactStage::kChunk);
                const std::size_t m = touching_pass_avx512<K>(s, c0, c1, history, st);
                touching += m;
                touching_law_avx512<kEnergy>(s, m, history, st);
                for (std::size_t q = 0; q < m; ++q) {
                    const std::int32_t i = st.i[q], j = st.j[q];
                    acc.first_disk(i);
                    if constexpr (kEnergy) {
                        acc.sums.dissipated += st.dis1[q];
                        acc.sums.friction += st.fric[q];
                        acc.sums.dissipated += st.dis2[q];
                    }
                    history[st.k[q]] = st.history[q];
                    const Vec2 fj{st.fx[q], st.fy[q]};
                    if (static_cast<std::size_t>(j) < disk_end) {
                        force[j] += fj;
                        moment[j] -= st.mj[q];
                    }
                    acc.fi -= fj;
                    acc.mi -= st.mi[q];
                    acc.sums.stress += Mat2{st.sxx[q], st.sxy[q], st.syx[q], st.syy[q]};
                }
            }
            acc.finish();
            return touching;
        }
    }
#endif
    constexpr std::size_t kChunk = 256;
    std::int32_t idx[kChunk];
    Vec2 bs[kChunk];
    double d2s[kChunk], rss[kChunk];
    for (std::size_t c0 = k0; c0 < k1; c0 += kChunk) {
        const std::size_t c1 = std::min(k1, c0 + kChunk);
        // pass 1: which pairs touch (no branch per pair); the others forget their history
        std::size_t m = 0;
        for (std::size_t k = c0; k < c1; ++k) {
            const std::int32_t i = s.pi[k], j = s.pj[k];
            const Vec2 b = s.cell.minimum_image_as<K>(s.x[j] - s.x[i]);
            const double rsum = s.r[i] + s.r[j];
            const double dist2 = norm2(b);
            const bool touch = !(dist2 >= rsum * rsum);  // the serial loop's test, NaN included
            if constexpr (M == ContactModel::linear)
                if (s.plant_k_l2) s.plant_k_l2[k] = linear_contact_term(s.law.kn, dist2, rsum);
            idx[m] = static_cast<std::int32_t>(k);
            bs[m] = b;
            d2s[m] = dist2;
            rss[m] = rsum;
            m += touch ? 1 : 0;
            // separated pairs forget their history (+0 exactly, without a branch)
            history[k] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(history[k]) &
                                               (0 - static_cast<std::uint64_t>(touch)));
            if (s.rolling.on())
                s.rolling_moment[k] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(s.rolling_moment[k]) &
                                                            (0 - static_cast<std::uint64_t>(touch)));
        }
        touching += m;
        // pass 2: the touching pairs, in pair order
        for (std::size_t q = 0; q < m; ++q) {
            const std::size_t k = static_cast<std::size_t>(idx[q]);
            const std::int32_t i = s.pi[k], j = s.pj[k];
            acc.first_disk(i);
            const PairForce p =
                M == ContactModel::linear
                    ? touching_pair<kEnergy>(s, i, j, bs[q], d2s[q], rss[q], history[k],
                                             s.rolling.on() ? s.rolling_moment[k] : 0.0, acc.sums.dissipated,
                                             acc.sums.friction)
                    : touching_pair_hertz<kEnergy>(s, i, j, bs[q], d2s[q], rss[q], history[k], acc.sums.dissipated,
                                                   acc.sums.friction);
            history[k] = p.history;
            if (s.rolling.on()) s.rolling_moment[k] = p.rolling;
            if (static_cast<std::size_t>(j) < disk_end) {
                force[j] += p.fj;
                moment[j] -= p.mj;
            }
            acc.fi -= p.fj;
            acc.mi -= p.mi;
            acc.sums.stress += outer(bs[q], -p.fj);
        }
    }
    acc.finish();
    return touching;
}

}  // namespace

namespace {

// The disks' state that the integration and the contact kernels read (x, v, omega, 1/m).
template <class Kernel>
void point_at_disks(Kernel& k, DiskArrays& d) {
    k.x = d.position.data();
    k.v = d.velocity.data();
    k.w = d.omega.data();
    k.im = d.inv_mass.data();
}

}  // namespace

bool FastPath::simd_available() { return DEMBOND_AVX512 != 0; }

// The bonds of a chunk that the bond kernel declined and whose law may grow a crack: their
// kinematics, kept for the bond-order loop, and their laws, run together (own_bonds).
struct DeclinedBonds {
    std::vector<BondStepInput> steps;
    BondBatch batch;
};

void FastPath::invalidate() {
    prepared_version_ = -1;
    balanced_ = false;
    prepared_bonds_ = static_cast<std::size_t>(-1);
    uniform_mass_ = -1;
}

bool FastPath::masses_uniform(const World& world) const {
    const auto& im = world.disks.inv_mass;
    for (double m : im)
        if (m != im[0]) return false;
    return true;
}

// ---- 1. integration -------------------------------------------------------------------------

namespace {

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
#if DEMBOND_AVX512
    __m512d simd_max = _mm512_setzero_pd();
    constexpr bool kSimd = K != CellKind::general;
    const bool rectangular = kSimd && a.simd && cell.h().xy == 0.0 && cell.h().yx == 0.0;
    const bool simd = kPlain && rectangular;
    // the damped kernel: local damping, no gravity; groups with a prescribed disk go scalar
    const bool simd_damped = !kPlain && rectangular && alpha > 0.0 && a.no_gravity;
#endif
    for (std::size_t b0 = k0; b0 < k1; b0 += B) {
        const std::size_t b1 = std::min(k1, b0 + B);
        double damping = 0.0, boundary = 0.0;
#if DEMBOND_AVX512
        std::size_t group_end = b0;  // disks before it were declined by the kernel
#endif
        for (std::size_t k = b0; k < b1; ++k) {
#if DEMBOND_AVX512
            if constexpr (kSimd) {
                // 4 disks at a time; a group the kernel declines goes through the scalar body
                if (simd && k >= group_end && k + 4 <= b1) {
                    if (integrate4_avx512<K, kTrack>(a, k, out, simd_max)) {
                        k += 3;
                        continue;
                    }
                    group_end = k + 4;
                }
                if (simd_damped && k >= group_end && k + 4 <= b1) {
                    double work[4];
                    const bool free = !a.pre || (a.pre[k] | a.pre[k + 1] | a.pre[k + 2] | a.pre[k + 3]) == 0;
                    if (free && integrate4_avx512<K, kTrack, true>(a, k, out, simd_max, work)) {
                        for (double term : work) damping -= term;  // in disk order, as below
                        k += 3;
                        continue;
                    }
                    group_end = k + 4;
                }
            }
#endif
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
#if DEMBOND_AVX512
    if constexpr (kTrack && kSimd) {
        alignas(64) double lanes[8];
        _mm512_store_pd(lanes, simd_max);
        for (double m : lanes) out.max_move2 = std::max(out.max_move2, m);
    }
#endif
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

    const std::size_t nb = blocks_of(n);
    block_damping_.assign(nb, 0.0);
    block_boundary_.assign(nb, 0.0);
    const int ranges = range_count(threads_, n);
    range_max_.assign(static_cast<std::size_t>(ranges), 0.0);
    range_nonuniform_.assign(static_cast<std::size_t>(ranges), 0);
    point_at_disks(a, d);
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

// ---- 3. contacts ----------------------------------------------------------------------------

namespace {

// Items (pairs or bonds) sorted by first disk i, each with j > i, split by the disk ranges
// that start at disk_first (R + 1 entries, the last the disk count): `first`, the first item
// of each range (R + 1 entries); `incoming`, per range the items of earlier ranges whose
// second disk it holds, in item order.
void split_by_ranges(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                     const std::vector<std::size_t>& disk_first, std::vector<std::size_t>& first,
                     std::vector<std::vector<std::int32_t>>& incoming) {
    const int R = static_cast<int>(disk_first.size()) - 1;
    first.assign(static_cast<std::size_t>(R) + 1, i.size());
    for (int r = 0; r < R; ++r)
        first[r] = static_cast<std::size_t>(
            std::lower_bound(i.begin(), i.end(), static_cast<std::int32_t>(disk_first[r])) - i.begin());
    incoming.assign(static_cast<std::size_t>(R), {});
    if (R < 2) return;
    int ri = 0;
    for (std::size_t k = 0; k < i.size(); ++k) {
        while (ri + 1 < R && k >= first[ri + 1]) ++ri;
        const std::size_t jk = static_cast<std::size_t>(j[k]);
        if (jk < disk_first[ri + 1]) continue;
        const int rj = static_cast<int>(std::upper_bound(disk_first.begin(), disk_first.end(), jk) - disk_first.begin()) - 1;
        incoming[rj].push_back(static_cast<std::int32_t>(k));
    }
}

}  // namespace

void FastPath::prepare_contacts(const World& world, std::int64_t list_version) {
    const auto& P = world.pairs;
    const std::size_t n = world.disks.size();
    if (prepared_version_ == list_version && prepared_pairs_ == P.size() && prepared_disks_ == n) return;
    const int R = range_count(threads_, n);
    if (balanced_ && (prepared_disks_ != n || contact_ranges_ != R)) balanced_ = false;
    contact_ranges_ = R;
    // disk ranges at block boundaries with about the same number of pairs each, or of disks
    // when the pairs are fewer than the disks (a bonded sample with few contacts: the bonds,
    // which these ranges own too, are then the work); or the ones rebalance found, whose times
    // so far stay valid (a list rebuilt more often than rebalance looks must not starve it)
    if (!balanced_) {
        range_seconds_.assign(static_cast<std::size_t>(R), 0.0);
        timed_evaluations_ = 0;
        disk_first_.assign(static_cast<std::size_t>(R) + 1, n);
        disk_first_[0] = 0;
        for (int r = 1; r < R; ++r) {
            std::size_t start;
            if (P.size() >= n) {
                const std::size_t k = P.size() * static_cast<std::size_t>(r) / static_cast<std::size_t>(R);
                start = static_cast<std::size_t>(P.i[k]) / B * B;
            } else {
                start = range_start(n, R, r, B);
            }
            disk_first_[r] = std::clamp(start, disk_first_[r - 1], n);
        }
    }
    split_by_ranges(P.i, P.j, disk_first_, pair_first_, incoming_);
    prepared_version_ = list_version;
    prepared_pairs_ = P.size();
    prepared_disks_ = n;
    ++partition_;
}

// The disk ranges that take about the same share of the time measured in the second force phase:
// each range's time is taken as spread evenly over its disks, and the disks are cut again at
// equal shares, at the nearest block boundaries. The new cuts are kept where that model says the
// slowest range gets at least 3 % faster (the times of a shared machine are noisy, and a block
// is a coarse step on a small sample).
std::vector<std::size_t> FastPath::balanced_cuts(const std::vector<std::size_t>& first, const std::vector<double>& seconds) {
    const int R = static_cast<int>(seconds.size());
    double total = 0.0, slowest = 0.0;
    for (const double t : seconds) {
        total += t;
        slowest = std::max(slowest, t);
    }
    if (R < 2 || !(total > 0.0)) return first;
    const auto disks = [&](int r) { return static_cast<double>(first[r + 1] - first[r]); };
    // the modelled time of the disks [a, e)
    const auto time_of = [&](std::size_t a, std::size_t e) {
        double t = 0.0;
        for (int r = 0; r < R; ++r) {
            const std::size_t lo = std::max(a, first[r]), hi = std::min(e, first[r + 1]);
            if (hi > lo) t += seconds[r] * static_cast<double>(hi - lo) / disks(r);
        }
        return t;
    };
    std::vector<std::size_t> cut = first;
    int r = 0;
    double before = 0.0;  // the time of the ranges before r
    for (int c = 1; c < R; ++c) {
        const double target = total * c / R;
        while (r < R - 1 && before + seconds[r] < target) before += seconds[r++];
        const double share = seconds[r] > 0.0 ? std::clamp((target - before) / seconds[r], 0.0, 1.0) : 0.0;
        const double even = static_cast<double>(first[r]) + share * disks(r);
        const std::size_t block = static_cast<std::size_t>(std::llround(even / static_cast<double>(B)));
        cut[c] = std::clamp(block * B, cut[c - 1], first[R]);
    }
    double modelled = 0.0;
    for (int c = 0; c < R; ++c) modelled = std::max(modelled, time_of(cut[c], cut[c + 1]));
    return modelled < 0.97 * slowest ? cut : first;
}

// Every kBalanceEvery evaluations, the disk ranges move to balanced_cuts of the times measured
// since the last look. The work of a range is its pairs and bonds, and on a cemented sample
// mostly its growing cracks, which gather where the sample fails: counts of pairs or bonds do
// not see them. No result depends on the ranges (principle 7). Cuts asked for by cut_ranges
// replace them for the next evaluation.
void FastPath::rebalance(const World& world) {
    if (!requested_cuts_.empty()) {  // cut_ranges' cuts instead, checked
        const std::vector<std::size_t> cut = std::move(requested_cuts_);
        requested_cuts_.clear();
        const std::size_t n = world.disks.size();
        bool valid = cut.size() == static_cast<std::size_t>(contact_ranges_) + 1 && cut.front() == 0 && cut.back() == n;
        for (std::size_t c = 1; valid && c < cut.size(); ++c)
            valid = cut[c] >= cut[c - 1] && (cut[c] % B == 0 || cut[c] == n);
        if (!valid)
            throw std::invalid_argument("FastPath::cut_ranges: one cut more than the ranges, from 0 to the disk count, "
                                        "increasing, on multiples of kReductionBlock");
        use_cuts(world, cut);
        return;
    }
    constexpr int kBalanceEvery = 32;
    if (contact_ranges_ < 2 || ++timed_evaluations_ < kBalanceEvery) return;
    timed_evaluations_ = 0;
    const std::vector<std::size_t> cut = balanced_cuts(disk_first_, range_seconds_);
    std::fill(range_seconds_.begin(), range_seconds_.end(), 0.0);
    if (cut != disk_first_) use_cuts(world, cut);
}

void FastPath::use_cuts(const World& world, const std::vector<std::size_t>& cut) {
    disk_first_ = cut;
    split_by_ranges(world.pairs.i, world.pairs.j, disk_first_, pair_first_, incoming_);
    ++partition_;
    balanced_ = true;
}

void FastPath::cut_ranges(std::vector<std::size_t> first) { requested_cuts_ = std::move(first); }

// ---- 3. bonds: one bond, as ReferencePath::bond_forces evaluates it ---------------------------

namespace {

// The bond sums' blocks (reference_path.cpp): a new partial sum where the first disk's block
// changes or the bond index reaches a multiple of kReductionBlock.
struct BondPartials {
    std::vector<FastPath::BondPartial>* out = nullptr;
    FastPath::BondPartial current;
    std::size_t disk_block = static_cast<std::size_t>(-1);
    bool open = false;
    void at(std::size_t k, std::int32_t i) {
        const std::size_t db = static_cast<std::size_t>(i) / B;
        if (!open || k % B == 0 || db != disk_block) {
            if (open) out->push_back(current);
            current = FastPath::BondPartial{};
            disk_block = db;
            open = true;
        }
    }
    void finish() {
        if (open) out->push_back(current);
        open = false;
    }
};

// The disk whose force and moment a range's bond loop holds in registers: the bonds are
// sorted by first disk i and have j > i, so no other bond of the range touches them meanwhile.
struct HeldDisk {
    std::int32_t disk = -1;
    Vec2 f;
    double m = 0.0;
};

#if DEMBOND_AVX512
// The staged bonds [c0, c1) (each evaluated by bonds8_avx512 into st, whose first entry is
// bond `staged_from`), added in bond order: the force on j (if the range owns it), the held
// first disk, the sums in their blocks.
void add_staged_bonds(const std::int32_t* __restrict bi, const std::int32_t* __restrict bj, std::size_t c0,
                      std::size_t c1, const BondStage& st, std::size_t staged_from, std::size_t disk_end,
                      Vec2* __restrict force, double* __restrict moment, HeldDisk& held, BondPartials& partials) {
    HeldDisk h = held;
    FastPath::BondPartial sum = partials.current;
    for (std::size_t k = c0; k < c1; ++k) {
        const std::size_t q = k - staged_from;
        const std::int32_t i = bi[k], j = bj[k];
        if (!partials.open || k % B == 0 || static_cast<std::size_t>(i) / B != partials.disk_block) {
            partials.current = sum;
            partials.at(k, i);
            sum = partials.current;
        }
        if (i != h.disk) {
            if (h.disk >= 0) {
                force[h.disk] = h.f;
                moment[h.disk] = h.m;
            }
            h.disk = i;
            h.f = force[i];
            h.m = moment[i];
        }
        sum.dissipated += st.dissipated[q];
        sum.stress += Mat2{st.sxx[q], st.sxy[q], st.syx[q], st.syy[q]};
        const Vec2 fj{st.fx[q], st.fy[q]};
        if (static_cast<std::size_t>(j) < disk_end) {
            force[j] += fj;
            moment[j] += st.mj[q];
        }
        h.f -= fj;
        h.m += st.mi[q];
    }
    partials.current = sum;
    held = h;
}
#endif

}  // namespace

// ---- 3. contacts and bonds ------------------------------------------------------------------

void FastPath::prepare_bonds(const World& world) {
    const auto& bd = world.bonds;
    const std::size_t n = world.disks.size();
    if (prepared_bonds_ == bd.size() && prepared_bond_disks_ == n && prepared_bond_partition_ == partition_) return;
    // sorted by first disk with i < j (bond_close_pairs and the lattices make them so): the
    // ranges of the contacts own them too; else a gather by disk
    bonds_sorted_ = true;
    for (std::size_t k = 0; k < bd.size() && bonds_sorted_; ++k)
        bonds_sorted_ = bd.i[k] < bd.j[k] && (k == 0 || bd.i[k - 1] <= bd.i[k]);
    const int R = contact_ranges_;
    bond_first_.assign(static_cast<std::size_t>(R) + 1, bd.size());
    bond_incoming_.assign(static_cast<std::size_t>(R), {});
    bond_offset_.clear();
    bond_entry_.clear();
    if (bonds_sorted_) {
        split_by_ranges(bd.i, bd.j, disk_first_, bond_first_, bond_incoming_);
    } else {
        bond_offset_.assign(n + 1, 0);
        for (std::size_t k = 0; k < bd.size(); ++k) {
            ++bond_offset_[static_cast<std::size_t>(bd.i[k]) + 1];
            ++bond_offset_[static_cast<std::size_t>(bd.j[k]) + 1];
        }
        for (std::size_t q = 0; q < n; ++q) bond_offset_[q + 1] += bond_offset_[q];
        bond_entry_.resize(2 * bd.size());
        std::vector<std::int32_t> fill(bond_offset_.begin(), bond_offset_.end() - 1);
        for (std::size_t k = 0; k < bd.size(); ++k) {
            bond_entry_[fill[bd.i[k]]++] = static_cast<std::int32_t>(2 * k);
            bond_entry_[fill[bd.j[k]]++] = static_cast<std::int32_t>(2 * k + 1);
        }
        bond_force_.resize(bd.size());
    }
    prepared_bonds_ = bd.size();
    prepared_bond_disks_ = n;
    prepared_bond_partition_ = partition_;
}

// One force evaluation's inputs, shared by its phases.
struct FastPath::Pass {
    ContactSetup contacts;
    std::vector<MaterialFlags> flags;  // per bond material
#if DEMBOND_AVX512
    BondMaterialLanes bond_lanes;      // the same, as the AVX-512 bond kernel reads them
#endif
    BondSetup bonds;
    Vec2* force;
    double* moment;
    double* history;        // the pairs' shear springs
    std::uint8_t* broken;   // per bond: broke in this evaluation
    std::int64_t step;
    double time;
    bool energy;
    bool scatter_bonds;     // bonds sorted by first disk: the contact ranges own them
    int bond_ranges;        // ranges of the bond evaluation (the contact ranges when scattered)

    // A new pass but for the per-material arrays, whose storage is kept for set_up to refill
    // (allocating them every evaluation was a visible part of a small sample's step).
    void renew() {
        std::vector<MaterialFlags> kept_flags = std::move(flags);
#if DEMBOND_AVX512
        BondMaterialLanes kept_lanes = std::move(bond_lanes);
#endif
        *this = Pass{};
        flags = std::move(kept_flags);
#if DEMBOND_AVX512
        bond_lanes = std::move(kept_lanes);
#endif
    }
};

// (here, where Pass is complete: the destructor of pass_ needs it)
FastPath::FastPath(int threads, bool simd) : threads_(std::max(1, threads)), simd_(simd && simd_available()) {
    if (threads_ > 1) pool_ = std::make_unique<ThreadPool>(threads_);
}

FastPath::~FastPath() = default;

void FastPath::set_up(Pass& p, World& world, const Controls& controls, const ForcePass& pass,
                      std::vector<std::uint8_t>& broken) {
    auto& d = world.disks;
    auto& P = world.pairs;
    auto& bd = world.bonds;
    const std::size_t n = d.size();
    const std::size_t nbonds = bd.size();
    broken.assign(nbonds, 0);

    const auto& mat = world.disk_material;
    ContactSetup& s = p.contacts;
    s.model = mat.contact_model;
    s.law = LinearContactLaw{mat.kn, mat.ks, mat.friction};
    s.hertz = hertz_mindlin_law(mat);
    s.rolling = rolling_resistance_law(mat);
    s.rolling_moment = P.rolling_moment.data();
    s.zeta_n = controls.viscous_damping.value_or(mat.damping_ratio);
    s.zeta_s = controls.viscous_damping.value_or(mat.shear_damping_ratio);
    s.dt = pass.dt;
    s.L = world.velocity_gradient;
    s.zero_L = is_zero(s.L);
    s.cell = world.cell;
    s.damped = s.zeta_n > 0.0 || s.zeta_s > 0.0;
    s.simd = simd_;
    s.n = n;
    if (s.damped && n > 0) {
        if (uniform_mass_ < 0) uniform_mass_ = masses_uniform(world) ? 1 : 0;
        s.uniform = uniform_mass_ == 1;
        if (s.uniform && s.model == ContactModel::linear) {
            const double meff = 1.0 / (d.inv_mass[0] + d.inv_mass[0]);
            s.cn = viscous_coefficient(s.zeta_n, meff, s.law.kn);
            s.cs = viscous_coefficient(s.zeta_s, meff, s.law.ks);
        }
    }
    uniform_mass_ = -1;  // the next step's integration checks again
    point_at_disks(s, d);
    s.r = d.radius.data();
    s.pi = P.i.data();
    s.pj = P.j.data();
    s.plant_k_l2 = s.model == ContactModel::linear ? pass.plant_pair_terms : nullptr;

    const auto& materials = world.bond_materials;
    p.flags.resize(materials.size());
    for (std::size_t q = 0; q < materials.size(); ++q)
        p.flags[q] = {visit_bond_law(materials[q], [](const TrentCement&) { return true; },
                                     [](const LinearBondSprings&) { return false; }),
                      materials[q].breakable,
                      controls.viscous_damping.value_or(materials[q].damping_ratio)};
#if DEMBOND_AVX512
    fill_bond_material_lanes(p.bond_lanes, materials, p.flags);
#endif
    p.bonds = BondSetup{bd.i.data(), bd.j.data(), bd.material.data(), bd.breakable.data(), bd.radius.data(),
                        bd.alpha.data(), bd.delta.data(), bd.rest_length.data(), bd.kn0.data(), bd.ks0.data(),
                        bd.kr0.data(), bd.beta.data(), bd.shear.data(), bd.rolling.data(), bd.fn.data(),
                        bd.fs.data(), bd.moment.data(), p.flags.data(), materials.data(), s.x, s.v, s.w, s.r, s.im,
                        s.L, s.zero_L, s.cell, s.dt, pass.damage_memo};
    if (pass.damage_memo) pass.damage_memo->resize(nbonds);
    p.force = d.force.data();
    p.moment = d.moment.data();
    p.history = P.shear_force.data();
    p.broken = broken.data();
    p.step = world.step;
    p.time = world.time;
    p.energy = pass.energy;
    p.scatter_bonds = nbonds > 0 && bonds_sorted_;
    p.bond_ranges = nbonds == 0 ? 0 : p.scatter_bonds ? contact_ranges_ : range_count(threads_, std::max(nbonds, n));

    const std::size_t nb = blocks_of(n);
    block_stress_.assign(nb, Mat2{});
    block_dissipated_.assign(nb, 0.0);
    block_friction_.assign(nb, 0.0);
    range_touching_.assign(static_cast<std::size_t>(contact_ranges_), 0);
    const std::size_t rb = static_cast<std::size_t>(std::max(p.bond_ranges, 1));
    range_partials_.resize(rb);
    range_released_.resize(rb);
    range_breaks_.resize(rb);
    range_broken_.assign(rb, 0);
    range_declined_.resize(rb);
    range_incoming_.resize(static_cast<std::size_t>(contact_ranges_));
    range_incoming_pairs_.resize(static_cast<std::size_t>(contact_ranges_));
    for (int r = 0; r < contact_ranges_; ++r) {
        range_incoming_pairs_[r].resize(incoming_[r].size());
        range_incoming_[r].resize(p.scatter_bonds ? bond_incoming_[r].size() : 0);
    }
}

// Phase 1: the pairs and bonds reaching into a range from earlier ones, from the state before
// the step (their owners update their histories and cracks in phase 2), evaluated for their
// force on j into range_incoming_pairs_ and range_incoming_. Which thread evaluates one does
// not matter; what its range adds, and in which order, is fixed in phase 2. So every list is
// shared out evenly among the ranges' threads, share t of `shares` taking its t-th part: a range that evaluated its own
// lists (the first has none) would leave the others waiting at the end of the phase, and no
// cut of the disks could balance that, since phase 2 is where the cut decides.
void FastPath::incoming(const Pass& p, int t, int shares) {
    const ContactSetup& s = p.contacts;
    const auto part = [&](std::size_t m, int q) {
        return m * static_cast<std::size_t>(q) / static_cast<std::size_t>(shares);
    };
    double unused_dissipated = 0.0, unused_friction = 0.0;
    for (int r = 1; r < contact_ranges_; ++r) {
        const std::vector<std::int32_t>& pairs = incoming_[r];
        std::vector<IncomingPair>& out = range_incoming_pairs_[r];
        for (std::size_t q = part(pairs.size(), t), q1 = part(pairs.size(), t + 1); q < q1; ++q) {
            const std::size_t k = static_cast<std::size_t>(pairs[q]);
            const std::int32_t i = s.pi[k], j = s.pj[k];
            const Vec2 b = s.cell.minimum_image(s.x[j] - s.x[i]);
            const double rsum = s.r[i] + s.r[j];
            const double dist2 = norm2(b);
            if (dist2 >= rsum * rsum) {
                out[q].touching = false;
                continue;
            }
            const PairForce f = touching_pair_of<false>(s, i, j, b, dist2, rsum, p.history[k],
                                                        s.rolling.on() ? s.rolling_moment[k] : 0.0, unused_dissipated,
                                                        unused_friction);
            out[q] = IncomingPair{f.fj, f.mj, true};
        }
        if (!p.scatter_bonds) continue;
        const std::vector<std::int32_t>& bonds = bond_incoming_[r];
        std::vector<IncomingBond>& in = range_incoming_[r];
        BondOut o;
        for (std::size_t q = part(bonds.size(), t), q1 = part(bonds.size(), t + 1); q < q1; ++q) {
            const std::int32_t kk = bonds[q];
            const bool intact = evaluate_bond<false>(p.bonds, static_cast<std::size_t>(kk), o);
            in[q] = IncomingBond{intact ? o.fj : Vec2{}, intact ? o.mj : 0.0, p.bonds.j[kk], intact};
        }
    }
}

// Phase 2, first: range r clears its disks and adds the pairs reaching in, which come first in
// its disks' serial order.
void FastPath::add_incoming_pairs(const Pass& p, int r) {
    const std::size_t a = disk_first_[r], e = disk_first_[r + 1];
    std::fill(p.force + a, p.force + e, Vec2{});
    std::fill(p.moment + a, p.moment + e, 0.0);
    const std::vector<std::int32_t>& pairs = incoming_[r];
    const std::vector<IncomingPair>& in = range_incoming_pairs_[r];
    for (std::size_t q = 0; q < pairs.size(); ++q) {
        if (!in[q].touching) continue;
        const std::int32_t j = p.contacts.pj[static_cast<std::size_t>(pairs[q])];
        p.force[j] += in[q].fj;
        p.moment[j] -= in[q].mj;
    }
}

// Phase 2a: range r's own pairs in order (forces on both disks where it owns them, the
// histories, the block sums).
void FastPath::own_contacts(const Pass& p, int r) {
    const ContactSetup& s = p.contacts;
    const std::size_t k0 = pair_first_[r], k1 = pair_first_[r + 1], e = disk_first_[r + 1];
    auto law = [&]<bool kEnergy, CellKind K>() {
        auto run = [&]<ContactModel M>() {
            return contact_range<kEnergy, K, M>(s, k0, k1, e, p.history, p.force, p.moment, block_stress_.data(),
                                                block_dissipated_.data(), block_friction_.data());
        };
        return s.model == ContactModel::linear ? run.template operator()<ContactModel::linear>()
                                               : run.template operator()<ContactModel::hertz_mindlin>();
    };
    std::size_t count;
    switch (s.cell.kind()) {
        case CellKind::open:
            count = p.energy ? law.operator()<true, CellKind::open>() : law.operator()<false, CellKind::open>();
            break;
        case CellKind::periodic_box:
            count = p.energy ? law.operator()<true, CellKind::periodic_box>()
                             : law.operator()<false, CellKind::periodic_box>();
            break;
        default:
            count = p.energy ? law.operator()<true, CellKind::general>() : law.operator()<false, CellKind::general>();
    }
    range_touching_[r] = count;
}

// Phase 2b: the bonds reaching into range r from earlier ranges, evaluated in phase 1 (after
// its contacts, before its own bonds: the serial order of its disks' contributions).
void FastPath::add_incoming_bonds(const Pass& p, int r) {
    for (const IncomingBond& in : range_incoming_[r]) {
        if (!in.intact) continue;
        p.force[in.j] += in.fj;
        p.moment[in.j] += in.mj;
    }
}

// Phase 2c: the bonds [k0, k1) of range r, in order, scattered to its disks (`scatter`: the
// range owns the disks below disk_end) or into the records that phase 3 gathers; the sums in
// their blocks, the releases and the breaks in order.
void FastPath::own_bonds(const Pass& p, int r, std::size_t k0, std::size_t k1, std::size_t disk_end, bool scatter) {
    constexpr std::size_t kBondChunk = 256;
    const BondSetup b = p.bonds;  // a local copy: nothing the loop stores can alias it
    Vec2* const force = p.force;
    double* const moment = p.moment;
    BondPartials partials;
    partials.out = &range_partials_[r];
    partials.out->clear();
    auto& released = range_released_[r];
    auto& breaks = range_breaks_[r];
    released.clear();
    breaks.clear();
    std::size_t nbroken = 0;
    BondOut o;
    HeldDisk held;
    auto apply = [&](std::size_t k, std::int32_t i, std::int32_t j, Vec2 fj, double mi, double mj) {
        if (scatter) {
            if (i != held.disk) {
                if (held.disk >= 0) {
                    force[held.disk] = held.f;
                    moment[held.disk] = held.m;
                }
                held = HeldDisk{i, force[i], moment[i]};
            }
            if (static_cast<std::size_t>(j) < disk_end) {
                force[j] += fj;
                moment[j] += mj;
            }
            held.f -= fj;
            held.m += mi;
        } else {
            bond_force_[k] = BondForce{fj, mi, mj};
        }
    };
    // bond k through evaluate_bond (with its step and update when BondBatch made them)
    const auto evaluated_bond = [&](std::size_t k, const BondStepInput* given_step, const BondUpdate* given) {
        const std::int32_t i = b.i[k], j = b.j[k];
        partials.at(k, i);
        const bool intact = evaluate_bond<true>(b, k, o, given_step, given);
        if (o.u.released != 0.0 || o.u.surface != 0.0) released.push_back({o.u.released, o.u.surface});
        if (!intact) {
            p.broken[k] = 1;
            ++nbroken;
            breaks.push_back(BreakRecord{p.step + 1, p.time + b.dt, i, j, b.cell.wrap(o.mid), o.u.mode});
            return;
        }
        partials.current.dissipated += o.dissipated;
        partials.current.stress += outer(o.b, -o.fj);
        apply(k, i, j, o.fj, o.mi, o.mj);
    };
#if DEMBOND_AVX512
    BondStage st;
    const CellKind kind = b.cell.kind();
    const bool simd = simd_ && kind != CellKind::general;
    const std::size_t n = p.contacts.n;
#endif
    for (std::size_t c0 = k0; c0 < k1; c0 += kBondChunk) {
        const std::size_t c1 = std::min(k1, c0 + kBondChunk);
#if DEMBOND_AVX512
        const std::size_t groups = simd ? (c1 - c0) / 8 : 0;
        bool all_done = groups * 8 == c1 - c0;
        for (std::size_t g = 0; g < groups; ++g) {
            st.done[g] = kind == CellKind::open
                             ? bonds8_avx512<CellKind::open>(b, p.bond_lanes, n, c0 + 8 * g, st, 8 * g)
                             : bonds8_avx512<CellKind::periodic_box>(b, p.bond_lanes, n, c0 + 8 * g, st, 8 * g);
            all_done = all_done && st.done[g] == __mmask8(0xFF);
        }
        if (all_done && groups > 0 && scatter) {
            add_staged_bonds(b.i, b.j, c0, c1, st, c0, disk_end, force, moment, held, partials);
            continue;
        }
        // the bonds of the chunk the kernel declined (all past its groups), as bits: word w
        // holds groups 8w .. 8w + 7, each group's lanes the complement of its mask (a bit per
        // bond, tested one by one, was 4 % of a cemented step)
        std::uint64_t declined_bits[kBondChunk / 64];
        for (std::size_t w = 0; w < kBondChunk / 64; ++w) {
            std::uint64_t done = 0;
            for (std::size_t g = 8 * w; g < std::min(groups, 8 * w + 8); ++g)
                done |= std::uint64_t{st.done[g]} << (8 * (g - 8 * w));
            const std::size_t count = c1 - c0, lo = 64 * w;
            const std::uint64_t in_chunk = count <= lo ? 0 : count - lo >= 64 ? ~std::uint64_t{0}
                                                                               : (std::uint64_t{1} << (count - lo)) - 1;
            declined_bits[w] = ~done & in_chunk;
        }
        const auto for_each_declined = [&](auto&& f) {
            for (std::size_t w = 0; w < kBondChunk / 64; ++w)
                for (std::uint64_t bits = declined_bits[w]; bits != 0; bits &= bits - 1)
                    f(c0 + 64 * w + static_cast<std::size_t>(std::countr_zero(bits)));
        };
        // The bonds the kernel declined (mostly cracks that grow): their laws run first,
        // together, so that their trials and the arrest roots of the cracks that stop inside
        // the step are found 8 at a time (BondBatch); each update is the one evaluate_bond
        // would compute.
        DeclinedBonds& declined = range_declined_[r];
        BondBatch& batch = declined.batch;
        batch.clear();
        declined.steps.clear();
        if (simd)
            for_each_declined([&](std::size_t k) {
                const BondStepInput step = bond_step_input(b, k);
                if (step.plain) return;
                batch.in.push_back(step.in);
                batch.material.push_back(b.material[k]);
                batch.bond.push_back(k);
                declined.steps.push_back(step);
            });
        if (!batch.in.empty()) batch.run(b.materials, b.damage_memo);
        std::size_t next_batched = 0;
        const auto given_of = [&](std::size_t k, const BondStepInput*& given_step, const BondUpdate*& given) {
            if (next_batched < batch.bond.size() && batch.bond[next_batched] == k) {
                given_step = &declined.steps[next_batched];
                given = &batch.out[next_batched++];
            }
        };
        if (scatter) {
            // the runs of staged bonds between the declined ones as add_staged_bonds adds them
            std::size_t next = c0;
            for_each_declined([&](std::size_t k) {
                add_staged_bonds(b.i, b.j, next, k, st, c0, disk_end, force, moment, held, partials);
                const BondStepInput* given_step = nullptr;
                const BondUpdate* given = nullptr;
                given_of(k, given_step, given);
                evaluated_bond(k, given_step, given);
                next = k + 1;
            });
            add_staged_bonds(b.i, b.j, next, c1, st, c0, disk_end, force, moment, held, partials);
            continue;
        }
#endif
        for (std::size_t k = c0; k < c1; ++k) {
            const BondStepInput* given_step = nullptr;
            const BondUpdate* given = nullptr;
#if DEMBOND_AVX512
            const std::size_t q = k - c0;
            if (!(declined_bits[q / 64] >> (q % 64) & 1u)) {
                partials.at(k, b.i[k]);
                partials.current.dissipated += st.dissipated[q];
                partials.current.stress += Mat2{st.sxx[q], st.sxy[q], st.syx[q], st.syy[q]};
                apply(k, b.i[k], b.j[k], Vec2{st.fx[q], st.fy[q]}, st.mi[q], st.mj[q]);
                continue;
            }
            given_of(k, given_step, given);
#endif
            evaluated_bond(k, given_step, given);
        }
    }
    if (held.disk >= 0) {
        force[held.disk] = held.f;
        moment[held.disk] = held.m;
    }
    partials.finish();
    range_broken_[r] = nbroken;
}

// Phase 3 (bonds not sorted by first disk): the disks [a, e) gather their bonds' records in
// bond order.
void FastPath::gather_bonds(const Pass& p, std::size_t a, std::size_t e) {
    for (std::size_t q = a; q < e; ++q) {
        const std::int32_t o0 = bond_offset_[q], o1 = bond_offset_[q + 1];
        if (o0 == o1) continue;
        Vec2 f = p.force[q];
        double m = p.moment[q];
        for (std::int32_t o = o0; o < o1; ++o) {
            const std::int32_t entry = bond_entry_[o];
            const std::size_t k = static_cast<std::size_t>(entry >> 1);
            if (p.broken[k]) continue;
            const BondForce& bf = bond_force_[k];
            if (entry & 1) {
                f += bf.f;
                m += bf.mj;
            } else {
                f -= bf.f;
                m += bf.mi;
            }
        }
        p.force[q] = f;
        p.moment[q] = m;
    }
}

// Phase 4: the sums in block order, the releases and breaks in bond order; broken bonds removed.
ForceSums FastPath::reduce(const Pass& p, World& world, const std::vector<std::uint8_t>& broken) {
    ForceSums out;
    Mat2 sum;
    double dissipated = 0.0, friction = 0.0;
    for (std::size_t b = 0; b < block_stress_.size(); ++b) {
        sum += block_stress_[b];
        dissipated += block_dissipated_[b];
        friction += block_friction_[b];
    }
    std::size_t count = 0;
    for (std::size_t c : range_touching_) count += c;
    out.stress.contact = sum;
    out.touching = count;
    world.damping_work += dissipated;
    world.friction_work += friction;
    Mat2 bond_sum;
    double bond_dissipated = 0.0;
    std::size_t nbroken = 0;
    for (int r = 0; r < p.bond_ranges; ++r) {
        for (const BondPartial& partial : range_partials_[r]) {
            bond_sum += partial.stress;
            bond_dissipated += partial.dissipated;
        }
        for (const Released& e : range_released_[r]) {
            world.fracture_work += e.fracture;
            world.surface_work += e.surface;
        }
        world.breaks.insert(world.breaks.end(), range_breaks_[r].begin(), range_breaks_[r].end());
        nbroken += range_broken_[r];
    }
    out.stress.bond = bond_sum;
    world.damping_work += bond_dissipated;
    if (nbroken > 0) {
        world.bonds_broken += static_cast<std::int64_t>(nbroken);
        make_cement_faces(world, broken);  // from the bonds' data, before they go
        // the arrays moved side by side on the threads (a serial gap of the step otherwise)
        const std::vector<std::size_t> gone = world.bonds.flagged(broken);
        const int shares = threads_;
        parallel_ranges(pool_.get(), shares, [&](int r) { world.bonds.erase_share(gone, r, shares); });
        drop_from_bond_split(gone, world.bonds.size() + gone.size());
    }
    return out;
}

// The bonds `gone` (increasing) were removed and the others kept their order, so they stay
// sorted by first disk and each range keeps its bonds: the split moves down by the bonds
// removed before each index, instead of prepare_bonds checking the order and splitting every
// bond again on one thread (on a sample that fails, nearly every step removes bonds).
void FastPath::drop_from_bond_split(const std::vector<std::size_t>& gone, std::size_t bonds_before) {
    if (!bonds_sorted_ || prepared_bonds_ != bonds_before) return;  // not this split's bonds: prepare_bonds makes it
    const auto removed_before = [&](std::size_t k) {
        return static_cast<std::size_t>(std::lower_bound(gone.begin(), gone.end(), k) - gone.begin());
    };
    for (std::size_t& first : bond_first_) first -= removed_before(first);
    for (std::vector<std::int32_t>& incoming : bond_incoming_) {
        std::size_t kept = 0, g = 0;
        for (const std::int32_t k : incoming) {
            const auto bond = static_cast<std::size_t>(k);
            while (g < gone.size() && gone[g] < bond) ++g;
            if (g < gone.size() && gone[g] == bond) continue;
            incoming[kept++] = static_cast<std::int32_t>(bond - g);
        }
        incoming.resize(kept);
    }
    prepared_bonds_ -= gone.size();
}

ForceSums FastPath::forces(World& world, const Controls& controls, const ForcePass& pass,
                           std::vector<std::uint8_t>& broken, std::int64_t list_version) {
    const std::size_t n = world.disks.size(), nbonds = world.bonds.size();
    // 0. the partition into disk ranges, and the pairs and bonds each owns (kept while the
    //    neighbour list and the bonds stay the same)
    prepare_contacts(world, list_version);
    rebalance(world);
    if (nbonds > 0) prepare_bonds(world);
    if (!pass_) pass_ = std::make_unique<Pass>();
    Pass& p = *pass_;
    p.renew();
    set_up(p, world, controls, pass, broken);
    const int ranges = contact_ranges_;
    // each range's time in phase 2 (phase 1 is shared out evenly whatever the cut), for rebalance
    const auto timed = [&](int r, auto&& phase) {
        if (ranges < 2) return phase();
        const auto start = std::chrono::steady_clock::now();
        phase();
        range_seconds_[r] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    // 1. the pairs and bonds reaching into the ranges, evaluated in even shares (none with one range)
    if (ranges > 1) parallel_ranges(pool_.get(), ranges, [&](int t) { incoming(p, t, ranges); });
    // 2. each range: clear its disks, add the pairs reaching in, its own pairs, then (bonds
    //    sorted by first disk) the bonds reaching in and its own
    parallel_ranges(pool_.get(), ranges, [&](int r) {
        timed(r, [&] {
            add_incoming_pairs(p, r);
            own_contacts(p, r);
            if (!p.scatter_bonds) return;
            add_incoming_bonds(p, r);
            own_bonds(p, r, bond_first_[r], bond_first_[r + 1], disk_first_[r + 1], true);
        });
    });
    // 3. bonds in any order: evaluated by bond ranges into records, gathered per disk in bond order
    if (nbonds > 0 && !p.scatter_bonds) {
        const int bond_ranges = p.bond_ranges;
        parallel_ranges(pool_.get(), bond_ranges, [&](int r) {
            own_bonds(p, r, range_start(nbonds, bond_ranges, r, B), range_start(nbonds, bond_ranges, r + 1, B), 0, false);
        });
        const int gather_ranges = range_count(threads_, n);
        parallel_ranges(pool_.get(), gather_ranges, [&](int r) {
            gather_bonds(p, range_start(n, gather_ranges, r), range_start(n, gather_ranges, r + 1));
        });
    }
    // 4. the sums
    ForceSums sums = reduce(p, world, broken);
    sums.plant_pair_terms = p.contacts.plant_k_l2 != nullptr;
    return sums;
}

}  // namespace dembond
