// The macro properties read off a triaxial test (friction angles, initial
// modulus, Poisson's ratio, dilation angle) recover the values built into
// synthetic curves whose properties are known in closed form.
#include "fdcosim/dem/scenes/triaxial_properties.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fdcosim::dem {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double confining = 25e3;  // Pa, the paper's triaxial confinement (§3.2)

/// A drained test with a Kondner hyperbola q = E ε / (1 + E ε / q_u) up to the
/// peak at ε_p, then exponential softening to a residual deviator; the
/// volumetric strain is a parabola with slope 1 − 2ν at the start and slope
/// s_p at the peak. Sampled every 1e-4 of axial strain to 15 %.
struct SyntheticTest {
  double modulus = 40e6;            // Table 1
  double poisson = 0.3;             // Table 1
  double peak_strain = 0.03;
  double peak_friction_deg = 45.0;  // Table 1
  double residual_friction_deg = 36.0;
  double peak_volumetric_slope = -0.5;
  double softening_length = 0.01;

  double deviator_at_ratio(double friction_deg) const {
    const double s = std::sin(friction_deg * pi / 180.0);
    return confining * ((1 + s) / (1 - s) - 1.0);
  }

  TriaxialCurves curves() const {
    const double q_peak = deviator_at_ratio(peak_friction_deg);
    const double q_residual = deviator_at_ratio(residual_friction_deg);
    // q_u such that the hyperbola passes through the peak.
    const double q_u = 1.0 / (1.0 / q_peak - 1.0 / (modulus * peak_strain));
    const double b = (peak_volumetric_slope - (1 - 2 * poisson)) / (2 * peak_strain);
    TriaxialCurves c;
    for (int i = 0; i <= 1500; ++i) {
      const double e = 1e-4 * i;
      const double q = e <= peak_strain
                           ? modulus * e / (1 + modulus * e / q_u)
                           : q_residual + (q_peak - q_residual) * std::exp(-(e - peak_strain) / softening_length);
      c.axial_strain.push_back(e);
      c.volumetric_strain.push_back((1 - 2 * poisson) * e + b * e * e);
      c.axial_stress.push_back(confining + q);
      c.lateral_stress.push_back(confining);
    }
    return c;
  }
};

TEST(TriaxialProperties, MohrCoulombAngleOfAKnownStressRatio) {
  // σ1/σ3 = (1 + sin φ)/(1 − sin φ): for φ = 30°, σ1 = 3 σ3 exactly.
  EXPECT_NEAR(mobilised_friction_angle_deg(75e3, 25e3), 30.0, 1e-12);
  EXPECT_NEAR(mobilised_friction_angle_deg(25e3, 25e3), 0.0, 1e-12);
}

TEST(TriaxialProperties, DilationAngleOfAKnownRate) {
  // dε_v/dε_a = −0.5: sin ψ = 0.5 / 2.5 = 0.2; no volume change: ψ = 0;
  // isochoric triaxial compression has dε_v/dε_a = 0.
  EXPECT_NEAR(dilation_angle_deg(-0.5), std::asin(0.2) * 180 / pi, 1e-12);
  EXPECT_NEAR(dilation_angle_deg(0.0), 0.0, 1e-12);
  // Elastic: ε_v = (1 − 2ν) ε_a, ν = 0.3 gives a slope 0.4.
  EXPECT_NEAR(poisson_ratio_from_volumetric_slope(0.4), 0.3, 1e-12);
}

TEST(TriaxialProperties, RecoversThePropertiesBuiltIntoASyntheticTest) {
  const SyntheticTest test;
  const MacroProperties m = extract_macro_properties(test.curves());
  // The peak is a sample of the curve: exact up to rounding.
  EXPECT_NEAR(m.peak_friction_angle_deg, 45.0, 1e-9);
  EXPECT_NEAR(m.axial_strain_at_peak, 0.03, 1e-12);
  // Residual: the softening has decayed to e^-9 of its drop over the last
  // 20 % of the test (ε_a ≥ 12 %), i.e. within 1e-3° of the residual angle.
  EXPECT_NEAR(m.residual_friction_angle_deg, 36.0, 1e-2);
  // Initial tangent of a hyperbola from a cubic fit up to 0.3 q_peak: the
  // truncated higher terms bias it by 0.7 % (the curve is about as curved as
  // a sand's); 1 % allows for that.
  EXPECT_NEAR(m.youngs_modulus / 40e6, 1.0, 0.01);
  // ε_v is a parabola: the cubic fit reproduces it, ν is exact to rounding.
  EXPECT_NEAR(m.poisson_ratio, 0.3, 1e-6);
  // A straight line fitted to a parabola over a window centred on the peak
  // has exactly the slope at the centre.
  EXPECT_NEAR(m.dilation_angle_deg, std::asin(0.2) * 180 / pi, 1e-6);
}

TEST(TriaxialProperties, IsIndependentOfTheSamplingOnALinearElasticStart) {
  // A linear elastic start (q = E ε_a exactly) gives E whatever the window.
  SyntheticTest test;
  TriaxialCurves c = test.curves();
  for (std::size_t i = 0; i < c.axial_strain.size(); ++i)
    if (c.axial_strain[i] <= 0.02) c.axial_stress[i] = confining + 3e6 * c.axial_strain[i];
  PropertyExtractionSettings settings;
  settings.initial_fit_degree = 1;
  EXPECT_NEAR(extract_macro_properties(c, settings).youngs_modulus, 3e6, 1e-3);
}

TEST(TriaxialProperties, RefusesCurvesThatCannotBeRead) {
  TriaxialCurves c = SyntheticTest{}.curves();
  c.lateral_stress.pop_back();
  EXPECT_THROW(extract_macro_properties(c), std::invalid_argument);
  TriaxialCurves flat;
  for (int i = 0; i < 20; ++i) {
    flat.axial_strain.push_back(1e-3 * i);
    flat.volumetric_strain.push_back(0.0);
    flat.axial_stress.push_back(confining);
    flat.lateral_stress.push_back(confining);
  }
  EXPECT_THROW(extract_macro_properties(flat), std::invalid_argument);
}

}  // namespace
}  // namespace fdcosim::dem
