// The calibration search lands on the micro-parameters that give the target
// macro properties, in few runs, on analytic maps shaped like a sphere
// packing's response (modulus ∝ particle modulus, friction angle saturating
// with micro friction), whose exact solution is known.
#include "fdcosim/dem/scenes/triaxial_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fdcosim::dem {
namespace {

/// A stand-in for the triaxial test: a weakly coupled, nonlinear, monotone
/// map. The modulus grows as E_p^0.95 and a little with micro friction; the
/// peak angle rises from 20° and saturates, plus a log term in β_r.
MacroProperties analytic_packing(double particle_modulus, double micro_friction_deg,
                                 double rolling = 0.15) {
  MacroProperties m;
  m.youngs_modulus = 0.45 * std::pow(particle_modulus, 0.95) * std::pow(150e6, 0.05) *
                     (1.0 + 0.1 * micro_friction_deg / 45.0);
  m.peak_friction_angle_deg = 20.0 + 30.0 * (1.0 - std::exp(-micro_friction_deg / 25.0)) +
                              3.0 * std::log(rolling / 0.15);
  m.residual_friction_angle_deg = 18.0 + 12.0 * (1.0 - std::exp(-micro_friction_deg / 25.0)) +
                                  4.0 * std::log(rolling / 0.15);
  return m;
}

TEST(TriaxialCalibration, LandsOnTableOneFromTableTwoInFewRuns) {
  CalibrationSettings settings;
  settings.parameters = {MicroParameter::particle_modulus, MicroParameter::friction_angle};
  settings.initial_values = {150e6, 45.0};  // paper Table 2
  settings.targets = {{MacroTarget::youngs_modulus, 40e6, 0.03},
                      {MacroTarget::friction_angle, 45.0, 0.5}};  // paper Table 1
  int n_calls = 0;
  const CalibrationResult result = calibrate(settings, [&](const std::vector<double>& v) {
    ++n_calls;
    return analytic_packing(v[0], v[1]);
  });
  ASSERT_TRUE(result.converged);
  EXPECT_EQ(static_cast<int>(result.runs.size()), n_calls);
  // A secant method on a smooth, nearly diagonal map converges
  // superlinearly: from a 4-fold modulus miss and 3° off, 6 runs suffice
  // (it takes 4-5; the exact count depends on the priors).
  EXPECT_LE(n_calls, 6);
  const CalibrationRun& last = result.runs.back();
  EXPECT_TRUE(last.within_tolerance);
  EXPECT_NEAR(last.properties.youngs_modulus / 40e6, 1.0, 0.03);
  EXPECT_NEAR(last.properties.peak_friction_angle_deg, 45.0, 0.5);
  // The exact micro friction of this map for 45°: 20 + 30(1 − e^{−μ/25}) = 45.
  EXPECT_NEAR(last.parameter_values[1], -25.0 * std::log(1.0 - 25.0 / 30.0), 2.0);
}

TEST(TriaxialCalibration, SearchesThreeParametersAgainstThreeTargets) {
  CalibrationSettings settings;
  settings.parameters = {MicroParameter::particle_modulus, MicroParameter::friction_angle,
                         MicroParameter::rolling_coefficient};
  settings.initial_values = {150e6, 45.0, 0.15};
  settings.targets = {{MacroTarget::youngs_modulus, 40e6, 0.03},
                      {MacroTarget::friction_angle, 46.0, 0.5},
                      {MacroTarget::residual_friction_angle, 31.0, 0.5}};
  const CalibrationResult result = calibrate(
      settings, [](const std::vector<double>& v) { return analytic_packing(v[0], v[1], v[2]); });
  // Coupled through β_r in both angles: Broyden learns the coupling; the
  // budget of 8 runs is the default.
  ASSERT_TRUE(result.converged);
  EXPECT_LE(result.runs.size(), 8u);
}

TEST(TriaxialCalibration, StopsAtABoundWhenTheTargetIsOutOfReach) {
  // This map saturates at 50°: a 60° target cannot be met; the search must
  // stop at the micro-friction bound instead of spending its runs.
  CalibrationSettings settings;
  settings.parameters = {MicroParameter::friction_angle};
  settings.initial_values = {45.0};
  settings.targets = {{MacroTarget::friction_angle, 60.0, 0.5}};
  const CalibrationResult result =
      calibrate(settings, [](const std::vector<double>& v) { return analytic_packing(150e6, v[0]); });
  EXPECT_FALSE(result.converged);
  EXPECT_NEAR(result.runs.back().parameter_values[0], 85.0, 1e-9);
  EXPECT_LT(result.runs.size(), 8u);
}

TEST(TriaxialCalibration, RefusesSystemsItCannotSolve) {
  auto run = [](const std::vector<double>& v) { return analytic_packing(v[0], 45.0); };
  CalibrationSettings not_square;
  not_square.parameters = {MicroParameter::particle_modulus};
  not_square.initial_values = {150e6};
  not_square.targets = {{MacroTarget::youngs_modulus, 40e6, 0.03}, {MacroTarget::friction_angle, 45, 0.5}};
  EXPECT_THROW(calibrate(not_square, run), std::invalid_argument);
  CalibrationSettings unrelated;  // the particle modulus does not set φ
  unrelated.parameters = {MicroParameter::particle_modulus};
  unrelated.initial_values = {150e6};
  unrelated.targets = {{MacroTarget::friction_angle, 45, 0.5}};
  EXPECT_THROW(calibrate(unrelated, run), std::invalid_argument);
  EXPECT_THROW(micro_parameter_from_name("modulus"), std::invalid_argument);
  EXPECT_EQ(macro_target_from_name("youngs_modulus"), MacroTarget::youngs_modulus);
}

}  // namespace
}  // namespace fdcosim::dem
