// Cost of one explicit FE step and the stable step, for the paper's pipe
// and its variants. Prints one line per configuration, each ending in
// `step_ms=X dt_bound=Y dt_critical=Z` (the same as `fdcosim-fe --bench`):
//   step_ms      wall time of one step (internal force, central-difference
//                update, loads), one core
//   dt_bound     eq. (10)-(11): 2 / sqrt(Gershgorin bound)
//   dt_critical  2 / sqrt(true lambda_max of M^-1 K) (Lanczos)
// Usage: fe_step_bench [steps]   (default 2000 steps per configuration)
#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/fe_case.hpp>
#include <fdcosim/fe/step_benchmark.hpp>

#include <cstdlib>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  const std::size_t steps = argc > 1 ? std::size_t(std::atol(argv[1])) : 2000;
  const struct {
    const char* name;
    const char* fe_section;
  } configurations[] = {
      {"paper pipe, linear elastic, small strain", "[fe]\n"},
      {"paper pipe, plain eight-node elements (no incompatible modes)", "[fe]\nincompatible_modes = false\n"},
      {"paper pipe, kondner, small strain", "[fe.material]\nlaw = \"kondner\"\n"},
      {"paper pipe, linear elastic, finite strain", "[fe]\nfinite_strain = true\n"},
      {"paper pipe, 2 elements through the wall", "[fe.pipe]\nelements_through = 2\n"},
      {"paper pipe, quadratic (27-node) elements", "[fe]\ndegree = 2\n"},
  };
  for (const auto& configuration : configurations) {
    const auto file = fdcosim::casefile::CaseFile::parse(configuration.fe_section, "bench");
    const auto result = fdcosim::fe::run_step_benchmark(fdcosim::fe::read_fe_settings(file.root().section("fe")),
                                                        steps);
    std::cout << configuration.name << ": " << result.line() << std::endl;
  }
  return 0;
}
