// An isotropic law whose secant modulus is a function of the equivalent
// strain, at constant Poisson's ratio:
//     sigma = f(eps_eq) C0 : eps,   f = E_s / E_i,
// where C0 is the isotropic elasticity tensor of (E_i, nu) and eps_eq the
// equivalent (von Mises) strain scaled so that it equals |eps_xx| in
// uniaxial stress:
//     eps_eq = sqrt(3/2 e:e) / (1 + nu),  e = dev(eps).
// In uniaxial stress (eps_yy = eps_zz = -nu eps_xx) this gives exactly
// sigma_xx = E_i f(|eps_xx|) eps_xx, in tension and, mirrored, in
// compression; a purely volumetric strain stays linear.
//
// Tangent (consistent, in general not symmetric):
//     C = f C0 + (C0 : eps) (x) f'(eps_eq) d eps_eq / d eps,
//     d eps_eq / d eps = 3/2 e / ((1 + nu)^2 eps_eq).
//
// A law of this family gives only f and f' (kondner_hyperbolic.hpp, paper
// eq. 14; strain_stiffening.hpp).
#pragma once

#include <fdcosim/fe/material.hpp>

namespace fdcosim::fe {

class SecantModulusLaw : public Material {
 public:
  Sym6 stress(const Sym6& strain, double* history) const override;
  void tangent(const Sym6& strain, const double* history, Tangent81& tangent) const override;
  double initial_youngs_modulus() const override { return initial_modulus_; }
  double poisson_ratio() const override { return poisson_ratio_; }

  /// The equivalent strain eps_eq of the header comment.
  double equivalent_strain(const Sym6& strain) const;
  /// f = E_s / E_i at an equivalent strain.
  virtual double secant_ratio(double equivalent_strain) const = 0;
  /// f'(eps_eq).
  virtual double secant_ratio_slope(double equivalent_strain) const = 0;

 protected:
  SecantModulusLaw(double initial_modulus, double poisson_ratio);

 private:
  double initial_modulus_;
  double poisson_ratio_;
  LameConstants lame_;  // of (E_i, nu)
};

}  // namespace fdcosim::fe
