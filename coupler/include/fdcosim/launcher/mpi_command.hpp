// The command line that starts the DEM on several MPI ranks ([dem] ranks > 1):
//
//   MPIEXEC -np N [Open MPI options] fdcosim-dem ARGS...
//
// built by the host that runs MPIEXEC (the launcher's, or an agent's for a
// DEM placed there), since the options depend on that host: its cores, its
// user, its MPI (coupler/README.md, "The DEM on several MPI ranks").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/case/solver_launch.hpp"

namespace fdcosim::launcher {

/// What a case asks for: the same on every host.
struct MpiRequest {
  std::string mpiexec;  ///< as the case names it ([dem] mpiexec)
  int ranks = 1;        ///< [dem] ranks
  /// [dem] threads is not 1: each rank runs several OpenMP threads, which
  /// Open MPI's default binding (each rank to one core when N <= 2) would
  /// pile onto one core.
  bool unbind = false;
  std::vector<std::string> solver_argv;  ///< fdcosim-dem (a path or its bare name), then its arguments
};

/// What the host that runs MPIEXEC is like.
struct MpiHost {
  std::string mpiexec_path;         ///< MPIEXEC as found on PATH
  bool open_mpi = false;            ///< `MPIEXEC --version` names Open MPI (the options below are its)
  int cores = 1;                    ///< cores this process may run on (Open MPI's slots on this host)
  bool root = false;                ///< running as root
  bool omp_num_threads_set = false;  ///< OMP_NUM_THREADS is in the environment
};

/// The MPI request of a case for the DEM, or none when [dem] ranks is 1
/// (the DEM is then started on its own, as before). Reads [dem] threads,
/// ranks and mpiexec (casefile::read_solver_launch); a missing [dem] asks
/// for nothing.
std::optional<MpiRequest> read_mpi_request(const casefile::Section& root);

/// `program` as the shell would find it: a path (with a '/') if it is an
/// executable file, else the first executable file of that name in PATH.
std::optional<std::filesystem::path> find_program_on_path(const std::string& program);

/// Refuses, naming [dem] mpiexec and its value, a case whose DEM runs on
/// several ranks here when MPIEXEC is not found on PATH.
void require_mpiexec(const casefile::Section& root, const MpiRequest& request);

/// Looks at this host: MPIEXEC's path (which must exist: require_mpiexec)
/// and `--version`, its cores, its user, its environment.
MpiHost probe_mpi_host(const std::string& mpiexec);

/// MPIEXEC -np N [options] SOLVER ARGS... for `host`; the options are Open
/// MPI's and only with Open MPI (another MPI gets -np N alone):
///   --oversubscribe          N exceeds the host's cores, which Open MPI otherwise refuses
///   --allow-run-as-root      as root, which Open MPI otherwise refuses
///   --bind-to none           request.unbind
///   -x OMP_NUM_THREADS       set here: ranks on other nodes of an allocation get it too
std::vector<std::string> mpi_command_line(const MpiRequest& request, const MpiHost& host);

/// The command a launcher sends an agent for its DEM: MPIEXEC (a bare name:
/// the agent looks it up on its own PATH), -np N, --bind-to none when asked,
/// the bare program name and its arguments. The agent builds the command it
/// runs with its own host's options (parse_mpi_command_line).
std::vector<std::string> mpi_command_for_agent(const MpiRequest& request);

/// The inverse for the agent: a command that is exactly MPIEXEC -np N
/// [options of mpi_command_line] PROGRAM ARGS..., with MPIEXEC a bare name
/// mpirun, mpiexec, mpirun.* or mpiexec.* and PROGRAM one of `programs`; its
/// request, or the reason it is refused in `why`.
std::optional<MpiRequest> parse_mpi_command_line(const std::vector<std::string>& argv,
                                                 const std::vector<std::string>& programs, std::string& why);

}  // namespace fdcosim::launcher
