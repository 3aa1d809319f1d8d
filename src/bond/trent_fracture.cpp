// Fracture of the Trent bond: stresses in the cement, the modified Griffith criterion
// (paper eq. 5) and crack growth at the finite tip speed d with exact compatibility inside a
// time step (paper §2.2, eqs. 2-4; docs/model.md §8-§9). See docs/bond-model.md.
#include "dembond/trent_bond.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "bond/trent_secant.hpp"

namespace dembond::trent {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// The signed infinity a stress takes when its force acts on a ligament of zero width.
double stress_on_no_width(double force) {
    if (force > 0.0) return infinity;
    if (force < 0.0) return -infinity;
    return 0.0;
}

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
    const double tension = std::max(s.normal, 0.0);
    return lanes::hypot(tension, s.shear / k.shear_divisor);
}

double strength_of(const CriterionConstants& k, double c) {
    if (!(c > 0.0)) return infinity;  // beta = 0: a perfect bond has no flaw to grow
    return griffith_strength_of(k.griffith_numerator, k.griffith_denominator, c);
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
template <class F>
double brent_root(const F& h, double lo, double hi, double h_lo, double h_hi) {
    constexpr double eps = std::numeric_limits<double>::epsilon();
    double a = lo, b = hi, c = hi;
    double fa = h_lo, fb = h_hi, fc = h_hi;
    double d = b - a, e = d;
    for (int iteration = 0; iteration < 200; ++iteration) {
        if ((fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0)) {
            c = a;
            fc = fa;
            d = e = b - a;
        }
        if (std::abs(fc) < std::abs(fb)) {
            a = b; b = c; c = a;
            fa = fb; fb = fc; fc = fa;
        }
        const double tolerance = 2.0 * eps * std::abs(b);
        const double half_bracket = 0.5 * (c - b);
        if (fb == 0.0) return b;
        if (std::abs(half_bracket) <= tolerance) return fb < 0.0 ? b : c;
        if (std::abs(e) >= tolerance && std::abs(fa) > std::abs(fb)) {
            // Inverse quadratic interpolation, or secant when only two points are distinct.
            const double s = fb / fa;
            double p, q;
            if (a == c) {
                p = 2.0 * half_bracket * s;
                q = 1.0 - s;
            } else {
                const double qa = fa / fc, r = fb / fc;
                p = s * (2.0 * half_bracket * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if (p > 0.0) q = -q;
            p = std::abs(p);
            if (2.0 * p < std::min(3.0 * half_bracket * q - std::abs(tolerance * q),
                                   std::abs(e * q))) {
                e = d;
                d = p / q;
            } else {  // interpolation would leave the bracket or converge too slowly: bisect
                d = half_bracket;
                e = d;
            }
        } else {
            d = half_bracket;
            e = d;
        }
        a = b;
        fa = fb;
        b += std::abs(d) > tolerance ? d : std::copysign(tolerance, half_bracket);
        fb = h(b);
    }
    return b;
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
    const double half_width =
        loaded_half_width(m.stress_measure == BondStressMeasure::ligament, R, alpha, beta);
    BondStress s;
    if (!(half_width > 0.0)) {  // ligament measure at beta >= alpha: no cement left
        s.normal = moment != 0.0 ? infinity : stress_on_no_width(fn);
        s.shear = stress_on_no_width(fs);
        return s;
    }
    const StressOf<double> over = stress_over_width(half_width, fn, fs, moment);
    s.normal = over.normal;
    s.shear = over.shear;
    return s;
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

// One step of one bond (docs/model.md §9, paper eqs. 2-4).
StepResult advance(const TrentCement& m, const Geometry& g, const Stiffness& intact,
                   double beta, const Displacements& u, double dt, bool breakable) {
    if (beta >= g.alpha) {  // already broken (the engine should have removed it): inert
        StepResult r;
        r.beta = beta;
        r.growth = Growth::broken;
        return r;
    }

    // (1) Trial with the crack of the previous step.
    const CriterionConstants k = criterion_constants(m);
    Trial old_trial = evaluate<false>(m, k, g, intact, beta, u);
    if (!breakable || below_strength_of(k, old_trial.stress, old_trial.strength))
        return result_from(old_trial, u, Growth::none, m);
    old_trial.effective = effective_of(k, old_trial.stress);

    // (2) The criterion holds: the tips run at d for the whole step, unless they get through.
    // "Through" is alpha (1 - residual_ligament) (TrentCement::residual_ligament): a tip that
    // gets there with the criterion still holding breaks the bond. With a residual > 0 that
    // test is made at the threshold itself, so the breaking opening does not depend on dt.
    const double limit = g.alpha * (1.0 - m.residual_ligament);
    const double full_beta = beta + m.crack_speed * dt / g.R;
    const bool reaches_limit = full_beta >= limit;
    const auto broken = [&] {
        StepResult r;
        r.beta = g.alpha;
        r.growth = Growth::broken;
        r.released = stored_energy(old_trial, u);  // everything the bond held goes
        r.surface = 4.0 * m.T * g.R * (g.alpha - beta);
        r.mode = dominant_mode(m, old_trial.stress);
        return r;
    };
    if (reaches_limit && m.residual_ligament <= 0.0) return broken();  // the literal rule: at alpha
    const double step_beta = reaches_limit ? limit : full_beta;
    const Trial full_trial = evaluate(m, k, g, intact, step_beta, u);
    if (reaches_limit && full_trial.effective >= full_trial.strength) return broken();
    Trial end = full_trial;
    Growth growth = Growth::full;

    // (3) With the full length the stress fell below the strength: the crack stopped inside
    // the step where sigma_e(beta) = S(beta) ("exact compatibility within a timestep").
    if (full_trial.effective < full_trial.strength) {
        TrialMemo trials;
        trials.keep(old_trial);
        trials.keep(full_trial);
        const auto excess = [&](double b) {
            const Trial t = evaluate(m, k, g, intact, b, u);
            trials.keep(t);
            return t.effective - t.strength;
        };
        const double arrest_beta =
            brent_root(excess, beta, step_beta, old_trial.effective - old_trial.strength,
                       full_trial.effective - full_trial.strength);
        const Trial* kept = trials.find(arrest_beta);
        end = kept ? *kept : evaluate(m, k, g, intact, arrest_beta, u);
        growth = Growth::arrested;
    }

    StepResult r = result_from(end, u, growth, m);
    r.released = released_energy(intact, old_trial.factors, end.factors, u);
    r.surface = 4.0 * m.T * g.R * (end.beta - beta);
    return r;
}

}  // namespace dembond::trent
