// Properties of a laboratory test read off its curves (docs/lab.md): what properties.json
// holds. Stresses and strains are compression positive, as rock mechanics reports them.
#pragma once

#include <optional>
#include <vector>

namespace dembond::lab {

/// One row per output step of the loading stage.
struct SpecimenCurve {
    std::vector<double> axial_strain, lateral_strain, axial_stress, lateral_stress, deviator;
};

struct CompressionProperties {
    double peak_deviator = 0.0;          ///< Pa
    double axial_strain_at_peak = 0.0;
    double residual_deviator = 0.0;      ///< Pa: mean over the last tenth of the axial strain reached
    double E50 = 0.0;                    ///< Pa: secant modulus from the start of loading to half the peak
    double nu = 0.0;                     ///< -d(lateral strain)/d(axial strain) over the same range
    double dilatancy_angle_deg = 0.0;    ///< asin(-d ev / d gamma) about the peak (ev, gamma of the axial and lateral strains)
    double mean_lateral_stress = 0.0;    ///< Pa, while loading
    double lateral_stress_error = 0.0;   ///< largest |lateral - target| / target while loading (target > 0)
};

/// Throws std::invalid_argument for a curve with fewer than three rows or no positive peak.
CompressionProperties compression_properties(const SpecimenCurve& curve, double lateral_target);

/// Brazilian test: tensile strength 2 P / (pi D) per unit thickness from the peak platen force.
struct BrazilianProperties {
    double peak_force = 0.0;             ///< N/m
    double displacement_at_peak = 0.0;   ///< m
    double diameter = 0.0;               ///< m
    double tensile_strength = 0.0;       ///< Pa
};
BrazilianProperties brazilian_properties(const std::vector<double>& platen_force,
                                         const std::vector<double>& platen_displacement, double diameter);

/// Mohr-Coulomb envelope through peak states (sigma_3, sigma_1): least squares of
/// sigma_1 = a + b sigma_3, b = (1 + sin phi) / (1 - sin phi), a = 2 c cos phi / (1 - sin phi).
struct MohrCoulomb {
    double cohesion = 0.0;               ///< Pa
    double friction_angle_deg = 0.0;
    double residual = 0.0;               ///< Pa: root mean square of sigma_1 about the fitted line
};
/// Needs at least two distinct confining stresses; throws std::invalid_argument otherwise, or
/// when the fitted slope is below 1 (peaks falling with confinement: no friction angle).
MohrCoulomb fit_mohr_coulomb(const std::vector<double>& sigma3, const std::vector<double>& sigma1);

}  // namespace dembond::lab
