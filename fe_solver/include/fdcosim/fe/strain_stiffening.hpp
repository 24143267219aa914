// A pipe whose modulus rises with strain, a secant-modulus law
// (secant_modulus_law.hpp) with
//     f = E_s / E_i = 1 + kappa eps_eq,  f' = kappa,
// so E_s doubles at eps_eq = 1 / kappa. For materials that stiffen as they
// stretch (fibre-reinforced liners, rubber-like polymers at large stretch)
// and for the stability studies: the stiffening shortens the FE's stable
// step during a run (cases/hard, `stiffening-pipe`), which the solver must
// notice (tests/fe/test_stable_step.cpp).
#pragma once

#include <fdcosim/fe/secant_modulus_law.hpp>

namespace fdcosim::fe {

class StrainStiffening final : public SecantModulusLaw {
 public:
  StrainStiffening(double initial_modulus, double poisson_ratio, double kappa);
  static std::unique_ptr<Material> from_case(const casefile::Section& material_section);

  std::string name() const override { return "strain_stiffening"; }
  double secant_ratio(double eps_eq) const override { return 1.0 + kappa_ * eps_eq; }
  double secant_ratio_slope(double /*eps_eq*/) const override { return kappa_; }
  std::string describe() const override;

 private:
  double kappa_;
};

}  // namespace fdcosim::fe
