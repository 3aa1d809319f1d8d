// Fracture of the Trent bond: stresses in the cement, the modified Griffith criterion
// (paper eq. 5) and crack growth at the finite tip speed d with exact compatibility inside a
// time step (paper §2.2, eqs. 2-4; docs/model.md §8-§9). See docs/bond-model.md.
//
// The arrest root of a crack that stops inside the step is a lane template (brent_root and
// ArrestLanes below), so that a caller with many bonds finds 8 roots per search
// (start_advance, arrest_roots, finish_advance): their latencies overlap, and each lane gets
// the bits of advance's own one-at-a-time search (docs/performance.md).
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
    return effective_at<double>(k.shear_divisor, StressOf<double>{s.normal, s.shear});
}

double strength_of(const CriterionConstants& k, double c) {
    return strength_at<double>(k.griffith_numerator, k.griffith_denominator, c);
}

// below_strength (below) with the constants given.
bool below_strength_of(const CriterionConstants& k, const BondStress& s, double strength) {
    const SettledCriterionOf<double> c =
        settle_criterion(k.shear_divisor, StressOf<double>{s.normal, s.shear}, strength);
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
// For any lane type (src/engine/lanes.hpp): each lane runs its own search, its choices made
// with selects, and keeps its root from the iteration it ends at while the others go on, so
// every lane gets the root the scalar search (L = double) finds for it, to the bit.
template <class L, class F>
L brent_root(const F& h, L lo, L hi, L h_lo, L h_hi) {
    using Mask = decltype(L(0.0) < L(0.0));
    using lanes::abs;
    using lanes::select;
    constexpr double eps = std::numeric_limits<double>::epsilon();
    const L zero(0.0), one(1.0), two(2.0);
    L a = lo, b = hi, c = hi;
    L fa = h_lo, fb = h_hi, fc = h_hi;
    L d = b - a, e = d;
    L root = b;
    Mask done = zero > zero;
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
    return {std::sqrt(2.0 * (1.0 + m.nu)), std::numbers::pi * m.T * m.E, 2.0 * (1.0 - m.nu * m.nu)};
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
    const double shear_term = s.shear * s.shear / (2.0 * (1.0 + m.nu));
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

// advance up to the root of its step (3), with the trials at the ends of the bracket.
struct Started {
    AdvanceStart start;
    Trial old_trial, full_trial;
};

Started start(const TrentCement& m, const CriterionConstants& k, const Geometry& g, const Stiffness& intact,
              double beta, const Displacements& u, double dt, bool breakable) {
    Started s;
    StepResult& r = s.start.result;
    if (beta >= g.alpha) {  // already broken (the engine should have removed it): inert
        r.beta = beta;
        r.growth = Growth::broken;
        return s;
    }

    // (1) Trial with the crack of the previous step.
    Trial& old_trial = s.old_trial;
    old_trial = evaluate<false>(m, k, g, intact, beta, u);
    if (!breakable || below_strength_of(k, old_trial.stress, old_trial.strength)) {
        r = result_from(old_trial, u, Growth::none, m);
        return s;
    }
    old_trial.effective = effective_of(k, old_trial.stress);

    // (2) The criterion holds: the tips run at d for the whole step, unless they get through.
    // "Through" is alpha (1 - residual_ligament) (TrentCement::residual_ligament): a tip that
    // gets there with the criterion still holding breaks the bond. With a residual > 0 that
    // test is made at the threshold itself, so the breaking opening does not depend on dt.
    const double limit = g.alpha * (1.0 - m.residual_ligament);
    const double full_beta = beta + m.crack_speed * dt / g.R;
    const bool reaches_limit = full_beta >= limit;
    const auto broken = [&] {
        r.beta = g.alpha;
        r.growth = Growth::broken;
        r.released = stored_energy(old_trial, u);  // everything the bond held goes
        r.surface = 4.0 * m.T * g.R * (g.alpha - beta);
        r.mode = dominant_mode(m, old_trial.stress);
        return s;
    };
    if (reaches_limit && m.residual_ligament <= 0.0) return broken();  // the literal rule: at alpha
    const double step_beta = reaches_limit ? limit : full_beta;
    s.full_trial = evaluate(m, k, g, intact, step_beta, u);
    const Trial& full_trial = s.full_trial;
    if (reaches_limit && full_trial.effective >= full_trial.strength) return broken();
    if (!(full_trial.effective < full_trial.strength)) {
        r = grown(m, g, intact, u, beta, old_trial.factors, full_trial, Growth::full);
        return s;
    }

    // (3) With the full length the stress fell below the strength: the crack stopped inside
    // the step where sigma_e(beta) = S(beta) ("exact compatibility within a timestep"), the
    // root of the excess sigma_e - S on [beta, step_beta].
    s.start.arrest = true;
    s.start.problem = ArrestProblem{&m, g, intact, u, beta, step_beta, old_trial.effective - old_trial.strength,
                                    full_trial.effective - full_trial.strength, old_trial.factors};
    return s;
}

// The root of one problem, one trial at a time.
double scalar_root(const ArrestProblem& p) {
    const CriterionConstants k = criterion_constants(*p.cement);
    const auto excess = [&](double b) {
        const Trial t = evaluate(*p.cement, k, p.g, p.intact, b, p.u);
        return t.effective - t.strength;
    };
    return brent_root(excess, p.beta, p.hi, p.excess_lo, p.excess_hi);
}

#if DEMBOND_AVX512
// evaluate's excess sigma_e - S for one bond per lane, each with its cement's constants and
// stress measure, under the linear damage law: the lane templates evaluate's scalar functions
// are made of (linear_damage_at, secant_law, stress_at, strength_at, effective_at), so each
// lane has the scalar excess's bits.
struct ArrestLanes {
    using L = lanes::Lanes8;
    L R, alpha, kn, ks, kr, un, us, theta_r, shear_divisor, griffith_numerator, griffith_denominator;
    lanes::Mask8 ligament;

    L excess(L beta) const {
        const L factor = linear_damage_at(alpha, beta);
        const SecantForcesOf<L> f = secant_law<L>(factor, factor, factor, kn, ks, kr, un, us, theta_r);
        const StressOf<L> s = stress_at<L>(ligament, R, alpha, beta, f.fn, f.fs, f.moment);
        return effective_at<L>(shear_divisor, s) - strength_at<L>(griffith_numerator, griffith_denominator, beta * R);
    }
};

// The roots of problems group[0 .. count), 2 <= count <= 8, on 8 lanes (the spare lanes
// repeat the first problem; their roots are dropped).
void lane_roots(const ArrestProblem* p, const std::size_t* group, int count, double* arrest_beta) {
    alignas(64) double v[16][8];
    std::uint8_t ligament = 0;
    for (int l = 0; l < 8; ++l) {
        const ArrestProblem& q = p[group[l < count ? l : 0]];
        const CriterionConstants k = criterion_constants(*q.cement);
        const double column[] = {q.g.R,           q.g.alpha,   q.intact.kn,          q.intact.ks,
                                 q.intact.kr,     q.u.un,      q.u.us,               q.u.theta_r,
                                 k.shear_divisor, k.griffith_numerator, k.griffith_denominator,
                                 q.beta,          q.hi,        q.excess_lo,          q.excess_hi, 0.0};
        for (int c = 0; c < 16; ++c) v[c][l] = column[c];
        if (q.cement->stress_measure == BondStressMeasure::ligament) ligament |= static_cast<std::uint8_t>(1u << l);
    }
    using L = lanes::Lanes8;
    auto at = [&](int c) { return L(_mm512_load_pd(v[c])); };
    const ArrestLanes lanes{at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7), at(8), at(9), at(10),
                            lanes::Mask8{ligament}};
    const L root = brent_root<L>([&](L b) { return lanes.excess(b); }, at(11), at(12), at(13), at(14));
    alignas(64) double out[8];
    _mm512_store_pd(out, root.v);
    for (int l = 0; l < count; ++l) arrest_beta[group[l]] = out[l];
}
#endif

}  // namespace

AdvanceStart start_advance(const TrentCement& m, const Geometry& g, const Stiffness& intact, double beta,
                           const Displacements& u, double dt, bool breakable) {
    return start(m, criterion_constants(m), g, intact, beta, u, dt, breakable).start;
}

// The searches of a batch are independent: 8 at a time, their latencies (a division or a
// square root at every stage of a trial, a dozen trials in a row) overlap.
void arrest_roots(const ArrestProblem* problems, std::size_t n, double* arrest_beta) {
#if DEMBOND_AVX512
    std::size_t group[8];
    int filled = 0;
    for (std::size_t q = 0; q < n; ++q) {
        if (problems[q].cement->damage_law != DamageLaw::linear) {  // the exact law's factors are scalar
            arrest_beta[q] = scalar_root(problems[q]);
            continue;
        }
        group[filled++] = q;
        if (filled == 8) {
            lane_roots(problems, group, filled, arrest_beta);
            filled = 0;
        }
    }
    if (filled == 1) arrest_beta[group[0]] = scalar_root(problems[group[0]]);
    if (filled > 1) lane_roots(problems, group, filled, arrest_beta);
#else
    for (std::size_t q = 0; q < n; ++q) arrest_beta[q] = scalar_root(problems[q]);
#endif
}

StepResult finish_advance(const ArrestProblem& p, double arrest_beta) {
    const Trial end = evaluate(*p.cement, criterion_constants(*p.cement), p.g, p.intact, arrest_beta, p.u);
    return grown(*p.cement, p.g, p.intact, p.u, p.beta, p.factors, end, Growth::arrested);
}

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
    return grown(m, g, intact, u, beta, p.factors, kept ? *kept : evaluate(m, k, g, intact, arrest_beta, u),
                 Growth::arrested);
}

}  // namespace dembond::trent
