// Macro properties of a drained triaxial test from its stress–strain history:
// the numbers a geotechnical engineer reads off the curves (paper Table 1:
// friction angle, Young's modulus, Poisson's ratio) plus the dilation angle.
//
// Conventions of soil mechanics: compressive stresses and strains are
// positive; σ1 is the axial (major) stress, σ3 the lateral (confining) one;
// q = σ1 − σ3 is the deviator stress; ε_v = ε_a + 2 ε_r is the volumetric
// strain, negative when the sample dilates.
//
// The functions are pure: they know nothing of the DEM, so they are tested on
// synthetic curves whose properties are known exactly.
#pragma once

#include <vector>

namespace fdcosim::dem {

/// One drained triaxial compression, sampled along the test.
struct TriaxialCurves {
  std::vector<double> axial_strain;       // ε_a, from the start of shearing
  std::vector<double> volumetric_strain;  // ε_v, from the start of shearing
  std::vector<double> axial_stress;       // σ1, Pa
  std::vector<double> lateral_stress;     // σ3, Pa
};

/// How the properties are read off the curves.
struct PropertyExtractionSettings {
  /// The initial modulus and Poisson's ratio are the initial tangents of
  /// q(ε_a) and ε_v(ε_a), taken from a least-squares polynomial fit over the
  /// start of the curve, up to where q first reaches this fraction of its
  /// peak. The higher terms absorb the curvature, so the tangent at ε_a = 0
  /// is not biased towards a secant: on a hyperbola (Kondner) the cubic fit
  /// up to 0.3 q_peak is within 0.7 % of the initial tangent, a straight
  /// line within 28 %.
  double initial_fit_fraction_of_peak = 0.3;
  int initial_fit_degree = 3;
  /// The residual friction angle is the mean mobilised angle over this last
  /// fraction of the axial strain range of the test.
  double residual_window_fraction = 0.2;
  /// The dilation angle is the slope dε_v/dε_a fitted over this axial-strain
  /// half-width around the peak of the stress ratio.
  double dilation_half_window = 0.01;
};

/// What the test gives, in the units of paper Table 1.
struct MacroProperties {
  double peak_friction_angle_deg = 0.0;      // φ_peak from max σ1/σ3
  double residual_friction_angle_deg = 0.0;  // φ over the end of the test
  double youngs_modulus = 0.0;               // E_i, Pa: initial dq/dε_a
  double poisson_ratio = 0.0;                // ν from the initial dε_v/dε_a
  double dilation_angle_deg = 0.0;           // ψ at the peak
  double axial_strain_at_peak = 0.0;         // where φ_peak was reached
  double peak_deviator_stress = 0.0;         // q at the peak, Pa
};

/// Mobilised friction angle of a cohesionless soil (Mohr–Coulomb):
/// sin φ = (σ1 − σ3) / (σ1 + σ3). Degrees.
double mobilised_friction_angle_deg(double sigma1, double sigma3);

/// Dilation angle from the rate of volumetric strain in triaxial compression:
/// sin ψ = −(dε_v/dε_a) / (2 − dε_v/dε_a). Degrees; positive when dilating.
double dilation_angle_deg(double volumetric_strain_rate_ratio);

/// Poisson's ratio from the initial dε_v/dε_a of a drained test at constant
/// σ3 (elastic: ε_v = (1 − 2ν) ε_a): ν = (1 − dε_v/dε_a) / 2.
double poisson_ratio_from_volumetric_slope(double volumetric_strain_rate_ratio);

/// Reads every property off the curves. Throws std::invalid_argument if the
/// curves are too short, of different lengths, or never load the sample.
MacroProperties extract_macro_properties(const TriaxialCurves& curves,
                                         const PropertyExtractionSettings& settings = {});

}  // namespace fdcosim::dem
