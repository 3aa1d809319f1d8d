// Reading laboratory properties off the curves (include/dembond/lab.hpp, docs/lab.md).
#include "dembond/lab.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dembond::lab {

namespace {

/// Linear interpolation of ys at the first x where the rising ys reach `level`, scanning
/// from the start up to `end`; returns the fractional row position.
double first_crossing(const std::vector<double>& ys, double level, std::size_t end) {
    for (std::size_t k = 1; k <= end; ++k)
        if (ys[k] >= level) {
            const double dy = ys[k] - ys[k - 1];
            const double f = dy > 0.0 ? (level - ys[k - 1]) / dy : 1.0;
            return static_cast<double>(k - 1) + std::clamp(f, 0.0, 1.0);
        }
    return static_cast<double>(end);
}

double at(const std::vector<double>& v, double row) {
    const auto k = static_cast<std::size_t>(std::floor(row));
    if (k + 1 >= v.size()) return v.back();
    const double f = row - static_cast<double>(k);
    return v[k] + f * (v[k + 1] - v[k]);
}

/// Least-squares slope of y on x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
    const double n = static_cast<double>(x.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        sx += x[k];
        sy += y[k];
        sxx += x[k] * x[k];
        sxy += x[k] * y[k];
    }
    const double den = n * sxx - sx * sx;
    return den > 0.0 ? (n * sxy - sx * sy) / den : 0.0;
}

}  // namespace

CompressionProperties compression_properties(const SpecimenCurve& c, const ReadingRules& rules) {
    const std::size_t n = c.deviator.size();
    if (n < 3) throw std::invalid_argument("fewer than three rows of the loading stage: write series rows more often");
    const std::vector<double>& machine = c.machine_strain.empty() ? c.axial_strain : c.machine_strain;
    CompressionProperties p;
    const auto peak = static_cast<std::size_t>(std::max_element(c.deviator.begin(), c.deviator.end()) - c.deviator.begin());
    p.peak_deviator = c.deviator[peak];
    p.axial_strain_at_peak = c.axial_strain[peak];
    if (!(p.peak_deviator > c.deviator[0])) throw std::invalid_argument("the deviator never rose above its start");
    // E50 and nu: secants from the start of loading to the point at half the peak
    const double half = first_crossing(c.deviator, c.deviator[0] + 0.5 * (p.peak_deviator - c.deviator[0]), peak);
    const double rise = at(c.deviator, half) - c.deviator[0];
    const double de = at(c.axial_strain, half) - c.axial_strain[0];
    if (de > 0.0) {
        p.E50 = rise / de;
        p.nu = -(at(c.lateral_strain, half) - c.lateral_strain[0]) / de;
    }
    const double dm = at(machine, half) - machine[0];
    if (dm > 0.0) p.E50_machine = rise / dm;
    // residual: at a stated strain after the peak, not where a stop rule ended the test
    double sum = 0.0;
    int count = 0;
    for (std::size_t k = 0; k < n; ++k)
        if (machine[k] >= 0.9 * rules.residual_strain && machine[k] <= rules.residual_strain) {
            sum += c.deviator[k];
            ++count;
        }
    const double reached = *std::max_element(machine.begin(), machine.end());
    p.residual_deviator = count && reached >= rules.residual_strain ? sum / count : NAN;
    // dilatancy: the slope of the volumetric strain against the shear strain about the peak
    // (rows whose axial strain is within a quarter of the strain at peak of it)
    std::vector<double> gamma, ev;
    for (std::size_t k = 0; k < n; ++k)
        if (std::abs(c.axial_strain[k] - p.axial_strain_at_peak) <= 0.25 * std::abs(p.axial_strain_at_peak - c.axial_strain[0])) {
            gamma.push_back(c.axial_strain[k] - c.lateral_strain[k]);
            ev.push_back(c.axial_strain[k] + c.lateral_strain[k]);
        }
    if (gamma.size() >= 2) p.dilatancy_angle_deg = std::asin(std::clamp(-slope(gamma, ev), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    // sigma_cd: the volumetric strain's reversal (its largest compaction up to the peak)
    std::size_t reversal = 0;
    for (std::size_t k = 1; k <= peak; ++k)
        if (c.axial_strain[k] + c.lateral_strain[k] > c.axial_strain[reversal] + c.lateral_strain[reversal]) reversal = k;
    p.crack_damage_stress = c.axial_stress[reversal];
    // sigma_ci: the first row where the bonds broken since loading reach the fraction of those
    // broken at the peak
    p.crack_initiation_stress = NAN;
    if (c.cracks.size() == n && c.cracks[peak] - c.cracks[0] >= 1.0) {
        const double level = std::max(1.0, rules.crack_initiation_fraction * (c.cracks[peak] - c.cracks[0]));
        for (std::size_t k = 0; k <= peak; ++k)
            if (c.cracks[k] - c.cracks[0] >= level) {
                p.crack_initiation_stress = c.axial_stress[k];
                break;
            }
    }
    double lateral = 0.0;
    const double scale = std::max(rules.lateral_target, 0.1 * p.peak_deviator);
    for (std::size_t k = 0; k < n; ++k) {
        lateral += c.lateral_stress[k];
        if (rules.lateral_servo)
            p.lateral_stress_error = std::max(p.lateral_stress_error, std::abs(c.lateral_stress[k] - rules.lateral_target) / scale);
    }
    p.mean_lateral_stress = lateral / static_cast<double>(n);
    return p;
}

double flattened_disk_factor(double flats) {
    if (!(flats > 0.0)) return 1.0;
    const double a = std::asin(std::min(flats, 1.0));
    return std::sin(2.0 * a) / a - 1.0;
}

BrazilianProperties brazilian_properties(const std::vector<double>& force, const std::vector<double>& displacement,
                                         double diameter, double flats) {
    if (force.empty()) throw std::invalid_argument("no rows of the loading stage");
    if (!(diameter > 0.0)) throw std::invalid_argument("the specimen has no diameter");
    BrazilianProperties p;
    const auto peak = static_cast<std::size_t>(std::max_element(force.begin(), force.end()) - force.begin());
    p.peak_force = force[peak];
    p.displacement_at_peak = displacement[peak];
    p.diameter = diameter;
    p.flat_correction = flattened_disk_factor(flats);
    p.tensile_strength = p.flat_correction * 2.0 * p.peak_force / (std::numbers::pi * diameter);
    return p;
}

SplitOrigin split_origin(const std::vector<double>& heights, double yc, double diameter) {
    SplitOrigin s;
    s.breaks = heights.size();
    if (heights.empty() || !(diameter > 0.0)) return s;
    std::vector<double> offsets;
    for (double y : heights) offsets.push_back(std::abs(y - yc) / diameter);
    std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
    s.median_offset = offsets[offsets.size() / 2];
    s.at_centre = s.median_offset < 0.25;
    return s;
}

MohrCoulomb fit_mohr_coulomb(const std::vector<double>& s3, const std::vector<double>& s1) {
    if (s3.size() != s1.size() || s3.size() < 2) throw std::invalid_argument("a Mohr-Coulomb fit needs two or more tests");
    if (*std::max_element(s3.begin(), s3.end()) == *std::min_element(s3.begin(), s3.end()))
        throw std::invalid_argument("a Mohr-Coulomb fit needs two or more distinct confining stresses");
    const double b = slope(s3, s1);
    double mean3 = 0, mean1 = 0;
    for (std::size_t k = 0; k < s3.size(); ++k) {
        mean3 += s3[k];
        mean1 += s1[k];
    }
    mean3 /= static_cast<double>(s3.size());
    mean1 /= static_cast<double>(s3.size());
    const double a = mean1 - b * mean3;
    if (!(b >= 1.0)) throw std::invalid_argument("the peaks do not rise with confinement faster than the confinement itself");
    MohrCoulomb m;
    const double sin_phi = (b - 1.0) / (b + 1.0);
    const double phi = std::asin(sin_phi);
    m.friction_angle_deg = phi * 180.0 / std::numbers::pi;
    m.cohesion = a * (1.0 - sin_phi) / (2.0 * std::cos(phi));
    double ss = 0.0;
    for (std::size_t k = 0; k < s3.size(); ++k) ss += (s1[k] - a - b * s3[k]) * (s1[k] - a - b * s3[k]);
    m.residual = std::sqrt(ss / static_cast<double>(s3.size()));
    return m;
}

HoekBrown fit_hoek_brown(const std::vector<double>& s3, const std::vector<double>& s1) {
    if (s3.size() != s1.size() || s3.size() < 2) throw std::invalid_argument("a Hoek-Brown fit needs two or more tests");
    if (*std::max_element(s3.begin(), s3.end()) == *std::min_element(s3.begin(), s3.end()))
        throw std::invalid_argument("a Hoek-Brown fit needs two or more distinct confining stresses");
    std::vector<double> y;
    for (std::size_t k = 0; k < s3.size(); ++k) y.push_back((s1[k] - s3[k]) * (s1[k] - s3[k]));
    const double b = slope(s3, y);
    double mean3 = 0.0, meany = 0.0;
    for (std::size_t k = 0; k < s3.size(); ++k) mean3 += s3[k], meany += y[k];
    mean3 /= static_cast<double>(s3.size());
    meany /= static_cast<double>(s3.size());
    const double a = meany - b * mean3;  // sigma_ci^2
    if (!(a > 0.0)) throw std::invalid_argument("the Hoek-Brown fit gives no positive sigma_ci^2");
    HoekBrown h;
    h.ucs = std::sqrt(a);
    h.mi = b / h.ucs;
    double ss = 0.0;
    for (std::size_t k = 0; k < s3.size(); ++k) {
        const double inside = h.mi * s3[k] / h.ucs + 1.0;
        const double fitted = s3[k] + h.ucs * std::sqrt(std::max(inside, 0.0));
        ss += (s1[k] - fitted) * (s1[k] - fitted);
    }
    h.residual = std::sqrt(ss / static_cast<double>(s3.size()));
    return h;
}

double envelope_ucs(const MohrCoulomb& m) {
    const double phi = m.friction_angle_deg * std::numbers::pi / 180.0;
    return 2.0 * m.cohesion * std::cos(phi) / (1.0 - std::sin(phi));
}

double student_t975(int dof) {
    static constexpr double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                       2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                       2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
    if (dof < 1) throw std::invalid_argument("a t interval needs one or more degrees of freedom");
    return dof <= 30 ? table[dof - 1] : 1.96;
}

PlaneStrain plane_strain_constants(double E2d, double nu2d) {
    const double nu = nu2d / (1.0 + nu2d);
    return {E2d * (1.0 + 2.0 * nu2d) / ((1.0 + nu2d) * (1.0 + nu2d)), nu};
}

}  // namespace dembond::lab
