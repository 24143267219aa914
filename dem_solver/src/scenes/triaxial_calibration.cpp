#include "fdcosim/dem/scenes/triaxial_calibration.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdcosim::dem {
namespace {

/// Search variable of a parameter (see the header): log for the scale-like
/// ones, the angle itself for the micro friction.
bool searched_in_log(MicroParameter p) { return p != MicroParameter::friction_angle; }

double to_search(MicroParameter p, double value) { return searched_in_log(p) ? std::log(value) : value; }
double from_search(MicroParameter p, double u) { return searched_in_log(p) ? std::exp(u) : u; }

/// Bounds of the search variable: physically meaningful ranges.
std::pair<double, double> search_bounds(MicroParameter p) {
  switch (p) {
    case MicroParameter::particle_modulus: return {std::log(1e5), std::log(1e12)};
    case MicroParameter::friction_angle: return {1.0, 85.0};  // degrees
    case MicroParameter::rolling_coefficient: return {std::log(1e-4), std::log(10.0)};
    case MicroParameter::stiffness_ratio: return {std::log(0.05), std::log(2.0)};
  }
  return {-1e300, 1e300};
}

/// Largest change of a search variable in one step: a factor 3 on scale-like
/// parameters, 12° on the micro friction; the prior slopes are rough and a
/// wild first step would waste a run.
double max_step(MicroParameter p) { return searched_in_log(p) ? std::log(3.0) : 12.0; }

/// Prior sensitivity d(target)/d(search variable) in target units, from the
/// usual behaviour of sphere packings with the linear law of eq. 2–8:
/// modulus ∝ particle modulus (dimensional analysis); peak angle rising about
/// 0.4° per degree of micro friction near μ = 30–45°, and about 2° per e-fold
/// of the rolling coefficient; α stiffening shear and lowering ν. Only its
/// magnitude and sign matter: Broyden's update replaces it after one run.
double prior_sensitivity(MacroTarget t, MicroParameter p) {
  using P = MicroParameter;
  using T = MacroTarget;
  switch (t) {
    case T::youngs_modulus:  // in log E
      if (p == P::particle_modulus) return 1.0;
      if (p == P::stiffness_ratio) return 0.3;
      return 0.0;
    case T::friction_angle:
      if (p == P::friction_angle) return 0.4;
      if (p == P::rolling_coefficient) return 2.0;
      return 0.0;
    case T::residual_friction_angle:
      if (p == P::friction_angle) return 0.3;
      if (p == P::rolling_coefficient) return 2.5;
      return 0.0;
    case T::dilation_angle:
      if (p == P::friction_angle) return 0.3;
      if (p == P::rolling_coefficient) return 1.5;
      return 0.0;
    case T::poisson_ratio:
      if (p == P::stiffness_ratio) return -0.1;
      return 0.0;
  }
  return 0.0;
}

/// A target's miss, in units of its tolerance (|r| <= 1 is a hit). The
/// modulus is compared in log so that it matches the log search variable.
double scaled_miss(const CalibrationTargetValue& target, double achieved) {
  if (target.target == MacroTarget::youngs_modulus)
    return std::log(std::max(achieved, 1e-300) / target.value) / std::log1p(target.tolerance);
  return (achieved - target.value) / target.tolerance;
}

double scaled_prior(const CalibrationTargetValue& target, MicroParameter p) {
  const double unit = target.target == MacroTarget::youngs_modulus ? std::log1p(target.tolerance)
                                                                   : target.tolerance;
  return prior_sensitivity(target.target, p) / unit;
}

}  // namespace

MicroParameter micro_parameter_from_name(const std::string& name) {
  for (auto p : {MicroParameter::particle_modulus, MicroParameter::friction_angle,
                 MicroParameter::rolling_coefficient, MicroParameter::stiffness_ratio})
    if (name == name_of(p)) return p;
  throw std::invalid_argument("unknown micro-parameter '" + name +
                              "' (expected particle_modulus, friction_angle, rolling_coefficient or "
                              "stiffness_ratio)");
}

MacroTarget macro_target_from_name(const std::string& name) {
  for (auto t : {MacroTarget::friction_angle, MacroTarget::youngs_modulus, MacroTarget::poisson_ratio,
                 MacroTarget::dilation_angle, MacroTarget::residual_friction_angle})
    if (name == name_of(t)) return t;
  throw std::invalid_argument("unknown target '" + name +
                              "' (expected friction_angle, youngs_modulus, poisson_ratio, "
                              "dilation_angle or residual_friction_angle)");
}

std::string name_of(MicroParameter p) {
  switch (p) {
    case MicroParameter::particle_modulus: return "particle_modulus";
    case MicroParameter::friction_angle: return "friction_angle";
    case MicroParameter::rolling_coefficient: return "rolling_coefficient";
    case MicroParameter::stiffness_ratio: return "stiffness_ratio";
  }
  return "?";
}

std::string name_of(MacroTarget t) {
  switch (t) {
    case MacroTarget::friction_angle: return "friction_angle";
    case MacroTarget::youngs_modulus: return "youngs_modulus";
    case MacroTarget::poisson_ratio: return "poisson_ratio";
    case MacroTarget::dilation_angle: return "dilation_angle";
    case MacroTarget::residual_friction_angle: return "residual_friction_angle";
  }
  return "?";
}

double value_of(MacroTarget t, const MacroProperties& m) {
  switch (t) {
    case MacroTarget::friction_angle: return m.peak_friction_angle_deg;
    case MacroTarget::youngs_modulus: return m.youngs_modulus;
    case MacroTarget::poisson_ratio: return m.poisson_ratio;
    case MacroTarget::dilation_angle: return m.dilation_angle_deg;
    case MacroTarget::residual_friction_angle: return m.residual_friction_angle_deg;
  }
  return 0.0;
}

double default_tolerance(MacroTarget t) {
  switch (t) {
    case MacroTarget::youngs_modulus: return 0.03;
    case MacroTarget::poisson_ratio: return 0.02;
    default: return 0.5;
  }
}

CalibrationResult calibrate(const CalibrationSettings& settings,
                            const std::function<MacroProperties(const std::vector<double>&)>& run_test,
                            const std::function<void(const CalibrationRun&)>& on_run) {
  const std::size_t n = settings.parameters.size();
  if (n == 0) throw std::invalid_argument("calibration: no parameters to search");
  if (settings.targets.size() != n)
    throw std::invalid_argument("calibration: " + std::to_string(n) + " parameters but " +
                                std::to_string(settings.targets.size()) +
                                " targets; the search needs one target per parameter");
  if (settings.initial_values.size() != n)
    throw std::invalid_argument("calibration: one initial value per parameter is needed");
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (settings.parameters[i] == settings.parameters[j])
        throw std::invalid_argument("calibration: parameter " + name_of(settings.parameters[i]) +
                                    " given twice");
      if (settings.targets[i].target == settings.targets[j].target)
        throw std::invalid_argument("calibration: target " + name_of(settings.targets[i].target) +
                                    " given twice");
    }

  Eigen::MatrixXd jacobian(n, n);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t k = 0; k < n; ++k)
      jacobian(j, k) = scaled_prior(settings.targets[j], settings.parameters[k]);
  if (std::abs(jacobian.determinant()) < 1e-12 * std::pow(jacobian.cwiseAbs().maxCoeff() + 1e-300, n))
    throw std::invalid_argument(
        "calibration: these parameters do not control these targets (e.g. the particle modulus "
        "does not set the friction angle); pair particle_modulus with youngs_modulus, "
        "friction_angle with friction_angle, rolling_coefficient with residual_friction_angle or "
        "dilation_angle");

  Eigen::VectorXd u(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto [lower, upper] = search_bounds(settings.parameters[k]);
    u(k) = std::clamp(to_search(settings.parameters[k], settings.initial_values[k]), lower, upper);
  }

  CalibrationResult result;
  double best_miss = 1e300;
  Eigen::VectorXd previous_u, previous_miss;
  for (int run = 0; run < settings.max_runs; ++run) {
    CalibrationRun record;
    for (std::size_t k = 0; k < n; ++k) record.parameter_values.push_back(from_search(settings.parameters[k], u(k)));
    record.properties = run_test(record.parameter_values);
    Eigen::VectorXd miss(n);
    for (std::size_t j = 0; j < n; ++j)
      miss(j) = scaled_miss(settings.targets[j], value_of(settings.targets[j].target, record.properties));
    record.within_tolerance = miss.cwiseAbs().maxCoeff() <= 1.0;
    if (miss.cwiseAbs().maxCoeff() < best_miss) {
      best_miss = miss.cwiseAbs().maxCoeff();
      result.best_run = result.runs.size();
    }
    result.runs.push_back(record);
    if (on_run) on_run(record);
    if (record.within_tolerance) {
      result.converged = true;
      break;
    }

    // Broyden's good update with the secant just measured.
    if (previous_u.size() == static_cast<Eigen::Index>(n)) {
      const Eigen::VectorXd du = u - previous_u;
      const Eigen::VectorXd dr = miss - previous_miss;
      if (du.squaredNorm() > 0.0) jacobian += (dr - jacobian * du) * du.transpose() / du.squaredNorm();
    }
    Eigen::VectorXd step = -jacobian.colPivHouseholderQr().solve(miss);
    Eigen::VectorXd next = u;
    for (std::size_t k = 0; k < n; ++k) {
      const double limit = max_step(settings.parameters[k]);
      const auto [lower, upper] = search_bounds(settings.parameters[k]);
      next(k) = std::clamp(u(k) + std::clamp(step(k), -limit, limit), lower, upper);
    }
    if ((next - u).norm() < 1e-12) break;  // pinned at a bound: the target is out of reach
    previous_u = u;
    previous_miss = miss;
    u = next;
  }
  return result;
}

}  // namespace fdcosim::dem
