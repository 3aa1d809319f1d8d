// The Trent bond's per-step laws for any lane type (src/core/lanes.hpp): the secant law of
// eqs. 3-4 (docs/model.md §9), the linear damage factor of eq. 2, the stresses over the loaded
// width, the settled test of the criterion of eq. 5 and the intact bond's hold under it
// (docs/model.md §8). These are the one definition that trent::advance and the scalar
// criterion (trent_fracture.cpp), the engine's shortcut (bond_fast.hpp), the fast path's scalar
// bond loop (L = double) and its AVX-512 bond kernel (L = Lanes8) call, so that every path
// gives the same bits.
#pragma once

#include <limits>

#include "dembond/trent_bond.hpp"
#include "core/lanes.hpp"

namespace dembond::trent {

template <class L>
struct SecantForcesOf {
    L fn = L(0.0), fs = L(0.0), moment = L(0.0);
};
using SecantForces = SecantForcesOf<double>;

/// The forces of bonds with damage factors f_n, f_s, f_b (per lane), intact stiffnesses kn,
/// ks, kr and end-of-step displacements un, us, theta_r (see Displacements): the intact kn in
/// compression, where the crack faces close.
template <class L>
inline SecantForcesOf<L> secant_law(L f_normal, L f_shear, L f_bending, L kn, L ks, L kr, L un, L us, L theta_r) {
    return {lanes::choose(un >= L(0.0), f_normal * kn, kn) * un, f_shear * ks * us, f_bending * kr * theta_r};
}

/// The same with one set of damage factors for every lane.
template <class L>
inline SecantForcesOf<L> secant_law(const DamageFactors& f, L kn, L ks, L kr, L un, L us, L theta_r) {
    return secant_law<L>(L(f.normal), L(f.shear), L(f.bending), kn, ks, kr, un, us, theta_r);
}

inline SecantForces secant_forces(const DamageFactors& f, const Stiffness& intact, const Displacements& u) {
    return secant_law<double>(f, intact.kn, intact.ks, intact.kr, u.un, u.us, u.theta_r);
}

/// damage_factors' factor of the linear law (every mode's) for lanes: 1 - beta / alpha, 1 for an
/// intact bond (beta <= 0) and 0 at or past the width.
template <class L>
inline L linear_damage_at(L alpha, L beta) {
    return lanes::select(beta <= L(0.0), L(1.0), lanes::select(beta >= alpha, L(0.0), linear_damage_factor(alpha, beta)));
}

// ---- the criterion of eq. 5, per lane --------------------------------------------------------

/// The constants of one cement's criterion, computed once (the scalar functions and the
/// kernels' per-material lanes take them from here, so both divide by the same doubles).
struct CriterionConstants {
    double shear_divisor;          // sqrt(2 (1 + nu)): sigma_s over it is the shear term's root
    double griffith_numerator;     // pi T E
    double griffith_denominator;   // 2 (1 - nu^2): S(c)^2 = numerator / (denominator c)
    double crack_friction;         // mu_c (driving_shear)
};
CriterionConstants criterion_constants(const TrentCement& m);

/// The loaded half-width h / R of the stress measure (bond_stress): alpha for the nominal
/// measure, alpha - beta for the ligament measure; times R.
template <class L>
inline L loaded_half_width(bool ligament, L R, L alpha, L beta) {
    return ligament ? (alpha - beta) * R : alpha * R;
}

template <class L>
struct StressOf {
    L normal, shear;
};

/// sigma_n = fn / (2 h) + 3 |m| / (2 h^2) and sigma_s = fs / (2 h) over a half-width h > 0.
template <class L>
inline StressOf<L> stress_over_width(L h, L fn, L fs, L moment) {
    return {fn / (L(2.0) * h) + L(3.0) * lanes::abs(moment) / (L(2.0) * h * h), fs / (L(2.0) * h)};
}

/// S(c) for c = beta R > 0 (griffith_strength), from CriterionConstants' numerator and
/// denominator (per lane: a kernel's bonds may be of several cements).
template <class L>
inline L griffith_strength_of(L numerator, L denominator, L c) {
    return lanes::sqrt(numerator / (denominator * c));
}

/// bond_stress for lanes: the stresses over the loaded half-width of each lane's measure
/// (`ligament`: a mask, a bool for L = double), and where no width is left (the ligament
/// measure at beta >= alpha) the signed infinity of each force (a bending moment: +infinity).
template <class L, class M>
inline StressOf<L> stress_at(M ligament, L R, L alpha, L beta, L fn, L fs, L moment) {
    const L h = lanes::select(ligament, loaded_half_width<L>(true, R, alpha, beta),
                              loaded_half_width<L>(false, R, alpha, beta));
    const StressOf<L> over = stress_over_width<L>(h, fn, fs, moment);
    const M width = h > L(0.0);
    if (lanes::all(width)) return over;
    const L infinity(std::numeric_limits<double>::infinity());
    const auto on_no_width = [&](L force) {
        return lanes::select(force > L(0.0), infinity, lanes::select(force < L(0.0), -infinity, L(0.0)));
    };
    return {lanes::select(width, over.normal, lanes::select(moment != L(0.0), infinity, on_no_width(fn))),
            lanes::select(width, over.shear, on_no_width(fs))};
}

/// S(c) of eq. 5 for lanes: infinite for c <= 0 (an intact bond has no flaw to grow).
template <class L>
inline L strength_at(L numerator, L denominator, L c) {
    return lanes::select(c > L(0.0), griffith_strength_of<L>(numerator, denominator, c),
                         L(std::numeric_limits<double>::infinity()));
}

/// The shear stress that drives the crack: with friction mu_c > 0 on the closed faces,
/// |sigma_s| less mu_c times the compression max(-sigma_n, 0), and not below 0 (McClintock and
/// Walsh 1962: a closed crack slides only once the shear overcomes its faces' friction); where
/// mu_c = 0, sigma_s itself, so that eq. 5 as printed keeps its bits (and an infinite
/// compression, of the ligament measure with no ligament, never meets 0 times infinity). An
/// infinite shear against an infinite compression drives nothing.
template <class L>
inline L driving_shear(L friction, StressOf<L> s) {
    const L relieved = lanes::abs(s.shear) - friction * lanes::max(-s.normal, L(0.0));
    return lanes::select(friction > L(0.0), lanes::select(relieved > L(0.0), relieved, L(0.0)), s.shear);
}

/// sigma_e of eq. 5 for lanes: only tension drives the crack (sigma_n+ = max(sigma_n, 0)), and
/// the shear that the faces' friction leaves (driving_shear).
template <class L>
inline L effective_at(L shear_divisor, L friction, StressOf<L> s) {
    return lanes::hypot(lanes::max(s.normal, L(0.0)), driving_shear(friction, s) / shear_divisor);
}

/// The criterion's comparison sigma_e < S settled without hypot, where it can be (see
/// below_strength in trent_fracture.cpp for why the band is safe): `below` where sigma_e < S
/// surely holds, `above` where it surely does not; neither where hypot must decide, from the
/// `tension` (sigma_n+) and `shear` (sigma_s over CriterionConstants' shear_divisor) given back.
template <class L>
struct SettledCriterionOf {
    using Mask = decltype(L(0.0) < L(0.0));
    L tension, shear;
    Mask below, above;
};

template <class L>
inline SettledCriterionOf<L> settle_criterion(L shear_divisor, L friction, StressOf<L> s, L strength) {
    using Mask = typename SettledCriterionOf<L>::Mask;
    const L tension = lanes::max(s.normal, L(0.0));
    const L shear = driving_shear(friction, s) / shear_divisor;
    const L q = tension * tension + shear * shear;
    const L s2 = strength * strength;
    const Mask squares_exact = static_cast<Mask>((q < L(1e300)) & (s2 < L(1e300)) & (s2 > L(1e-250)));
    return {tension, shear, static_cast<Mask>(squares_exact & (q < s2 * L(1.0 - 1e-12))),
            static_cast<Mask>(squares_exact & (q > s2 * L(1.0 + 1e-12)))};
}

/// Whether an intact bond (beta = 0) surely holds: its stresses are below 1e300 in size and
/// its cement has 1 + nu > 0 (nu_valid). S(0) is infinite (eq. 5), so the criterion
/// sigma_e >= S cannot hold while sigma_e is finite, and the root of two squares below 1e300
/// is finite; where 1 + nu <= 0 the shear term has no positive divisor and the full update
/// decides. One rule for update_trent_bond_fast (L = double) and the AVX-512 bond kernel.
template <class L>
inline auto intact_holds(StressOf<L> s, decltype(L(0.0) < L(0.0)) nu_valid) {
    using Mask = decltype(L(0.0) < L(0.0));
    return static_cast<Mask>((lanes::abs(s.normal) < L(1e300)) & (lanes::abs(s.shear) < L(1e300)) & nu_valid);
}

}  // namespace dembond::trent
