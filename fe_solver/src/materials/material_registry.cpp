// The table of pipe material laws: one line per law.
#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/kondner_hyperbolic.hpp>
#include <fdcosim/fe/linear_elastic.hpp>
#include <fdcosim/fe/material_parameters.hpp>
#include <fdcosim/fe/strain_stiffening.hpp>

#include <utility>

namespace fdcosim::fe {
namespace {

using MaterialFactory = std::unique_ptr<Material> (*)(const casefile::Section&);

const std::vector<std::pair<std::string, MaterialFactory>>& registry() {
  static const std::vector<std::pair<std::string, MaterialFactory>> table = {
      {"linear_elastic", &LinearElastic::from_case},
      {"kondner", &KondnerHyperbolic::from_case},
      {"strain_stiffening", &StrainStiffening::from_case},
  };
  return table;
}

}  // namespace

std::vector<std::string> material_law_names() {
  std::vector<std::string> names;
  for (const auto& entry : registry()) names.push_back(entry.first);
  return names;
}

std::unique_ptr<Material> make_material(const casefile::Section& section) {
  const std::string law = section.text("law", "linear_elastic", material_law_names(),
                                       "pipe material law (paper section 3.1)");
  for (const auto& entry : registry())
    if (entry.first == law) return entry.second(section);
  section.fail("law", "no such material law");  // unreachable: text() checked the name
}

ElasticConstants read_elastic_constants(const casefile::Section& section) {
  ElasticConstants constants{};
  constants.youngs_modulus = section.number(
      "youngs_modulus", 550e6, casefile::positive(),
      "Young's modulus of the pipe (initial modulus E_i for kondner), Pa (paper Table 2)");
  constants.poisson_ratio = section.number("poisson_ratio", 0.46, casefile::between(0.0, 0.499),
                                           "Poisson's ratio of the pipe (paper Table 2)");
  return constants;
}

}  // namespace fdcosim::fe
