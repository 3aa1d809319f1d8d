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

CompressionProperties compression_properties(const SpecimenCurve& c, double lateral_target) {
    const std::size_t n = c.deviator.size();
    if (n < 3) throw std::invalid_argument("fewer than three rows of the loading stage: write series rows more often");
    CompressionProperties p;
    const auto peak = static_cast<std::size_t>(std::max_element(c.deviator.begin(), c.deviator.end()) - c.deviator.begin());
    p.peak_deviator = c.deviator[peak];
    p.axial_strain_at_peak = c.axial_strain[peak];
    if (!(p.peak_deviator > c.deviator[0])) throw std::invalid_argument("the deviator never rose above its start");
    // E50 and nu: secants from the start of loading to the point at half the peak
    const double half = first_crossing(c.deviator, c.deviator[0] + 0.5 * (p.peak_deviator - c.deviator[0]), peak);
    const double de = at(c.axial_strain, half) - c.axial_strain[0];
    if (de > 0.0) {
        p.E50 = (at(c.deviator, half) - c.deviator[0]) / de;
        p.nu = -(at(c.lateral_strain, half) - c.lateral_strain[0]) / de;
    }
    // residual: the mean over the last tenth of the axial strain reached
    const double e_end = *std::max_element(c.axial_strain.begin(), c.axial_strain.end());
    const double e_from = e_end - 0.1 * (e_end - c.axial_strain[0]);
    double sum = 0.0;
    int count = 0;
    for (std::size_t k = 0; k < n; ++k)
        if (c.axial_strain[k] >= e_from) {
            sum += c.deviator[k];
            ++count;
        }
    p.residual_deviator = count ? sum / count : c.deviator.back();
    // dilatancy: the slope of the volumetric strain against the shear strain about the peak
    // (rows whose axial strain is within a quarter of the strain at peak of it)
    std::vector<double> gamma, ev;
    for (std::size_t k = 0; k < n; ++k)
        if (std::abs(c.axial_strain[k] - p.axial_strain_at_peak) <= 0.25 * std::abs(p.axial_strain_at_peak - c.axial_strain[0])) {
            gamma.push_back(c.axial_strain[k] - c.lateral_strain[k]);
            ev.push_back(c.axial_strain[k] + c.lateral_strain[k]);
        }
    if (gamma.size() >= 2) p.dilatancy_angle_deg = std::asin(std::clamp(-slope(gamma, ev), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    double lateral = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        lateral += c.lateral_stress[k];
        if (lateral_target > 0.0)
            p.lateral_stress_error = std::max(p.lateral_stress_error, std::abs(c.lateral_stress[k] - lateral_target) / lateral_target);
    }
    p.mean_lateral_stress = lateral / static_cast<double>(n);
    return p;
}

BrazilianProperties brazilian_properties(const std::vector<double>& force, const std::vector<double>& displacement,
                                         double diameter) {
    if (force.empty()) throw std::invalid_argument("no rows of the loading stage");
    if (!(diameter > 0.0)) throw std::invalid_argument("the specimen has no diameter");
    BrazilianProperties p;
    const auto peak = static_cast<std::size_t>(std::max_element(force.begin(), force.end()) - force.begin());
    p.peak_force = force[peak];
    p.displacement_at_peak = displacement[peak];
    p.diameter = diameter;
    p.tensile_strength = 2.0 * p.peak_force / (std::numbers::pi * diameter);
    return p;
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

}  // namespace dembond::lab
