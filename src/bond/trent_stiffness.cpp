// Elastic stiffness of the Trent bond (paper §2.1, Fig. 3, eq. 1; docs/model.md §6) and its loss
// with the crack (eq. 2 and the exact fibre-integral ratio; docs/model.md §7).
//
// Geometry: two disks of radius R, centre distance 2 a R with a = 1 + delta. A cement fibre at
// height y = R sin w runs between the two surfaces and has length L(w) = 2 R (a - cos w); the
// cement covers beta <= |sin w| <= alpha. A fibre strip of height dy = R cos w dw and
// modulus E under an opening u carries E u dy / L, so both halves of the bond together give
//     kn = E * integral_{asin beta}^{asin alpha} cos w / (a - cos w) dw = E K(alpha, beta, delta)
// (the 2 of the two halves cancels the 2 in L). A relative rotation theta stretches the fibre
// at y by y theta, which adds y^2 = R^2 sin^2 w to the integrand of the moment:
//     kr = E R^2 * integral sin^2 w cos w / (a - cos w) dw = E R^2 B(alpha, beta, delta).
#include "dembond/trent_bond.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <queue>

namespace dembond::trent {

namespace {

// The angular limits w2 = asin(beta) < w1 = asin(alpha) and the quantities that the closed
// forms need, computed so that nothing cancels when beta is close to alpha.
struct Limits {
    double sin1, cos1;  // sin and cos of w1 = asin(alpha)
    double sin2, cos2;  // sin and cos of w2 = asin(beta)
    double width;       // w1 - w2 >= 0
};

Limits make_limits(double alpha, double beta) {
    Limits l{};
    l.sin1 = alpha;
    l.sin2 = beta;
    l.cos1 = std::sqrt(std::max(0.0, (1.0 - alpha) * (1.0 + alpha)));
    l.cos2 = std::sqrt(std::max(0.0, (1.0 - beta) * (1.0 + beta)));
    // sin(w1 - w2) = alpha cos2 - beta cos1 = (alpha^2 - beta^2) / (alpha cos2 + beta cos1),
    // cos(w1 - w2) = cos1 cos2 + alpha beta; atan2 of the pair is well conditioned everywhere,
    // unlike asin(alpha) - asin(beta) for close limits.
    const double denominator = alpha * l.cos2 + beta * l.cos1;
    const double sin_width =
        denominator > 0.0 ? (alpha - beta) * (alpha + beta) / denominator : 0.0;
    l.width = std::atan2(sin_width, l.cos1 * l.cos2 + alpha * beta);
    return l;
}

// integral_{w2}^{w1} dw / (a - cos w) = 2 / sqrt(a^2 - 1) [atan(k tan(w/2))] with
// k = sqrt((a + 1) / (a - 1)). The difference of the two arctangents is taken in one atan2:
// atan x1 - atan x2 = atan2(x1 - x2, 1 + x1 x2) for x1, x2 >= 0, and
// tan(w1/2) - tan(w2/2) = sin((w1 - w2)/2) / (cos(w1/2) cos(w2/2)).
double reciprocal_integral(const Limits& l, double delta) {
    const double root = std::sqrt(delta * (2.0 + delta));  // sqrt(a^2 - 1), a = 1 + delta
    const double k = std::sqrt((2.0 + delta) / delta);     // sqrt((a + 1)/(a - 1))
    // tan(w/2) = sin w / (1 + cos w); cos(w/2) = sqrt((1 + cos w) / 2).
    const double tan_half1 = l.sin1 / (1.0 + l.cos1);
    const double tan_half2 = l.sin2 / (1.0 + l.cos2);
    const double tan_half_difference =
        std::sin(0.5 * l.width) / std::sqrt(0.25 * (1.0 + l.cos1) * (1.0 + l.cos2));
    const double arctan_difference =
        std::atan2(k * tan_half_difference, 1.0 + k * k * tan_half1 * tan_half2);
    return 2.0 * arctan_difference / root;
}

bool valid_arguments(double alpha, double beta, double delta) {
    return delta > 0.0 && beta >= 0.0 && alpha >= beta && alpha <= 1.0;
}

// ---- adaptive Gauss-Kronrod (7-point Gauss, 15-point Kronrod), the test oracle ----------

// Nodes and weights of QUADPACK's qk15 on [-1, 1]; node 2j+1 is the j-th Gauss node.
constexpr double kronrod_nodes[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
constexpr double kronrod_weights[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double gauss_weights[4] = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct RuleResult {
    double kronrod;
    double error;  // |Kronrod - Gauss|: a (very) pessimistic bound on the Kronrod error
};

template <class F>
RuleResult gauss_kronrod_15(const F& f, double lo, double hi) {
    const double centre = 0.5 * (lo + hi);
    const double half = 0.5 * (hi - lo);
    const double f_centre = f(centre);
    double kronrod = kronrod_weights[7] * f_centre;
    double gauss = gauss_weights[3] * f_centre;
    for (int j = 0; j < 7; ++j) {
        const double dx = half * kronrod_nodes[j];
        const double pair = f(centre - dx) + f(centre + dx);
        kronrod += kronrod_weights[j] * pair;
        if (j % 2 == 1) gauss += gauss_weights[j / 2] * pair;
    }
    return {kronrod * half, std::abs((kronrod - gauss) * half)};
}

// Globally adaptive: keep splitting the piece with the largest error estimate until the sum
// of the estimates is below `relative_tolerance` of the integral, or every remaining estimate
// is at round-off level, or a fixed budget of pieces is spent (so a tolerance that round-off
// makes unreachable cannot run away).
template <class F>
double integrate(const F& f, double lo, double hi) {
    if (!(hi > lo)) return 0.0;
    constexpr double relative_tolerance = 1e-14;
    constexpr double roundoff = 50.0 * std::numeric_limits<double>::epsilon();
    constexpr std::size_t max_pieces = 4000;
    struct Piece {
        double lo, hi, value, error;
        bool operator<(const Piece& other) const { return error < other.error; }
    };
    std::priority_queue<Piece> pieces;
    const RuleResult whole = gauss_kronrod_15(f, lo, hi);
    pieces.push({lo, hi, whole.kronrod, whole.error});
    double total = whole.kronrod;
    double total_error = whole.error;
    while (pieces.size() < max_pieces) {
        const Piece worst = pieces.top();
        const bool converged = total_error <= relative_tolerance * std::abs(total);
        const bool at_roundoff = worst.error <= roundoff * std::abs(worst.value) ||
                                 worst.error <= roundoff * relative_tolerance * std::abs(total);
        const double mid = 0.5 * (worst.lo + worst.hi);
        if (converged || at_roundoff || !(mid > worst.lo && mid < worst.hi)) break;
        pieces.pop();
        const RuleResult left = gauss_kronrod_15(f, worst.lo, mid);
        const RuleResult right = gauss_kronrod_15(f, mid, worst.hi);
        pieces.push({worst.lo, mid, left.kronrod, left.error});
        pieces.push({mid, worst.hi, right.kronrod, right.error});
        total += left.kronrod + right.kronrod - worst.value;
        total_error += left.error + right.error - worst.error;
    }
    // Re-sum from the pieces so that the running updates leave no round-off behind.
    double sum = 0.0;
    while (!pieces.empty()) {
        sum += pieces.top().value;
        pieces.pop();
    }
    return sum;
}

// Fibre length over 2R, a - sqrt(1 - y^2) at height y = sin w, written as
// delta + y^2 / (1 + sqrt(1 - y^2)) so that nothing cancels for small delta.
double fibre_gap(double y, double delta) {
    return delta + y * y / (1.0 + std::sqrt(std::max(0.0, (1.0 - y) * (1.0 + y))));
}

}  // namespace

double tension_integrand(double w, double delta) {
    const double c = std::cos(w);
    return c / (1.0 + delta - c);
}

double bending_integrand(double w, double delta) {
    const double s = std::sin(w);
    return s * s * tension_integrand(w, delta);
}

double tension_antiderivative(double w, double delta) {
    const double a = 1.0 + delta;
    const double c = std::cos(w);
    const double argument = std::clamp((a * c - 1.0) / (a - c), -1.0, 1.0);
    return -w + a / std::sqrt(a * a - 1.0) * std::acos(argument);
}

// Eq. 1. The bracket [-w + a/sqrt(a^2-1) arccos((a cos w - 1)/(a - cos w))] is
// -w + a * integral dw/(a - cos w), because arccos((a cos w - 1)/(a - cos w)) =
// 2 atan(sqrt((a+1)/(a-1)) tan(w/2)) on [0, pi). Its difference between the limits is formed
// here from the width w1 - w2 and one atan2 (see reciprocal_integral), which is the same
// number without the cancellation of subtracting two brackets of order 1..20 when beta is
// close to alpha.
double tension_integral(double alpha, double beta, double delta) {
    if (!valid_arguments(alpha, beta, delta)) return std::nan("");
    if (alpha == beta) return 0.0;
    const Limits l = make_limits(alpha, beta);
    const double a = 1.0 + delta;
    return -l.width + a * reciprocal_integral(l, delta);
}

// The oracle integrates over the fibre height y = sin w (dw = dy / cos w cancels the cos w
// of the integrand): K = integral_beta^alpha dy / fibre_gap(y). The limits are then exactly
// alpha and beta (asin(alpha) - asin(beta) formed from two separately rounded asin calls
// would cost digits when beta is within 1e-9 of alpha), and the quadrature shares no algebra
// with the closed form.
double tension_integral_quadrature(double alpha, double beta, double delta) {
    if (!valid_arguments(alpha, beta, delta)) return std::nan("");
    return integrate([delta](double y) { return 1.0 / fibre_gap(y, delta); }, beta, alpha);
}

// Bending. With c = cos w, polynomial division gives
//     c (1 - c^2) / (a - c) = c^2 + a c + (a^2 - 1) - a (a^2 - 1) / (a - c),
// and a * integral dw/(a - c) = K + (w1 - w2) (eq. 1), so
//     B = integral cos^2 w dw + a (sin w1 - sin w2) + (a^2 - 1)(w1 - w2) - (a^2 - 1)(K + w1 - w2)
//       = (w1 - w2)/2 + (sin w1 cos w1 - sin w2 cos w2)/2 + a (alpha - beta) - (a^2 - 1) K.
// For a bond narrow against the gap the terms cancel down to B ~ alpha^3 / (3 delta): the
// relative error grows like 1e-16 (a^2 - 1) K / B, measured 1.5e-13 at alpha = 0.01,
// delta = 0.01 and 2.4e-11 at alpha = 0.01, delta = 1 (below 2e-11 on the test grid).
double bending_integral(double alpha, double beta, double delta) {
    if (!valid_arguments(alpha, beta, delta)) return std::nan("");
    if (alpha == beta) return 0.0;
    const Limits l = make_limits(alpha, beta);
    const double a = 1.0 + delta;
    // sin w1 cos w1 - sin w2 cos w2 = (alpha - beta) cos1 + beta (cos1 - cos2), with
    // cos1 - cos2 = (beta^2 - alpha^2) / (cos1 + cos2): no cancellation for close limits.
    const double cos_sum = l.cos1 + l.cos2;
    const double cos_difference = cos_sum > 0.0 ? -(alpha - beta) * (alpha + beta) / cos_sum : 0.0;
    const double sin_cos_difference = (alpha - beta) * l.cos1 + beta * cos_difference;
    const double K = -l.width + a * reciprocal_integral(l, delta);
    return 0.5 * l.width + 0.5 * sin_cos_difference + a * (alpha - beta) -
           delta * (2.0 + delta) * K;
}

double bending_integral_quadrature(double alpha, double beta, double delta) {
    if (!valid_arguments(alpha, beta, delta)) return std::nan("");
    return integrate([delta](double y) { return y * y / fibre_gap(y, delta); }, beta, alpha);
}

Stiffness intact_stiffness(const TrentCement& m, double R, double alpha, double delta) {
    const double K = tension_integral(alpha, 0.0, delta);
    const double shear_modulus = m.E / (2.0 * (1.0 + m.nu));  // [choice] fibres in simple shear
    Stiffness s;
    s.kn = m.E * K;
    s.ks = shear_modulus * K;
    s.kr = m.E * R * R * bending_integral(alpha, 0.0, delta);
    return s;
}

DamageFactors exact_damage_factors(double alpha, double beta, double delta) {
    // eq. 1 evaluated with the crack, over the intact value
    DamageFactors f;
    const double tension = tension_integral(alpha, beta, delta) / tension_integral(alpha, 0.0, delta);
    const double bending = bending_integral(alpha, beta, delta) / bending_integral(alpha, 0.0, delta);
    f.normal = std::clamp(tension, 0.0, 1.0);
    f.shear = f.normal;  // shear uses the same fibre integral (G K)
    f.bending = std::clamp(bending, 0.0, 1.0);
    return f;
}

}  // namespace dembond::trent
