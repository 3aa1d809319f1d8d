// The fast path's per-item arithmetic, scalar (src/engine/fast/ runs it over ranges of disks,
// pairs and bonds): what the reference loops (reference_path.cpp) compute for one touching pair, one
// disk's integration inputs and one bond, operation for operation, so that the results are the
// same bits (the library is built with -ffp-contract=off). kernels_avx512.hpp does the same
// 8 items at a time.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <tuple>

#include "bond/bond_fast.hpp"
#include "contact/contact_laws.hpp"
#include "contact/rolling_resistance.hpp"
#include "dembond/cell.hpp"
#include "dembond/controls.hpp"
#include "dembond/world.hpp"
#include "engine/integration_law.hpp"
#include "core/lanes.hpp"

namespace dembond::kernels {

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
    ContactLaws::Passes passes;  // the pass of the law of `model` (the others' are left as made)
    RollingResistanceLaw rolling;  // on: the pairs' rolling moments (linear law only; rolling_resistance_law)
    double* rolling_moment = nullptr;  // PairArrays::rolling_moment, by pair (read and written where rolling is on)
    double dt = 0.0;
    Mat2 L;
    bool zero_L = false;
    Cell cell;
    bool simd = false;     // the AVX-512 kernels where the build and the cell allow them
    // disks
    const Vec2* x = nullptr;
    const Vec2* v = nullptr;
    const double* w = nullptr;
    const double* r = nullptr;
    const double* im = nullptr;
    const std::int32_t* pi = nullptr;
    const std::int32_t* pj = nullptr;
    std::size_t n = 0;  // disks
    // where not null (a law of constant stiffness plant_kn only), the pass that tests the pairs
    // writes each pair's term of the servo plant's K here (ForcePass::plant_pair_terms)
    double* plant_k_l2 = nullptr;
    double plant_kn = 0.0;

    template <class Law>
    const typename Law::Pass& pass() const {
        return std::get<ContactLaws::index<Law>()>(passes);
    }
    template <class Law>
    typename Law::Pass& pass() {
        return std::get<ContactLaws::index<Law>()>(passes);
    }
};

// The term of the servo plant's K (engine/servo_plant.hpp) of a contact whose law's normal
// stiffness kn does not depend on the overlap (Law::kConstantStiffness): k l^2 = kn d2 where
// the pair touches (d2 < (ri + rj)^2, d2 the squared centre distance), else +0. For any
// lane type: the plant's own pass and the force pass that hands it the terms
// (ForcePass::plant_pair_terms) both compute it here.
template <class L>
inline L linear_contact_term(L kn, L d2, L rsum) {
    return lanes::select(d2 < rsum * rsum, kn * d2, L(0.0));
}

struct PairForce {
    Vec2 fj;            // force on j
    double mi, mj;      // ai * shear (+ M), aj * shear (- M) (subtracted from the moments of i and j)
    double history;     // the shear spring after the step
    double rolling = 0.0;  // the rolling moment M on j after the step (s.rolling on)
};

inline lanes::LaneVec2<double> lane_vec2(Vec2 v) { return {v.x, v.y}; }
inline Vec2 vec2(lanes::LaneVec2<double> v) { return {v.x, v.y}; }

// vn = vrel . n and vt = vrel . t - (w_i a_i + w_j a_j): the normal relative velocity of a pair
// or bond and the slip velocity of j's surface relative to i's at the lever arms a_i, a_j.
template <class L>
[[gnu::always_inline]] inline void relative_velocity(lanes::LaneVec2<L> vrel, lanes::LaneVec2<L> n,
                                                     lanes::LaneVec2<L> t, L wi, L ai, L wj, L aj, L& vn, L& vt) {
    vn = dot(vrel, n);
    vt = dot(vrel, t) - (wi * ai + wj * aj);
}

// The kinematics of touching pairs, per lane, as ReferencePath::contact_forces computes them.
template <class L>
struct PairKinematicsOf {
    lanes::LaneVec2<L> n, t;
    L overlap, ai, aj;  // lever arms to the middle of the overlap
    L vn, vt;
};
using PairKinematics = PairKinematicsOf<double>;

// The geometry of touching pairs from the branch vector b = x_j - x_i, its square dist2 and
// the radii (rsum = ri + rj): n, t, the overlap and the lever arms (vn, vt are left 0).
template <class L>
[[gnu::always_inline]] inline PairKinematicsOf<L> contact_geometry(lanes::LaneVec2<L> b, L dist2, L rsum, L ri, L rj) {
    PairKinematicsOf<L> q;
    const L dist = lanes::sqrt(dist2);
    q.n = b / dist;
    q.t = perp(q.n);
    q.overlap = rsum - dist;
    const L half_overlap = L(0.5) * q.overlap;
    q.ai = ri - half_overlap;
    q.aj = rj - half_overlap;
    return q;
}

// vn and vt of touching pairs from the relative velocity vrel of the centres (with the cell's
// gradient: plus_gradient) and the spins. (Apart from contact_geometry so that the scalar
// caller can start the square root and the division before the branch of plus_gradient.)
template <class L>
[[gnu::always_inline]] inline void contact_rates(PairKinematicsOf<L>& q, lanes::LaneVec2<L> vrel, L wi, L wj) {
    relative_velocity(vrel, q.n, q.t, wi, q.ai, wj, q.aj, q.vn, q.vt);
}

[[gnu::always_inline]] inline PairKinematics pair_kinematics(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b,
                                                             double dist2, double rsum) {
    PairKinematics q = contact_geometry(lane_vec2(b), dist2, rsum, s.r[i], s.r[j]);
    const Vec2 vrel = plus_gradient(s.zero_L, s.v[j] - s.v[i], s.L, b);
    contact_rates(q, lane_vec2(vrel), s.w[i], s.w[j]);
    return q;
}

// The force on j (along n and t) and the moments' terms of touching pairs, per lane, from
// their law's result.
template <class L>
struct PairResponseOf {
    lanes::LaneVec2<L> fj;
    L mi, mj;  // ai * shear, aj * shear
};
template <class L>
[[gnu::always_inline]] inline PairResponseOf<L> pair_response(const PairKinematicsOf<L>& q, const ContactForceOf<L>& cf) {
    return {q.n * cf.normal + q.t * cf.shear, q.ai * cf.shear, q.aj * cf.shear};
}

// The pair's force and moments' terms; `history`: the shear spring after the step.
[[gnu::always_inline]] inline PairForce pair_force(const PairKinematics& q, const ContactForce& cf, double history) {
    const PairResponseOf<double> r = pair_response(q, cf);
    return PairForce{vec2(r.fj), r.mi, r.mj, history};
}

// The rolling resistance of a touching pair whose contact law gave the normal force `normal`
// (s.rolling on), as ReferencePath::contact_forces adds it: the rolling moment after the step
// from the one before (`moment`), its terms in the pair's moments (M on j, -M on i) and, with
// kEnergy, its plastic rolling added to the friction work after the law's own.
template <bool kEnergy>
[[gnu::always_inline]] inline void rolling_pair(const ContactSetup& s, std::int32_t i, std::int32_t j, double normal,
                                                double moment, PairForce& p, double& friction) {
    double slip = 0.0;
    rolling_resistance(s.rolling, rolling_radius(s.r[i], s.r[j]), normal, (s.w[j] - s.w[i]) * s.dt, moment, slip);
    if constexpr (kEnergy) friction += slip;
    p.rolling = moment;
    // GCC 12's SLP vectorizer fuses the products ai * shear, aj * shear with the two sums below
    // into one vfmsubadd despite -ffp-contract=off (seen in the fast path's object code: the moments then
    // differed from the reference loop's in the last bit); an empty asm makes it take the
    // products as they are, rounded
#if defined(__x86_64__)
    asm("" : "+x"(p.mi), "+x"(p.mj));
#else
    asm("" : "+m"(p.mi), "+m"(p.mj));
#endif
    p.mi += moment;
    p.mj -= moment;
}

// One touching pair of the law Law, as ReferencePath::contact_forces evaluates it, with
// `rolling` the pair's rolling moment before the step (read where s.rolling is on). With
// kEnergy it also adds the pair's dissipation and friction work to the running sums, in the
// serial loop's order.
template <class Law, bool kEnergy>
inline PairForce touching_pair(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b, double dist2,
                               double rsum, double history, double rolling, double& dissipated, double& friction) {
    const PairKinematics q = pair_kinematics(s, i, j, b, dist2, rsum);
    const typename Law::Pass& law = s.pass<Law>();
    const double im_sum = Law::reads_masses(law) ? s.im[i] + s.im[j] : 0.0;
    const ContactPoint c{q.overlap, effective_radius(s.r[i], s.r[j]), im_sum, q.vn, q.vt, s.dt};
    const ContactForce cf = Law::template evaluate<kEnergy>(law, c, history, dissipated, friction);
    PairForce p = pair_force(q, cf, history);
    if (s.rolling.on()) rolling_pair<kEnergy>(s, i, j, cf.normal, rolling, p, friction);
    return p;
}

// The pair of the law s.model, for the few pairs a range evaluates outside its loop.
template <bool kEnergy>
inline PairForce touching_pair_of(const ContactSetup& s, std::int32_t i, std::int32_t j, Vec2 b, double dist2,
                                  double rsum, double history, double rolling, double& dissipated, double& friction) {
    return visit_contact_law(s.model, [&]<class Law>() {
        return touching_pair<Law, kEnergy>(s, i, j, b, dist2, rsum, history, rolling, dissipated, friction);
    });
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

// The kinematics of bonds, per lane, as ReferencePath::bond_forces computes them: the unit
// normal and tangent, the lever arms to the middle of the gap, the relative velocities, and
// the end-of-step displacements from the stored shear and rolling ones.
template <class L>
struct BondKinematicsOf {
    lanes::LaneVec2<L> n, t;
    L li, lj;
    L vn, vt;
    L un, us, theta_r;
};

// The geometry of bonds from the branch vector b = x_j - x_i, the disk radii and the rest
// length: n, t, the lever arms and the opening un (the rates are left 0).
template <class L>
[[gnu::always_inline]] inline BondKinematicsOf<L> bond_geometry(lanes::LaneVec2<L> b, L ri, L rj, L rest_length) {
    BondKinematicsOf<L> q;
    const L dist = lanes::sqrt(dot(b, b));
    q.n = b / dist;
    q.t = perp(q.n);
    const L gap_half = L(0.5) * (dist - ri - rj);
    q.li = ri + gap_half;
    q.lj = rj + gap_half;
    q.un = dist - rest_length;
    return q;
}

// vn, vt and the end-of-step shear and rolling displacements of bonds from the relative
// velocity vrel of the centres (with the cell's gradient: plus_gradient), the spins and the
// stored displacements (apart from bond_geometry: see contact_rates).
template <class L>
[[gnu::always_inline]] inline void bond_rates(BondKinematicsOf<L>& q, lanes::LaneVec2<L> vrel, L wi, L wj, L shear,
                                              L rolling, L dt) {
    relative_velocity(vrel, q.n, q.t, wi, q.li, wj, q.lj, q.vn, q.vt);
    q.us = shear + q.vt * dt;
    q.theta_r = rolling + (wj - wi) * dt;
}

// The bond dashpots of damping ratio zeta > 0 (eq. of viscous_coefficient, on the intact
// stiffnesses kn, ks and the effective mass): adds cn vn and cs vt to the forces and returns the
// step's dissipation (cn vn^2 + cs vt^2) dt. Callers apply it only where zeta > 0.
template <class L>
[[gnu::always_inline]] inline L bond_dashpots(L zeta, L meff, L kn, L ks, L vn, L vt, L dt, L& fn, L& fs) {
    const L cn = dashpot_coefficient(zeta, meff, kn);
    const L cs = dashpot_coefficient(zeta, meff, ks);
    fn += cn * vn;
    fs += cs * vt;
    return (cn * vn * vn + cs * vt * vt) * dt;
}

// The force on j and the moments' terms of bonds carrying fn (tension positive), fs and a
// moment, per lane: the bond pulls j back along n when stretched, against its shear along t.
template <class L>
struct BondResponseOf {
    lanes::LaneVec2<L> fj;
    L mi, mj;  // added to the moments of i and j
};
template <class L>
[[gnu::always_inline]] inline BondResponseOf<L> bond_response(const BondKinematicsOf<L>& q, L fn, L fs, L moment) {
    return {q.n * (-fn) + q.t * (-fs), q.li * fs + moment, q.lj * fs - moment};
}

// Bond k at the end of the step, before its law: the branch vector, the kinematics (with the
// new shear and rolling springs, not stored) and the law's input. `plain`: an unbreakable intact
// Trent bond, whose law is the secant law with factors 1.
struct BondStepInput {
    Vec2 b;
    BondKinematicsOf<double> q;
    BondInput in;
    bool plain;
};

inline BondStepInput bond_step_input(const BondSetup& s, std::size_t k) {
    const std::int32_t i = s.i[k], j = s.j[k];
    BondStepInput out;
    out.b = s.cell.minimum_image(s.x[j] - s.x[i]);
    out.q = bond_geometry(lane_vec2(out.b), s.disk_radius[i], s.disk_radius[j], s.rest_length[k]);
    const Vec2 vrel = plus_gradient(s.zero_L, s.v[j] - s.v[i], s.L, out.b);
    bond_rates(out.q, lane_vec2(vrel), s.w[i], s.w[j], s.shear[k], s.rolling[k], s.dt);
    const double beta = s.beta[k];
    const MaterialFlags f = s.flags[s.material[k]];
    const bool breakable = f.breakable && s.breakable[k] != 0;
    out.in = BondInput{s.radius[k], s.alpha[k], s.delta[k], s.kn0[k], s.ks0[k], s.kr0[k],
                       beta,        out.q.un,   out.q.us,   out.q.theta_r, s.dt, breakable};
    out.plain = f.trent && !breakable && beta <= 0.0 && beta < s.alpha[k];
    return out;
}

template <bool kOwner>
inline bool evaluate_bond_from(const BondSetup& s, std::size_t k, BondOut& o, const BondStepInput& step,
                               const BondUpdate* given);

// kOwner: the range that owns the bond updates its state; another range that needs its force
// evaluates it from the same inputs without writing anything. `given_step` and `given`: the
// bond's bond_step_input and its update, computed before in this evaluation (BondBatch), or
// null. Returns false if it broke.
template <bool kOwner>
inline bool evaluate_bond(const BondSetup& s, std::size_t k, BondOut& o, const BondStepInput* given_step = nullptr,
                          const BondUpdate* given = nullptr) {
    // the given step is read where it lies, not copied (docs/performance.md)
    return given_step ? evaluate_bond_from<kOwner>(s, k, o, *given_step, given)
                      : evaluate_bond_from<kOwner>(s, k, o, bond_step_input(s, k), given);
}

template <bool kOwner>
inline bool evaluate_bond_from(const BondSetup& s, std::size_t k, BondOut& o, const BondStepInput& step,
                               const BondUpdate* given) {
    const std::int32_t i = s.i[k], j = s.j[k];
    const std::int32_t mat = s.material[k];
    const BondKinematicsOf<double>& q = step.q;
    if constexpr (kOwner) {
        s.shear[k] = q.us;
        s.rolling[k] = q.theta_r;
    }
    const MaterialFlags f = s.flags[mat];
    BondUpdate& u = o.u;
    if (step.plain) {
        // the secant law with damage factors 1 (1 x k is k exactly); beta stays
        const trent::SecantForces sf =
            trent::secant_law(trent::DamageFactors{}, s.kn0[k], s.ks0[k], s.kr0[k], q.un, q.us, q.theta_r);
        u = BondUpdate{};
        u.fn = sf.fn;
        u.fs = sf.fs;
        u.moment = sf.moment;
        u.beta = step.in.beta;
    } else {
        u = given ? *given : update_bond_fast(s.materials[mat], step.in, kOwner ? s.damage_memo : nullptr, k);
        if (u.broken) {
            o.mid = s.x[i] + vec2(q.n) * q.li;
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
    if (f.zeta > 0.0)
        o.dissipated = bond_dashpots(f.zeta, effective_mass(s.im[i], s.im[j]), s.kn0[k], s.ks0[k], q.vn, q.vt, s.dt, fn, fs);
    const BondResponseOf<double> r = bond_response(q, fn, fs, u.moment);
    o.fj = vec2(r.fj);
    o.mi = r.mi;
    o.mj = r.mj;
    o.b = step.b;
    return true;
}

}  // namespace dembond::kernels
