#include "fdcosim/case/solver_launch.hpp"

#include <algorithm>
#include <cctype>

namespace fdcosim::casefile {

SolverLaunch read_solver_launch(const Section& solver) {
  SolverLaunch launch;
  launch.threads = static_cast<int>(solver.integer("threads", launch.threads, 0, 1024,
                                                   "OpenMP threads (0: the OpenMP default)"));
  launch.ranks = static_cast<int>(solver.integer(
      "ranks", launch.ranks, 1, 1 << 20,
      "MPI ranks of this solver, each with its `threads` OpenMP threads; above 1 the launcher starts it "
      "through `mpiexec`"));
  launch.mpiexec = solver.text("mpiexec", launch.mpiexec, {},
                               "the MPI launcher program (found on PATH, or a path) that starts the ranks");
  const bool one_word = !launch.mpiexec.empty() &&
                        std::none_of(launch.mpiexec.begin(), launch.mpiexec.end(),
                                     [](char c) { return std::isspace(static_cast<unsigned char>(c)); });
  if (!one_word)
    solver.fail("mpiexec", "expected one program name or path, such as \"mpirun\" (its options are the "
                           "launcher's: coupler/README.md, \"The DEM on several MPI ranks\")");
  return launch;
}

const std::vector<std::string>& launch_only_keys() {
  static const std::vector<std::string> keys = {"dem.ranks", "dem.mpiexec"};
  return keys;
}

}  // namespace fdcosim::casefile
