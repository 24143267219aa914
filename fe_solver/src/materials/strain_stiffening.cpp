#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/material_parameters.hpp>
#include <fdcosim/fe/strain_stiffening.hpp>

#include <sstream>

namespace fdcosim::fe {

StrainStiffening::StrainStiffening(double initial_modulus, double poisson_ratio, double kappa)
    : SecantModulusLaw(initial_modulus, poisson_ratio), kappa_(kappa) {}

std::unique_ptr<Material> StrainStiffening::from_case(const casefile::Section& section) {
  const ElasticConstants constants = read_elastic_constants(section);
  const double kappa = section.number("kappa", 100.0, casefile::non_negative(),
                                      "stiffening kappa: the secant modulus is E_i (1 + kappa eps_eq), "
                                      "doubled at eps_eq = 1/kappa (0 = linear)");
  return std::make_unique<StrainStiffening>(constants.youngs_modulus, constants.poisson_ratio, kappa);
}

std::string StrainStiffening::describe() const {
  std::ostringstream out;
  out << "strain_stiffening E_i=" << initial_youngs_modulus() << " Pa nu=" << poisson_ratio() << " kappa=" << kappa_;
  return out.str();
}

}  // namespace fdcosim::fe
