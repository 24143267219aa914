#include "fdcosim/dem/scenes/triaxial_properties.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fdcosim::dem {
namespace {

constexpr double degrees_per_radian = 180.0 / 3.14159265358979323846;

/// Least-squares polynomial y = sum c_k x^k over samples [first, last), in a
/// scaled variable so that the normal matrix stays well conditioned at strains
/// of 1e-4. Returns the coefficients in the unscaled variable.
std::vector<double> fit_polynomial(const std::vector<double>& x, const std::vector<double>& y,
                                   std::size_t first, std::size_t last, int degree) {
  const std::size_t n = last - first;
  double scale = 0.0;
  for (std::size_t i = first; i < last; ++i) scale = std::max(scale, std::abs(x[i]));
  if (scale == 0.0) scale = 1.0;
  Eigen::MatrixXd design(n, degree + 1);
  Eigen::VectorXd values(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = x[first + i] / scale;
    double power = 1.0;
    for (int k = 0; k <= degree; ++k) {
      design(i, k) = power;
      power *= s;
    }
    values(i) = y[first + i];
  }
  const Eigen::VectorXd scaled = design.colPivHouseholderQr().solve(values);
  std::vector<double> coefficients(degree + 1);
  double factor = 1.0;
  for (int k = 0; k <= degree; ++k) {
    coefficients[k] = scaled(k) / factor;
    factor *= scale;
  }
  return coefficients;
}

void check_curves(const TriaxialCurves& curves) {
  const std::size_t n = curves.axial_strain.size();
  if (curves.volumetric_strain.size() != n || curves.axial_stress.size() != n ||
      curves.lateral_stress.size() != n)
    throw std::invalid_argument("triaxial curves: the four histories have different lengths");
  if (n < 8)
    throw std::invalid_argument("triaxial curves: " + std::to_string(n) +
                                " samples, need at least 8 to read properties off them");
}

}  // namespace

double mobilised_friction_angle_deg(double sigma1, double sigma3) {
  const double sum = sigma1 + sigma3;
  if (!(sum > 0.0)) return 0.0;
  const double sine = std::clamp((sigma1 - sigma3) / sum, -1.0, 1.0);
  return std::asin(sine) * degrees_per_radian;
}

double dilation_angle_deg(double volumetric_strain_rate_ratio) {
  const double r = volumetric_strain_rate_ratio;
  const double sine = std::clamp(-r / (2.0 - r), -1.0, 1.0);
  return std::asin(sine) * degrees_per_radian;
}

double poisson_ratio_from_volumetric_slope(double volumetric_strain_rate_ratio) {
  return 0.5 * (1.0 - volumetric_strain_rate_ratio);
}

MacroProperties extract_macro_properties(const TriaxialCurves& curves,
                                         const PropertyExtractionSettings& settings) {
  check_curves(curves);
  const std::size_t n = curves.axial_strain.size();
  const auto& eps_a = curves.axial_strain;

  std::vector<double> deviator(n), friction(n);
  for (std::size_t i = 0; i < n; ++i) {
    deviator[i] = curves.axial_stress[i] - curves.lateral_stress[i];
    friction[i] = mobilised_friction_angle_deg(curves.axial_stress[i], curves.lateral_stress[i]);
  }

  MacroProperties result;
  // Peak: the largest stress ratio σ1/σ3, i.e. the largest mobilised angle.
  const std::size_t peak = std::max_element(friction.begin(), friction.end()) - friction.begin();
  result.peak_friction_angle_deg = friction[peak];
  result.axial_strain_at_peak = eps_a[peak];
  result.peak_deviator_stress = deviator[peak];
  const double q_peak = *std::max_element(deviator.begin(), deviator.end());
  if (!(q_peak > deviator.front()))
    throw std::invalid_argument("triaxial curves: the deviator stress never rises, nothing to read");

  // Initial tangents: polynomial fit up to the first sample where q reaches
  // the chosen fraction of its peak (with two samples more than the fit has
  // coefficients, so that it is a fit and not an interpolation).
  const double q_limit = deviator.front() + settings.initial_fit_fraction_of_peak * (q_peak - deviator.front());
  std::size_t fit_end = 0;
  while (fit_end < n && deviator[fit_end] < q_limit) ++fit_end;
  const int degree = std::max(1, settings.initial_fit_degree);
  fit_end = std::clamp<std::size_t>(fit_end + 1, std::min<std::size_t>(degree + 3, n), n);
  result.youngs_modulus = fit_polynomial(eps_a, deviator, 0, fit_end, degree)[1];
  const double initial_volumetric_slope =
      fit_polynomial(eps_a, curves.volumetric_strain, 0, fit_end, degree)[1];
  result.poisson_ratio = poisson_ratio_from_volumetric_slope(initial_volumetric_slope);

  // Residual: mean mobilised angle over the last part of the strain range.
  const double strain_range = eps_a.back() - eps_a.front();
  const double residual_start = eps_a.back() - settings.residual_window_fraction * strain_range;
  double residual_sum = 0.0;
  int residual_count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (eps_a[i] >= residual_start) {
      residual_sum += friction[i];
      ++residual_count;
    }
  result.residual_friction_angle_deg = residual_sum / residual_count;

  // Dilation at the peak: a straight line through ε_v(ε_a) around the peak.
  // (The half-width is widened by a part in 1e9 so that samples exactly at
  // its ends are kept on both sides despite rounding.)
  const double half_window = settings.dilation_half_window * (1.0 + 1e-9);
  std::size_t first = peak, last = peak + 1;
  while (first > 0 && eps_a[first - 1] >= eps_a[peak] - half_window) --first;
  while (last < n && eps_a[last] <= eps_a[peak] + half_window) ++last;
  while (last - first < 3) {  // a peak at either end of a coarse record
    if (first > 0) --first;
    if (last - first < 3 && last < n) ++last;
  }
  const double peak_volumetric_slope = fit_polynomial(eps_a, curves.volumetric_strain, first, last, 1)[1];
  result.dilation_angle_deg = dilation_angle_deg(peak_volumetric_slope);
  return result;
}

}  // namespace fdcosim::dem
