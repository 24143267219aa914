#include <fdcosim/fe/secant_modulus_law.hpp>

#include <cmath>

namespace fdcosim::fe {

SecantModulusLaw::SecantModulusLaw(double initial_modulus, double poisson_ratio)
    : initial_modulus_(initial_modulus), poisson_ratio_(poisson_ratio), lame_(lame_constants(initial_modulus, poisson_ratio)) {}

double SecantModulusLaw::equivalent_strain(const Sym6& strain) const {
  const Sym6 dev = deviator(strain);
  return std::sqrt(1.5 * double_contraction(dev, dev)) / (1.0 + poisson_ratio_);
}

Sym6 SecantModulusLaw::stress(const Sym6& strain, double* /*history*/) const {
  const double ratio = secant_ratio(equivalent_strain(strain));  // E_s / E_i
  Sym6 sigma = isotropic_stress(lame_.lambda, lame_.mu, strain);
  for (double& value : sigma) value *= ratio;
  return sigma;
}

void SecantModulusLaw::tangent(const Sym6& strain, const double* /*history*/, Tangent81& tangent) const {
  const double eps_eq = equivalent_strain(strain);
  tangent.fill(0.0);
  add_isotropic_tangent(lame_.lambda, lame_.mu, secant_ratio(eps_eq), tangent);
  const double slope = secant_ratio_slope(eps_eq);
  if (eps_eq <= 0.0 || slope == 0.0) return;  // the correction vanishes with C0 : eps
  const Sym6 linear_stress = isotropic_stress(lame_.lambda, lame_.mu, strain);  // C0 : eps
  const Sym6 dev = deviator(strain);
  const double onepnu = 1.0 + poisson_ratio_;
  // f'(eps_eq) d eps_eq / d eps_kl = f' * 3/2 e_kl / ((1+nu)^2 eps_eq)
  const double factor = slope * 1.5 / (onepnu * onepnu * eps_eq);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          tangent[tangent_index(i, j, k, l)] += linear_stress[sym_index(i, j)] * factor * dev[sym_index(k, l)];
}

}  // namespace fdcosim::fe
