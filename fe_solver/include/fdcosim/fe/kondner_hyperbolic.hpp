// Kondner's hyperbolic law for polyethylene, paper eq. (14):
//     sigma = E_i eps / (1 + eta eps),
// generalised to 3D as a secant-modulus law (secant_modulus_law.hpp):
//     f = E_s / E_i = 1 / (1 + eta eps_eq),  f' = -eta / (1 + eta eps_eq)^2.
// In uniaxial stress this is eq. (14) exactly. The law only softens
// (E_t <= E_i), so the stable step of the initial state stays safe under
// small-strain kinematics.
#pragma once

#include <fdcosim/fe/secant_modulus_law.hpp>

namespace fdcosim::fe {

class KondnerHyperbolic final : public SecantModulusLaw {
 public:
  KondnerHyperbolic(double initial_modulus, double poisson_ratio, double eta);
  static std::unique_ptr<Material> from_case(const casefile::Section& material_section);

  std::string name() const override { return "kondner"; }
  double secant_ratio(double eps_eq) const override { return 1.0 / (1.0 + eta_ * eps_eq); }
  double secant_ratio_slope(double eps_eq) const override {
    const double denominator = 1.0 + eta_ * eps_eq;
    return -eta_ / (denominator * denominator);
  }
  std::string describe() const override;

 private:
  double eta_;
};

}  // namespace fdcosim::fe
