// The Trent bond (paper §2, docs/model.md §6-§9): elastic stiffness from integrating cement
// fibres between two disks (eq. 1 and its shear and bending analogues), the modified
// Griffith criterion (eq. 5) and crack growth at a finite speed with exact compatibility
// inside a time step (eqs. 2-4). Pure functions of parameters, geometry and state:
// the engine's bond loop owns the iteration and the kinematics.
#pragma once

#include <cstddef>

#include "dembond/materials.hpp"

namespace dembond::trent {

// ---- stiffness (eq. 1) -----------------------------------------------------------------

/// K(alpha, beta, delta) = kn / E of eq. 1 in closed form, per unit thickness
/// (dimensionless): the integral of cos w / (a - cos w) dw from asin(beta) to asin(alpha),
/// a = 1 + delta. Requires 0 <= beta <= alpha <= 1, delta > 0.
double tension_integral(double alpha, double beta, double delta);
/// The same integral by adaptive Gauss-Kronrod quadrature (the test oracle).
double tension_integral_quadrature(double alpha, double beta, double delta);
/// B(alpha, beta, delta) = integral of sin^2 w cos w / (a - cos w) dw over the same limits:
/// kr = E R^2 B (a relative rotation theta stretches the fibre at height y by y theta).
double bending_integral(double alpha, double beta, double delta);
double bending_integral_quadrature(double alpha, double beta, double delta);

/// The paper's eq. 1 bracket, -w + a / sqrt(a^2 - 1) arccos((a cos w - 1) / (a - cos w)),
/// a = 1 + delta, for 0 <= w <= pi/2: an antiderivative of tension_integrand. The difference
/// of two values cancels badly when the limits are close; tension_integral uses an
/// algebraically identical form that does not.
double tension_antiderivative(double w, double delta);
/// The fibre integrands of eq. 1 and of the bending mode: cos w / (a - cos w) and
/// sin^2 w cos w / (a - cos w).
double tension_integrand(double w, double delta);
double bending_integrand(double w, double delta);

/// Intact (beta = 0) stiffness of a bond of pair radius R (m).
struct Stiffness {
    double kn = 0.0;  ///< N/m^2: E K(alpha, 0, delta)
    double ks = 0.0;  ///< N/m^2: G K(alpha, 0, delta), G = E / (2 (1 + nu))  [choice: fibres in simple shear]
    double kr = 0.0;  ///< N/rad: E R^2 B(alpha, 0, delta)
};
Stiffness intact_stiffness(const TrentCement& m, double R, double alpha, double delta);

/// Remaining fraction of the intact stiffness at crack half-length beta (both / R).
/// Linear law (eq. 2): 1 - beta/alpha for every mode. Exact law: K(beta)/K(0) for normal
/// and shear, B(beta)/B(0) for bending.
struct DamageFactors {
    double normal = 1.0;
    double shear = 1.0;
    double bending = 1.0;
};
/// Eq. 2's factor of a crack 0 < beta < alpha, the same on every mode: the share of the
/// cemented width still intact. A template so that the engine's vector kernels (lane types,
/// src/core/lanes.hpp) evaluate the same expression.
template <class L>
inline L linear_damage_factor(L alpha, L beta) {
    return L(1.0) - beta / alpha;
}
/// Eq. 1 with the crack over its intact value (the exact law, 0 < beta < alpha).
DamageFactors exact_damage_factors(double alpha, double beta, double delta);
/// Inline: the bond loops and the servo's plant evaluate it for every bond at every step.
inline DamageFactors damage_factors(DamageLaw law, double alpha, double beta, double delta) {
    if (beta <= 0.0) return {};
    if (beta >= alpha) return {0.0, 0.0, 0.0};
    if (law == DamageLaw::linear) {
        const double remaining = linear_damage_factor(alpha, beta);
        return {remaining, remaining, remaining};
    }
    return exact_damage_factors(alpha, beta, delta);
}

// ---- stress and strength (eq. 5) -------------------------------------------------------

/// Nominal stresses of a bond carrying normal force fn (tension positive, N/m), shear force
/// fs (N/m) and bending moment m (N m/m), per the material's stress measure.
struct BondStress {
    /// sigma_n = fn / (2 h) + 3 |m| / (2 h^2), Pa: the mean tension over the loaded width 2 h
    /// plus the extra tension of the extreme fibre in bending (I = (2 h)^3 / 12 per unit
    /// thickness). h = alpha R for the nominal measure, (alpha - beta) R for the ligament
    /// measure; tension positive.
    double normal = 0.0;
    double shear = 0.0;   ///< sigma_s = fs / w; Pa
};
BondStress bond_stress(const TrentCement& m, double R, double alpha, double beta,
                       double fn, double fs, double moment);
/// sigma_e: the square root of the criterion's left side, sigma_n+^2 + sigma_s^2 / (2 (1 + nu)), Pa.
double effective_stress(const TrentCement& m, const BondStress& s);
/// effective_stress(m, s) < strength, the same outcome for every input, computed without
/// hypot wherever the squares settle it (the criterion's test in every step of every bond).
bool below_strength(const TrentCement& m, const BondStress& s, double strength);
/// S(c): the square root of the criterion's right side, pi T E / (2 (1 - nu^2) c), Pa;
/// c = beta R is the crack half-length in m. Infinite for c = 0.
double griffith_strength(const TrentCement& m, double c);
/// Which term of the criterion's left side dominates: tension when sigma_n+^2 is at least 90%
/// of it, shear when sigma_s^2 / (2 (1 + nu)) is, mixed otherwise (tension for a zero stress).
BreakMode dominant_mode(const TrentCement& m, const BondStress& s);

// ---- one time step of one bond (docs/model.md §9) -----------------------------------------

struct Geometry {
    double R = 0.0;      ///< pair radius, m
    double alpha = 0.0;  ///< cement half-width / R
    double delta = 0.0;  ///< half-gap / R
};

/// The total elastic displacements of the bond at the end of the step.
struct Displacements {
    double un = 0.0;       ///< opening (centre distance minus rest length), m; < 0 in compression
    double us = 0.0;       ///< shear displacement, m
    double theta_r = 0.0;  ///< relative rotation, rad
};

// The secant law of eqs. 3-4 (the forces of given displacements at a given crack) is
// trent::secant_law in src/bond/trent_secant.hpp, a template over the engine's lane types.

enum class Growth : unsigned char { none, full, arrested, broken };

struct StepResult {
    double beta = 0.0;        ///< crack half-length / R at the end of the step
    double fn = 0.0;          ///< N/m, tension positive (compression uses the intact kn: the crack closes)
    double fs = 0.0;          ///< N/m
    double moment = 0.0;      ///< N m/m
    double energy = 0.0;      ///< strain energy stored at the end of the step, J/m
    double released = 0.0;    ///< strain energy released by the stiffness loss in this step, J/m
    double surface = 0.0;     ///< nominal surface energy of the new crack, 4 T R (beta' - beta), J/m
    Growth growth = Growth::none;
    BreakMode mode = BreakMode::tension;  ///< which term of eq. 5 dominated (meaningful when broken)
};

/// Advances one bond by one step of length dt (s): the trial state with the old crack,
/// then no growth, full growth d dt, or arrest inside the step where sigma_e = S (a
/// bracketed root to round-off); a crack that reaches alpha breaks the bond (forces zero,
/// all stored energy released). `breakable = false` skips fracture entirely.
StepResult advance(const TrentCement& m, const Geometry& g, const Stiffness& intact,
                   double beta, const Displacements& u, double dt, bool breakable);

// advance up to the root of its step: for a caller that wants to know whether a step arrests
// a crack (the tests).

/// A crack that stops inside the step (advance's arrest): the root of sigma_e - S on [beta, hi].
struct ArrestProblem {
    const TrentCement* cement = nullptr;
    Geometry g;
    Stiffness intact;
    Displacements u;
    double beta = 0.0;       ///< the crack before the step, where sigma_e - S = excess_lo >= 0
    double hi = 0.0;         ///< the crack grown for the whole step, where sigma_e - S = excess_hi < 0
    double excess_lo = 0.0, excess_hi = 0.0;
    DamageFactors factors;   ///< at beta (the energy released is counted from them)
};

/// advance up to its root: the step's result, or (arrest) the root still to find.
struct AdvanceStart {
    StepResult result;
    bool arrest = false;
    ArrestProblem problem;
};
AdvanceStart start_advance(const TrentCement& m, const Geometry& g, const Stiffness& intact, double beta,
                           const Displacements& u, double dt, bool breakable);

/// advance's arguments, for advance_many.
struct AdvanceArgs {
    const TrentCement* cement = nullptr;
    Geometry g;
    Stiffness intact;
    Displacements u;
    double beta = 0.0;
    double dt = 0.0;
    bool breakable = true;
};
/// advance for n bonds, into out, to the bit: the bonds under the linear damage law 8 at a
/// time (their trials and arrest roots on 8 lanes, in the AVX-512 build), the others one by one.
void advance_many(const AdvanceArgs* args, std::size_t n, StepResult* out);

}  // namespace dembond::trent
