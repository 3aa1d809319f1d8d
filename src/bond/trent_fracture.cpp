// Fracture of the Trent bond: stresses in the cement, the modified Griffith criterion
// (paper eq. 5) and crack growth at the finite tip speed d with exact compatibility inside a
// time step (paper §2.2, eqs. 2-4; docs/model.md §8-§9). See docs/bond-model.md.
//
// A step's trials and the arrest root of a crack that stops inside it are lane templates
// (BondLanes and brent_root below), so that a caller with many bonds runs 8 of them through
// advance at once (advance_many): their latencies overlap, and each lane gets the bits of
// advance's own one-at-a-time step, judged by the same decisions (docs/performance.md).
#include "dembond/trent_bond.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "bond/trent_secant.hpp"

namespace dembond::trent {

namespace {

// Everything the criterion needs about the bond at crack half-length beta (/R) under the
// end-of-step displacements u: the secant law of eqs. 3-4 (damaged stiffness at this beta
// times the total elastic displacement), with the intact normal stiffness in compression
// because the crack faces close.
struct Trial {
    double beta = 0.0;
    DamageFactors factors;
    double fn = 0.0, fs = 0.0, moment = 0.0;
    BondStress stress;
    double effective = 0.0;  // sigma_e
    double strength = 0.0;   // S(beta R)
};

// The criterion's two sides from the cement's constants k = criterion_constants(m), which a
// step computes once for all its trials (the public effective_stress and griffith_strength
// below compute them per call: the same doubles).
double effective_of(const CriterionConstants& k, const BondStress& s) {
    return effective_at<double>(k.shear_divisor, k.crack_friction, StressOf<double>{s.normal, s.shear});
}

double strength_of(const CriterionConstants& k, double c) {
    return strength_at<double>(k.griffith_numerator, k.griffith_denominator, c);
}

// below_strength (below) with the constants given.
bool below_strength_of(const CriterionConstants& k, const BondStress& s, double strength) {
    const SettledCriterionOf<double> c =
        settle_criterion(k.shear_divisor, k.crack_friction, StressOf<double>{s.normal, s.shear}, strength);
    if (c.below) return true;
    if (c.above) return false;
    return lanes::hypot(c.tension, c.shear) < strength;
}

// kEffective: also sigma_e (else left at 0: the first trial of a step needs only whether it
// is below the strength, below_strength).
template <bool kEffective = true>
Trial evaluate(const TrentCement& m, const CriterionConstants& k, const Geometry& g, const Stiffness& intact,
               double beta, const Displacements& u) {
    Trial t;
    t.beta = beta;
    t.factors = damage_factors(m.damage_law, g.alpha, beta, g.delta);
    const SecantForces f = secant_forces(t.factors, intact, u);
    t.fn = f.fn;
    t.fs = f.fs;
    t.moment = f.moment;
    t.stress = bond_stress(m, g.R, g.alpha, beta, t.fn, t.fs, t.moment);
    t.strength = strength_of(k, beta * g.R);
    if constexpr (kEffective) t.effective = effective_of(k, t.stress);
    return t;
}

// The trials of one step's root search, kept so that the trial at the root it returns (an end
// of its last bracket, evaluated before) is not computed again: a trial is a function of beta
// alone within a step, so a kept one has the bits a new evaluation would give.
class TrialMemo {
public:
    void keep(const Trial& t) {
        kept_[next_ % kept_.size()] = t;
        ++next_;
    }
    const Trial* find(double beta) const {
        const std::size_t n = std::min(next_, kept_.size());
        for (std::size_t q = 0; q < n; ++q)
            if (kept_[q].beta == beta) return &kept_[q];
        return nullptr;
    }

private:
    std::array<Trial, 16> kept_{};  // a root search takes about a dozen trials
    std::size_t next_ = 0;
};

double stored_energy(const Trial& t, const Displacements& u) {
    return 0.5 * (t.fn * u.un + t.fs * u.us + t.moment * u.theta_r);
}

// Strain energy given up at fixed displacements when the stiffness falls from `before` to
// `after`: 1/2 (k_before - k_after) u^2 per mode; the normal mode only in tension, since in
// compression both use the intact kn.
double released_energy(const Stiffness& intact, const DamageFactors& before,
                       const DamageFactors& after, const Displacements& u) {
    double released = 0.0;
    if (u.un > 0.0) released += 0.5 * (before.normal - after.normal) * intact.kn * u.un * u.un;
    released += 0.5 * (before.shear - after.shear) * intact.ks * u.us * u.us;
    released += 0.5 * (before.bending - after.bending) * intact.kr * u.theta_r * u.theta_r;
    return std::max(released, 0.0);
}

// Brent's bracketed root of h on [lo, hi] with h(lo) >= 0 >= h(hi), to round-off: it stops
// when h is exactly zero or the bracket is a few ulps wide. Of the two ends of the final
// bracket it returns the one with h <= 0, so that a crack arrested here is not re-triggered
// by round-off when the next step brings the same displacements (a clean Growth::none).
//
// For any lane type (src/core/lanes.hpp): each lane runs its own search, its choices made
// with selects, and keeps its root from the iteration it ends at while the others go on, so
// every lane gets the root the scalar search (L = double) finds for it, to the bit.
//
// `finished`: lanes with no search (h is still evaluated there, at hi, and ignored; their root
// is hi).
template <class L, class F>
L brent_root(const F& h, L lo, L hi, L h_lo, L h_hi, decltype(L(0.0) < L(0.0)) finished = L(0.0) > L(0.0)) {
    using Mask = decltype(L(0.0) < L(0.0));
    using lanes::abs;
    using lanes::select;
    constexpr double eps = std::numeric_limits<double>::epsilon();
    const L zero(0.0), one(1.0), two(2.0);
    L a = lo, b = hi, c = hi;
    L fa = h_lo, fb = h_hi, fc = h_hi;
    L d = b - a, e = d;
    L root = b;
    Mask done = finished;
    for (int iteration = 0; iteration < 200; ++iteration) {
        const Mask same_sign = ((fb > zero) & (fc > zero)) | ((fb < zero) & (fc < zero));
        c = select(same_sign, a, c);
        fc = select(same_sign, fa, fc);
        d = select(same_sign, b - a, d);
        e = select(same_sign, d, e);
        const Mask swap = abs(fc) < abs(fb);  // b becomes the end with the smaller |h|
        const L b_was = b, fb_was = fb;
        a = select(swap, b_was, a);
        b = select(swap, c, b);
        c = select(swap, b_was, c);
        fa = select(swap, fb_was, fa);
        fb = select(swap, fc, fb);
        fc = select(swap, fb_was, fc);
        const L tolerance = L(2.0 * eps) * abs(b);
        const L half_bracket = L(0.5) * (c - b);
        const Mask exact = fb == zero;
        const Mask ends = (!done) & (exact | (abs(half_bracket) <= tolerance));
        root = select(ends, select(exact | (fb < zero), b, c), root);
        done = done | ends;
        if (lanes::all(done)) return root;
        // Inverse quadratic interpolation, or secant when only two points are distinct; taken
        // where it stays inside the bracket and converges fast enough, else bisection.
        const Mask try_interpolation = (abs(e) >= tolerance) & (abs(fa) > abs(fb));
        const L s = fb / fa;
        const Mask secant = a == c;
        const L qa = fa / fc, r = fb / fc;
        L p = select(secant, two * half_bracket * s, s * (two * half_bracket * qa * (qa - r) - (b - a) * (r - one)));
        L q = select(secant, one - s, (qa - one) * (r - one) * (s - one));
        q = select(p > zero, -q, q);
        p = abs(p);
        const Mask interpolate =
            try_interpolation & (two * p < lanes::min(L(3.0) * half_bracket * q - abs(tolerance * q), abs(e * q)));
        e = select(interpolate, d, half_bracket);
        d = select(interpolate, p / q, half_bracket);
        a = b;
        fa = fb;
        // a finished lane takes no new step (its b stays one of the points already evaluated:
        // a sane argument for h, whose value it no longer needs)
        b = select(done, b, b + select(abs(d) > tolerance, d, lanes::copysign(tolerance, half_bracket)));
        fb = h(b);
    }
    return select(done, root, b);
}

StepResult result_from(const Trial& t, const Displacements& u, Growth growth,
                       const TrentCement& m) {
    StepResult r;
    r.beta = t.beta;
    r.fn = t.fn;
    r.fs = t.fs;
    r.moment = t.moment;
    r.energy = stored_energy(t, u);
    r.growth = growth;
    r.mode = dominant_mode(m, t.stress);
    return r;
}

}  // namespace

// Stresses over the loaded width 2 h (docs/model.md §8): nominal h = alpha R (the whole cemented
// width, the engine's [choice]), or ligament h = (alpha - beta) R (the intact cement only).
// The bending term is the extreme-fibre stress M h / I of a rectangle of width 2 h,
// I = (2 h)^3 / 12, i.e. 3 |M| / (2 h^2); its sign is dropped because one edge is always
// in tension, whichever way the bond is bent.
BondStress bond_stress(const TrentCement& m, double R, double alpha, double beta, double fn,
                       double fs, double moment) {
    const StressOf<double> s =
        stress_at<double>(m.stress_measure == BondStressMeasure::ligament, R, alpha, beta, fn, fs, moment);
    BondStress out;
    out.normal = s.normal;
    out.shear = s.shear;
    return out;
}

CriterionConstants criterion_constants(const TrentCement& m) {
    return {std::sqrt(2.0 * (1.0 + m.nu)), std::numbers::pi * m.T * m.E, 2.0 * (1.0 - m.nu * m.nu), m.crack_friction};
}

// Left side of eq. 5, square-rooted. Only tension drives the crack (sigma_n+ = max(sigma_n, 0)):
// a closed crack is not opened by compression.
double effective_stress(const TrentCement& m, const BondStress& s) { return effective_of(criterion_constants(m), s); }

// effective_stress(m, s) < strength, to the bit, mostly without hypot (a libm call that was
// the largest single cost of a sheared cemented sample: docs/performance.md). The sum of
// squares q = t^2 + c^2 of the same two numbers hypot takes is within 2 ulps of the exact
// one and hypot's result within 1 ulp of sqrt(t^2 + c^2), so wherever q lies outside
// S^2 (1 -+ 1e-12) the comparison's outcome is settled without it; inside that band, and
// for stresses or strengths so large or small that the squares overflow or lose precision
// (or are NaN), hypot decides as before.
bool below_strength(const TrentCement& m, const BondStress& s, double strength) {
    return below_strength_of(criterion_constants(m), s, strength);
}

// Right side of eq. 5, square-rooted, exactly as the paper prints it: pi T E / (2 (1 - nu^2) c).
// (The textbook plane-strain Griffith stress has 2 T E / (pi (1 - nu^2) c) instead; the ratio
// pi^2 / 4 only rescales T. See docs/bond-model.md.)
double griffith_strength(const TrentCement& m, double c) { return strength_of(criterion_constants(m), c); }

BreakMode dominant_mode(const TrentCement& m, const BondStress& s) {
    const double tension = std::max(s.normal, 0.0);
    const double tension_term = tension * tension;
    const double shear = driving_shear<double>(m.crack_friction, StressOf<double>{s.normal, s.shear});
    const double shear_term = shear * shear / (2.0 * (1.0 + m.nu));
    const double total = tension_term + shear_term;
    if (!(total > 0.0)) return BreakMode::tension;
    if (std::isinf(tension_term) && !std::isinf(shear_term)) return BreakMode::tension;
    if (std::isinf(shear_term) && !std::isinf(tension_term)) return BreakMode::shear;
    if (tension_term >= 0.9 * total) return BreakMode::tension;
    if (shear_term >= 0.9 * total) return BreakMode::shear;
    return BreakMode::mixed;
}

namespace {

// The step of a crack that grew to end.beta from beta (Growth::full or arrested).
StepResult grown(const TrentCement& m, const Geometry& g, const Stiffness& intact, const Displacements& u,
                 double beta, const DamageFactors& before, const Trial& end, Growth growth) {
    StepResult r = result_from(end, u, growth, m);
    r.released = released_energy(intact, before, end.factors, u);
    r.surface = 4.0 * m.T * g.R * (end.beta - beta);
    return r;
}

// The step of a crack that stopped inside it, at end (the trial at the root of p).
StepResult arrested(const ArrestProblem& p, const Trial& end) {
    return grown(*p.cement, p.g, p.intact, p.u, p.beta, p.factors, end, Growth::arrested);
}

// How far the tips can get in this step (2): at the speed d for the whole step, unless they
// get "through", at alpha (1 - residual_ligament) (TrentCement::residual_ligament): a tip that
// gets there with the criterion still holding breaks the bond. With a residual > 0 that test
// is made at the threshold itself, so the breaking opening does not depend on dt.
struct StepReach {
    double step_beta;    // the crack at the end of the step if the criterion holds all along
    bool reaches_limit;  // step_beta is the limit
};

StepReach step_reach(const TrentCement& m, const Geometry& g, double beta, double dt) {
    const double limit = g.alpha * (1.0 - m.residual_ligament);
    const double full_beta = beta + m.crack_speed * dt / g.R;
    const bool reaches_limit = full_beta >= limit;
    return {reaches_limit ? limit : full_beta, reaches_limit};
}

// The step of a bond that breaks in it: everything it held goes.
StepResult broken_in_step(const TrentCement& m, const Geometry& g, const Displacements& u, double beta,
                          const Trial& old_trial) {
    StepResult r;
    r.beta = g.alpha;
    r.growth = Growth::broken;
    r.released = stored_energy(old_trial, u);
    r.surface = 4.0 * m.T * g.R * (g.alpha - beta);
    r.mode = dominant_mode(m, old_trial.stress);
    return r;
}

// advance's decisions on its trials, so that one bond's trials evaluated one after the other
// (start) and many bonds' trials evaluated 8 at a time (advance_lanes) are judged by the same
// lines.
//
// (1) The trial with the crack of the previous step (its sigma_e is set here, where (2) needs
// it). True where it decides the step, into r: the crack stays, or gets through at once; else
// (2) needs the trial at step_reach's step_beta.
bool settled_by_old_trial(const TrentCement& m, const CriterionConstants& k, const Geometry& g, const Displacements& u,
                          double beta, double dt, bool breakable, Trial& old_trial, StepResult& r) {
    if (!breakable || below_strength_of(k, old_trial.stress, old_trial.strength)) {
        r = result_from(old_trial, u, Growth::none, m);
        return true;
    }
    old_trial.effective = effective_of(k, old_trial.stress);
    // (2) The criterion holds: the tips run (step_reach).
    if (step_reach(m, g, beta, dt).reaches_limit && m.residual_ligament <= 0.0) {  // the literal rule: at alpha
        r = broken_in_step(m, g, u, beta, old_trial);
        return true;
    }
    return false;
}

// (2) with the trial at the step's reach: broken, grown all the way, or (3) with the full
// length the stress fell below the strength, so the crack stopped inside the step where
// sigma_e(beta) = S(beta) ("exact compatibility within a timestep"): the root of the excess
// sigma_e - S on [beta, step_beta], left to find.
void settle_by_full_trial(const TrentCement& m, const Geometry& g, const Stiffness& intact, const Displacements& u,
                          double beta, double dt, const Trial& old_trial, const Trial& full_trial, AdvanceStart& out) {
    const StepReach reach = step_reach(m, g, beta, dt);
    if (reach.reaches_limit && full_trial.effective >= full_trial.strength) {
        out.result = broken_in_step(m, g, u, beta, old_trial);
        return;
    }
    if (!(full_trial.effective < full_trial.strength)) {
        out.result = grown(m, g, intact, u, beta, old_trial.factors, full_trial, Growth::full);
        return;
    }
    out.arrest = true;
    out.problem = ArrestProblem{&m, g, intact, u, beta, reach.step_beta, old_trial.effective - old_trial.strength,
                                full_trial.effective - full_trial.strength, old_trial.factors};
}

// A bond already broken (the engine should have removed it): inert.
StepResult inert(double beta) {
    StepResult r;
    r.beta = beta;
    r.growth = Growth::broken;
    return r;
}

// advance up to the root of its step (3), with the trials at the ends of the bracket.
struct Started {
    AdvanceStart start;
    Trial old_trial, full_trial;
};

Started start(const TrentCement& m, const CriterionConstants& k, const Geometry& g, const Stiffness& intact,
              double beta, const Displacements& u, double dt, bool breakable) {
    Started s;
    if (beta >= g.alpha) {
        s.start.result = inert(beta);
        return s;
    }
    s.old_trial = evaluate<false>(m, k, g, intact, beta, u);
    if (settled_by_old_trial(m, k, g, u, beta, dt, breakable, s.old_trial, s.start.result)) return s;
    s.full_trial = evaluate(m, k, g, intact, step_reach(m, g, beta, dt).step_beta, u);
    settle_by_full_trial(m, g, intact, u, beta, dt, s.old_trial, s.full_trial, s.start);
    return s;
}

// criterion_constants of the last cement asked for (a batch's bonds mostly share one). Kept
// for one call only: a cement may change between steps at the same address.
class ConstantsOf {
public:
    const CriterionConstants& operator()(const TrentCement* m) {
        if (m != cement_) {
            cement_ = m;
            k_ = criterion_constants(*m);
        }
        return k_;
    }

private:
    const TrentCement* cement_ = nullptr;
    CriterionConstants k_{};
};

#if DEMBOND_AVX512
using L8 = lanes::Lanes8;

// evaluate's trial for one bond per lane, each with its cement's constants and stress measure,
// under the linear damage law: the lane templates evaluate's scalar functions are made of
// (linear_damage_at, secant_law, stress_at, strength_at, effective_at), so each lane has the
// scalar trial's bits.
struct TrialLanes {
    L8 factor, fn, fs, moment, normal, shear, strength, effective;
};

struct BondLanes {
    L8 R, alpha, kn, ks, kr, un, us, theta_r, shear_divisor, griffith_numerator, griffith_denominator, crack_friction;
    lanes::Mask8 ligament;

    // kEffective: as evaluate's (sigma_e left at 0 without it)
    template <bool kEffective = true>
    TrialLanes trial(L8 beta) const {
        TrialLanes t;
        t.factor = linear_damage_at(alpha, beta);
        const SecantForcesOf<L8> f = secant_law<L8>(t.factor, t.factor, t.factor, kn, ks, kr, un, us, theta_r);
        t.fn = f.fn;
        t.fs = f.fs;
        t.moment = f.moment;
        const StressOf<L8> s = stress_at<L8>(ligament, R, alpha, beta, f.fn, f.fs, f.moment);
        t.normal = s.normal;
        t.shear = s.shear;
        t.strength = strength_at<L8>(griffith_numerator, griffith_denominator, beta * R);
        t.effective = kEffective ? effective_at<L8>(shear_divisor, crack_friction, s) : L8(0.0);
        return t;
    }
    L8 excess(L8 beta) const {
        const TrialLanes t = trial(beta);
        return t.effective - t.strength;
    }
};

// value(q) of the bonds group[0 .. count) on 8 lanes, the spare lanes repeating the first.
template <class F>
L8 lane_values(const std::size_t* group, int count, const F& value) {
    alignas(64) double v[8];
    for (int l = 0; l < 8; ++l) v[l] = value(group[l < count ? l : 0]);
    return L8(_mm512_load_pd(v));
}

// The lanes of bonds[group[0 .. count)], 1 <= count <= 8 (the spare lanes repeat the first).
BondLanes bond_lanes(const AdvanceArgs* bonds, const std::size_t* group, int count, ConstantsOf& constants) {
    alignas(64) double v[12][8];
    std::uint8_t ligament = 0;
    for (int l = 0; l < 8; ++l) {
        const AdvanceArgs& q = bonds[group[l < count ? l : 0]];
        const CriterionConstants& k = constants(q.cement);
        const double column[] = {q.g.R,       q.g.alpha, q.intact.kn,     q.intact.ks,         q.intact.kr,
                                 q.u.un,      q.u.us,    q.u.theta_r,     k.shear_divisor,     k.griffith_numerator,
                                 k.griffith_denominator, k.crack_friction};
        for (int c = 0; c < 12; ++c) v[c][l] = column[c];
        if (q.cement->stress_measure == BondStressMeasure::ligament) ligament |= static_cast<std::uint8_t>(1u << l);
    }
    const auto at = [&](int c) { return L8(_mm512_load_pd(v[c])); };
    return BondLanes{at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7), at(8), at(9), at(10), at(11),
                     lanes::Mask8{ligament}};
}

// Lanes [0, count) of t as evaluate's Trials at their beta, into trials[l] (the linear law: one
// factor for every mode).
void store_trials(const TrialLanes& t, L8 beta, int count, Trial* trials) {
    alignas(64) double v[9][8];
    const L8* fields[] = {&beta, &t.factor, &t.fn, &t.fs, &t.moment, &t.normal, &t.shear, &t.strength, &t.effective};
    for (int c = 0; c < 9; ++c) _mm512_store_pd(v[c], fields[c]->v);
    for (int l = 0; l < count; ++l) {
        Trial& r = trials[l];
        r.beta = v[0][l];
        r.factors = DamageFactors{v[1][l], v[1][l], v[1][l]};
        r.fn = v[2][l];
        r.fs = v[3][l];
        r.moment = v[4][l];
        r.stress = BondStress{v[5][l], v[6][l]};
        r.strength = v[7][l];
        r.effective = v[8][l];
    }
}

// advance for the bonds group[0 .. count), 1 <= count <= 8, under the linear damage law and
// with beta < alpha: the trials and the arrest root 8 lanes at a time, each lane judged by
// start's own lines (settled_by_old_trial, settle_by_full_trial), so each gets advance's bits.
// The lanes that are settled (or spare) ride along in the later trials and take no search.
void advance_lanes(const AdvanceArgs* args, const std::size_t* group, int count, StepResult* out,
                   ConstantsOf& constants) {
    const BondLanes lanes = bond_lanes(args, group, count, constants);
    const L8 beta = lane_values(group, count, [&](std::size_t q) { return args[q].beta; });
    // (1) at the cracks of the previous step
    Trial old_trials[8], full_trials[8];
    store_trials(lanes.trial<false>(beta), beta, count, old_trials);
    alignas(64) double step_beta[8];
    _mm512_store_pd(step_beta, beta.v);
    std::uint8_t growing = 0;
    for (int l = 0; l < count; ++l) {
        const AdvanceArgs& a = args[group[l]];
        if (settled_by_old_trial(*a.cement, constants(a.cement), a.g, a.u, a.beta, a.dt, a.breakable, old_trials[l],
                                 out[group[l]]))
            continue;
        growing |= static_cast<std::uint8_t>(1u << l);
        step_beta[l] = step_reach(*a.cement, a.g, a.beta, a.dt).step_beta;
    }
    if (growing == 0) return;
    // (2) at the step's reach
    const L8 reach(_mm512_load_pd(step_beta));
    store_trials(lanes.trial(reach), reach, count, full_trials);
    alignas(64) double excess_lo[8] = {}, excess_hi[8] = {};
    ArrestProblem problems[8];
    std::uint8_t arrest = 0;
    for (int l = 0; l < count; ++l) {
        if (!(growing >> l & 1u)) continue;
        const AdvanceArgs& a = args[group[l]];
        AdvanceStart started;
        settle_by_full_trial(*a.cement, a.g, a.intact, a.u, a.beta, a.dt, old_trials[l], full_trials[l], started);
        if (!started.arrest) {
            out[group[l]] = started.result;
            continue;
        }
        arrest |= static_cast<std::uint8_t>(1u << l);
        problems[l] = started.problem;
        excess_lo[l] = started.problem.excess_lo;
        excess_hi[l] = started.problem.excess_hi;
    }
    if (arrest == 0) return;
    // (3) the roots on [beta, step_beta], and the trials there
    const L8 root = brent_root<L8>([&](L8 b) { return lanes.excess(b); }, beta, reach, L8(_mm512_load_pd(excess_lo)),
                                   L8(_mm512_load_pd(excess_hi)), !lanes::Mask8{arrest});
    Trial ends[8];
    store_trials(lanes.trial(root), root, count, ends);
    for (int l = 0; l < count; ++l)
        if (arrest >> l & 1u) out[group[l]] = arrested(problems[l], ends[l]);
}
#endif

}  // namespace

AdvanceStart start_advance(const TrentCement& m, const Geometry& g, const Stiffness& intact, double beta,
                           const Displacements& u, double dt, bool breakable) {
    return start(m, criterion_constants(m), g, intact, beta, u, dt, breakable).start;
}

#if DEMBOND_AVX512
// The linear law's bonds 8 at a time (advance_lanes): their latencies (a division or a square
// root at every stage of a trial, a dozen trials in a row in a root search) overlap.
void advance_many(const AdvanceArgs* args, std::size_t n, StepResult* out) {
    ConstantsOf constants;
    std::size_t group[8];
    int filled = 0;
    for (std::size_t q = 0; q < n; ++q) {
        const AdvanceArgs& a = args[q];
        if (a.cement->damage_law == DamageLaw::linear && a.beta < a.g.alpha) {
            group[filled++] = q;
            if (filled == 8) {
                advance_lanes(args, group, filled, out, constants);
                filled = 0;
            }
            continue;
        }
        out[q] = advance(*a.cement, a.g, a.intact, a.beta, a.u, a.dt, a.breakable);  // the exact law's factors are scalar
    }
    if (filled > 0) advance_lanes(args, group, filled, out, constants);
}
#else
// Without the vector unit: one bond at a time.
void advance_many(const AdvanceArgs* args, std::size_t n, StepResult* out) {
    for (std::size_t q = 0; q < n; ++q) {
        const AdvanceArgs& a = args[q];
        out[q] = advance(*a.cement, a.g, a.intact, a.beta, a.u, a.dt, a.breakable);
    }
}
#endif

// One step of one bond (docs/model.md §9, paper eqs. 2-4).
StepResult advance(const TrentCement& m, const Geometry& g, const Stiffness& intact,
                   double beta, const Displacements& u, double dt, bool breakable) {
    const CriterionConstants k = criterion_constants(m);
    const Started s = start(m, k, g, intact, beta, u, dt, breakable);
    if (!s.start.arrest) return s.start.result;
    // the root one trial at a time, keeping the trials: the one at the root is not recomputed
    const ArrestProblem& p = s.start.problem;
    TrialMemo trials;
    trials.keep(s.old_trial);
    trials.keep(s.full_trial);
    const auto excess = [&](double b) {
        const Trial t = evaluate(m, k, g, intact, b, u);
        trials.keep(t);
        return t.effective - t.strength;
    };
    const double arrest_beta = brent_root(excess, p.beta, p.hi, p.excess_lo, p.excess_hi);
    const Trial* kept = trials.find(arrest_beta);
    return arrested(p, kept ? *kept : evaluate(m, k, g, intact, arrest_beta, u));
}

}  // namespace dembond::trent
