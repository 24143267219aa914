#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/kondner_hyperbolic.hpp>
#include <fdcosim/fe/material_parameters.hpp>

#include <sstream>

namespace fdcosim::fe {

KondnerHyperbolic::KondnerHyperbolic(double initial_modulus, double poisson_ratio, double eta)
    : SecantModulusLaw(initial_modulus, poisson_ratio), eta_(eta) {}

std::unique_ptr<Material> KondnerHyperbolic::from_case(const casefile::Section& section) {
  const ElasticConstants constants = read_elastic_constants(section);
  // Default eta: the value for which eq. (14) with E_i = 550 MPa passes through
  // the measured pull-out pair of the paper (6.8 kN at 3 800 microstrain on
  // the 114.3 x 10.3 mm pipe, A = 3.365e-3 m^2): sigma = 2.02 MPa, secant
  // modulus 532 MPa, eta = (E_i A eps / F - 1) / eps = 9.0. Figure 3 of the
  // paper only says the response is "slightly nonlinear up to 3 %"; with
  // eta = 9 the secant modulus at 3 % strain is 79 % of E_i.
  const double eta = section.number("eta", 9.0, casefile::non_negative(),
                                    "Kondner constant eta of eq. (14), dimensionless (0 = linear)");
  return std::make_unique<KondnerHyperbolic>(constants.youngs_modulus, constants.poisson_ratio, eta);
}

std::string KondnerHyperbolic::describe() const {
  std::ostringstream out;
  out << "kondner E_i=" << initial_youngs_modulus() << " Pa nu=" << poisson_ratio() << " eta=" << eta_;
  return out.str();
}

}  // namespace fdcosim::fe
