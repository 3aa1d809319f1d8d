// The fast path's per-item arithmetic, scalar (src/engine/fast_path.cpp runs it over ranges of
// disks, pairs and bonds): what the reference loops (reference_path.cpp) compute for one touching pair, one
// disk's integration inputs and one bond, operation for operation, so that the results are the
// same bits (the library is built with -ffp-contract=off). kernels_avx512.hpp does the same
// 8 items at a time.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "bond/bond_fast.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/linear_contact.hpp"
#include "dembond/cell.hpp"
#include "dembond/controls.hpp"
#include "dembond/world.hpp"

namespace dembond::kernels {

inline double sign_of(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }

// Whether a component is a zero of either sign.
inline bool any_zero(Vec2 v) {
    return std::min(std::bit_cast<std::uint64_t>(v.x) << 1, std::bit_cast<std::uint64_t>(v.y) << 1) == 0;
}

inline bool is_zero(const Mat2& L) { return L.xx == 0.0 && L.xy == 0.0 && L.yx == 0.0 && L.yy == 0.0; }

// a + L b with L = 0 adds a signed zero to each component of a, which changes only the sign
// of a zero component: where a has none, the product can be left out (b finite).
[[gnu::always_inline]] inline Vec2 plus_gradient(bool zero_L, Vec2 a, const Mat2& L, Vec2 b) {
    if (zero_L && !any_zero(a)) [[likely]] return a;
    return a + L * b;
}


// ---- contacts -----------------------------------------------------------------------------

struct ContactSetup {
    ContactModel model = ContactModel::linear;
    LinearContactLaw law;      // model linear
    HertzMindlinLaw hertz;     // model hertz_mindlin
    double zeta_n = 0.0, zeta_s = 0.0, dt = 0.0;
    Mat2 L;
    bool zero_L = false;
    Cell cell;
    bool damped = false;
    bool uniform = false;  // all masses equal: the same dashpots for every pair
    bool simd = false;     // the AVX-512 kernels where the build and the cell allow them
    double cn = 0.0, cs = 0.0;
    // disks
    const Vec2* x = nullptr;
    const Vec2* v = nullptr;
    const double* w = nullptr;
    const double* r = nullptr;
    const double* im = nullptr;
    const std::int32_t* pi = nullptr;
    const std::int32_t* pj = nullptr;
    std::size_t n = 0;  // disks
};

struct PairForce {
    Vec2 fj;            // force on j
    double mi, mj;      // ai * shear, aj * shear (subtracted from the moments of i and j)
    double history;     // the shear spring after the step
};

// The kinematics of one touching pair, as ReferencePath::contact_forces computes them.
struct PairKinematics {
    Vec2 n, t;
    double overlap, ai, aj;  // lever arms to the middle of the overlap
    double vn, vt;
};

[[gnu::always_inline]] inline PairKinematics pair_kinematics(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b,
                                                             double dist2, double rsum) {
    PairKinematics q;
    const double dist = std::sqrt(dist2);
    q.n = b / dist;
    q.t = perp(q.n);
    q.overlap = rsum - dist;
    q.ai = s.r[i] - 0.5 * q.overlap;
    q.aj = s.r[j] - 0.5 * q.overlap;
    const Vec2 vrel = plus_gradient(s.zero_L, s.v[j] - s.v[i], s.L, b);
    q.vn = dot(vrel, q.n);
    q.vt = dot(vrel, q.t) - (s.w[i] * q.ai + s.w[j] * q.aj);
    return q;
}

// The pair's force on j along n and t and the moments' terms from its law's result; `history`:
// the shear spring after the step.
[[gnu::always_inline]] inline PairForce pair_force(const PairKinematics& q, const ContactForce& cf, double history) {
    PairForce p;
    p.fj = q.n * cf.normal + q.t * cf.shear;
    p.mi = q.ai * cf.shear;
    p.mj = q.aj * cf.shear;
    p.history = history;
    return p;
}

// One touching pair of the linear law, as ReferencePath::contact_forces evaluates it. With
// kEnergy it also adds the pair's dissipation and friction work to the running sums, in the
// serial loop's order.
template <bool kEnergy>
inline PairForce touching_pair(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b, double dist2,
                               double rsum, double history, double& dissipated, double& friction) {
    const PairKinematics q = pair_kinematics(s, i, j, b, dist2, rsum);
    double cn = 0.0, cs = 0.0;
    if (s.damped) {
        if (s.uniform) {
            cn = s.cn;
            cs = s.cs;
        } else {
            const double meff = 1.0 / (s.im[i] + s.im[j]);
            cn = viscous_coefficient(s.zeta_n, meff, s.law.kn);
            cs = viscous_coefficient(s.zeta_s, meff, s.law.ks);
        }
    }
    const ContactForce cf =
        evaluate_linear_contact<kEnergy>(s.law, q.overlap, q.vn, q.vt, cn, cs, s.dt, history, dissipated, friction);
    return pair_force(q, cf, history);
}

// One touching pair of the Hertz-Mindlin law: evaluate_hertz_mindlin, the one definition the
// reference loops use too (src/contact/hertz_mindlin.hpp).
template <bool kEnergy>
inline PairForce touching_pair_hertz(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b, double dist2,
                                     double rsum, double history, double& dissipated, double& friction) {
    const PairKinematics q = pair_kinematics(s, i, j, b, dist2, rsum);
    const ContactForce cf =
        evaluate_hertz_mindlin<kEnergy>(s.hertz, q.overlap, effective_radius(s.r[i], s.r[j]), s.im[i] + s.im[j], q.vn,
                                        q.vt, s.zeta_n, s.zeta_s, s.dt, history, dissipated, friction);
    return pair_force(q, cf, history);
}

// The pair of either law (s.model), for the few pairs a range evaluates outside its loop.
template <bool kEnergy>
inline PairForce touching_pair_of(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b, double dist2,
                                  double rsum, double history, double& dissipated, double& friction) {
    if (s.model == ContactModel::hertz_mindlin)
        return touching_pair_hertz<kEnergy>(s, i, j, b, dist2, rsum, history, dissipated, friction);
    return touching_pair<kEnergy>(s, i, j, b, dist2, rsum, history, dissipated, friction);
}

struct IntegrateArgs {
    Vec2* x;
    Vec2* v;
    double* w;
    double* th;
    const Vec2* f;
    const double* mo;
    const double* im;
    const double* ii;
    const std::uint8_t* pre;
    const PrescribedVelocity* pv;
    const Vec2* ref;  // the neighbour list's fractional positions at its build
    double dt, alpha;
    Vec2 g;
    Mat2 L;
    Cell cell;        // the cell after this step's deformation
    bool no_gravity;
    bool simd;        // the AVX-512 kernel for the plain case (rectangular cells)
    double im0;
    double* block_damping;
    double* block_boundary;
};

struct IntegrateOut {
    double max_move2 = 0.0;
    std::size_t nonuniform = 0;  // disks whose mass differs from disk 0's
};

struct MaterialFlags {
    bool trent, breakable;
    double zeta;
};

// The bond arrays (BondArrays, by bond number) and the disks' state, for one evaluation.
struct BondSetup {
    const std::int32_t* i;
    const std::int32_t* j;
    const std::int32_t* material;   // index into flags and materials
    const std::uint8_t* breakable;  // per bond
    const double *radius, *alpha, *delta, *rest_length, *kn0, *ks0, *kr0;  // geometry, intact stiffness
    double *beta, *shear, *rolling;  // state
    double *fn, *fs, *moment;        // last forces
    const MaterialFlags* flags;
    const BondMaterial* materials;
    // disks
    const Vec2* x;
    const Vec2* v;
    const double* w;
    const double* disk_radius;
    const double* im;
    Mat2 L;
    bool zero_L;
    Cell cell;
    double dt;
    DamageFactorMemo* damage_memo = nullptr;  // the exact law's factors by bond (owners only)
};

struct BondOut {
    Vec2 b, fj;
    double mi = 0.0, mj = 0.0;   // added to the moments of i and j
    double dissipated = 0.0;     // (cn vn^2 + cs vt^2) dt, 0 without damping
    BondUpdate u;
    Vec2 mid;                    // where a broken bond broke
};

// kOwner: the range that owns the bond updates its state; another range that needs its force
// evaluates it from the same inputs without writing anything. Returns false if it broke.
template <bool kOwner>
inline bool evaluate_bond(const BondSetup& s, std::size_t k, BondOut& o) {
    const std::int32_t i = s.i[k], j = s.j[k];
    const std::int32_t mat = s.material[k];
    const Vec2 b = s.cell.minimum_image(s.x[j] - s.x[i]);
    const double dist = norm(b);
    const Vec2 n = b / dist, t = perp(n);
    // lever arms to the middle of the gap (reference_path.cpp)
    const double gap_half = 0.5 * (dist - s.disk_radius[i] - s.disk_radius[j]);
    const double li = s.disk_radius[i] + gap_half, lj = s.disk_radius[j] + gap_half;
    const Vec2 vrel = plus_gradient(s.zero_L, s.v[j] - s.v[i], s.L, b);
    const double vn = dot(vrel, n);
    const double vt = dot(vrel, t) - (s.w[i] * li + s.w[j] * lj);
    const double us = s.shear[k] + vt * s.dt;
    const double theta_r = s.rolling[k] + (s.w[j] - s.w[i]) * s.dt;
    if constexpr (kOwner) {
        s.shear[k] = us;
        s.rolling[k] = theta_r;
    }
    const double un = dist - s.rest_length[k];
    const double beta = s.beta[k];
    const MaterialFlags f = s.flags[mat];
    const bool breakable = f.breakable && s.breakable[k] != 0;
    BondUpdate& u = o.u;
    if (f.trent && !breakable && beta <= 0.0 && beta < s.alpha[k]) {
        // the secant law with damage factors 1 (1 x k is k exactly); beta stays
        const trent::SecantForces sf = trent::secant_forces(trent::DamageFactors{},
                                                            trent::Stiffness{s.kn0[k], s.ks0[k], s.kr0[k]},
                                                            trent::Displacements{un, us, theta_r});
        u = BondUpdate{};
        u.fn = sf.fn;
        u.fs = sf.fs;
        u.moment = sf.moment;
        u.beta = beta;
    } else {
        u = update_bond_fast(s.materials[mat], BondInput{s.radius[k], s.alpha[k], s.delta[k], s.kn0[k], s.ks0[k], s.kr0[k],
                                                    beta, un, us, theta_r, s.dt, breakable},
                             kOwner ? s.damage_memo : nullptr, k);
        if (u.broken) {
            o.mid = s.x[i] + n * li;
            return false;
        }
        if constexpr (kOwner) s.beta[k] = u.beta;
    }
    if constexpr (kOwner) {
        s.fn[k] = u.fn;
        s.fs[k] = u.fs;
        s.moment[k] = u.moment;
    }
    double fn = u.fn, fs = u.fs;
    o.dissipated = 0.0;
    if (f.zeta > 0.0) {
        const double meff = 1.0 / (s.im[i] + s.im[j]);
        const double cn = viscous_coefficient(f.zeta, meff, s.kn0[k]);
        const double cs = viscous_coefficient(f.zeta, meff, s.ks0[k]);
        fn += cn * vn;
        fs += cs * vt;
        o.dissipated = (cn * vn * vn + cs * vt * vt) * s.dt;
    }
    // force on j: the bond pulls j back along n when stretched, against its shear along t
    o.fj = n * (-fn) + t * (-fs);
    o.mi = li * fs + u.moment;
    o.mj = lj * fs - u.moment;
    o.b = b;
    return true;
}

}  // namespace dembond::kernels
