// The search that calibrates DEM micro-parameters against the macro properties
// of a triaxial test (paper §3.2: Table 2's micro-parameters were chosen so
// that the simulated triaxial test gives Table 1's sand).
//
// Each triaxial run is expensive (minutes), so the search spends as few as it
// can: a Broyden quasi-Newton iteration on a square system (as many targets as
// parameters) in variables where the map is nearly linear and nearly diagonal:
//   - particle modulus, rolling coefficient: their logarithm (for the linear
//     contact law of eq. 2–4 the sample's modulus is E_particle times a
//     function of σ3/E_particle, so log E_macro is close to linear in
//     log E_particle; at 25 kPa the measured slope is about 0.5 between 150
//     MPa and 1 GPa, not the 1 of a fixed fabric, which the secant learns);
//   - micro friction angle: itself, in degrees, kept inside (0°, 90°).
// The first Jacobian is the diagonal of prior sensitivities (below); every run
// then updates it with the secant it measured (Broyden's "good" update), so
// from the second step on it is a secant method per parameter that also
// learns the weak cross-couplings (micro friction also stiffens a little).
//
// The map from parameters to properties is a callback, so the search is tested
// on analytic maps and used on the DEM scene by `fdcosim-calibrate`.
#pragma once

#include "fdcosim/dem/scenes/triaxial_properties.hpp"

#include <functional>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// A micro-parameter the search may change.
enum class MicroParameter { particle_modulus, friction_angle, rolling_coefficient, stiffness_ratio };
/// A macro property it can aim at.
enum class MacroTarget { friction_angle, youngs_modulus, poisson_ratio, dilation_angle, residual_friction_angle };

MicroParameter micro_parameter_from_name(const std::string& name);  // std::invalid_argument if unknown
MacroTarget macro_target_from_name(const std::string& name);
std::string name_of(MicroParameter parameter);
std::string name_of(MacroTarget target);
/// The value of a property in a result.
double value_of(MacroTarget target, const MacroProperties& properties);

struct CalibrationTargetValue {
  MacroTarget target;
  double value;
  /// Accepted distance: relative for the modulus, absolute otherwise
  /// (degrees for the angles).
  double tolerance;
};

/// The default tolerance of a target: 3 % on the modulus (about the scatter
/// of moduli read off a few-thousand-particle sample), 0.5° on angles (half
/// the 1° the sample size and loading rate are allowed to move φ), 0.02 on ν.
double default_tolerance(MacroTarget target);

struct CalibrationSettings {
  std::vector<MicroParameter> parameters;
  std::vector<double> initial_values;  // in case units: Pa, degrees, –
  std::vector<CalibrationTargetValue> targets;
  int max_runs = 8;
};

struct CalibrationRun {
  std::vector<double> parameter_values;
  MacroProperties properties;
  bool within_tolerance = false;
};

struct CalibrationResult {
  std::vector<CalibrationRun> runs;
  bool converged = false;
  std::size_t best_run = 0;  // the run closest to the targets (weighted)
};

/// Runs the search; `run_test(values)` performs one triaxial test with the
/// parameters in the order of `settings.parameters`. `on_run` (optional) is
/// called after each run, e.g. to print the table as it grows. Throws
/// std::invalid_argument if parameters and targets do not make a square
/// system or a parameter appears twice.
CalibrationResult calibrate(const CalibrationSettings& settings,
                            const std::function<MacroProperties(const std::vector<double>&)>& run_test,
                            const std::function<void(const CalibrationRun&)>& on_run = {});

}  // namespace fdcosim::dem
