// How the DEM's processes and threads are laid out: [dem] threads, ranks and
// mpiexec. Read by the DEM (which runs `threads` OpenMP threads, accepts the
// other two and otherwise takes its rank count from the MPI launcher that
// started it) and by the launcher (which builds the mpiexec command line
// from them), so both agree on the keys, their defaults and their errors.
#pragma once

#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"

namespace fdcosim::casefile {

struct SolverLaunch {
  int threads = 0;                 ///< OpenMP threads of each rank (0: the OpenMP default)
  int ranks = 1;                   ///< MPI ranks (1: the solver started on its own, no MPI launcher)
  std::string mpiexec = "mpirun";  ///< the MPI launcher program, found on PATH (or a path)
};

/// Reads `threads` (0 to 1024), `ranks` (an integer >= 1) and `mpiexec` (a
/// program name or path, no spaces) from a solver's section ([dem]).
SolverLaunch read_solver_launch(const Section& solver);

/// The dotted keys that decide only how a solver is started, not what it
/// computes: no stage's cache key holds them, and they may change when a run
/// is resumed (a packing made on 4 ranks serves a run on 2).
const std::vector<std::string>& launch_only_keys();

}  // namespace fdcosim::casefile
