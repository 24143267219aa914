// The messages between `fdcosim run` and an `fdcosim-agent` on another host
// (agent.hpp). Every message is a ZeroMQ multipart of text frames, the first
// naming it:
//
//   launcher -> agent                     agent -> launcher
//   run ID ARGV_JSON                      started ID PID  |  refused ID REASON
//   signal ID SIGNUM                      out ID LINE  /  err ID LINE   (the process's output, line by line)
//   fetch ID FOLDER                       exit ID STATUS DESCRIPTION
//                                         file ID RELATIVE_PATH CRC32 BYTES ... fetched ID COUNT
//   ping                                  pong
//
// ARGV_JSON is a JSON array: a program of the agent's own bin folder
// (fdcosim-fe, fdcosim-dem, fdcosim-coupler), then its arguments; or
// MPIEXEC -np N [options] fdcosim-dem ARGS for a DEM on several ranks
// (mpi_command.hpp: parse_mpi_command_line); nothing else runs. `put` (launcher -> agent: put ID PATH CRC32 BYTES ..., then
// put-done ID COUNT, answered by stored ID COUNT) only creates files that
// are missing; `fetch` reads only a folder given as --out to a process this
// launcher started. Silence of more than agent_silence_limit seconds on
// either side means the other is gone: the agent stops what it runs for
// that launcher, the launcher counts the host as lost.
#pragma once

#include <string>
#include <vector>

namespace fdcosim::launcher {

/// Seconds between pings (launcher) and the silence after which a side
/// counts the other as gone (a cut link: no TCP reset comes).
inline constexpr double agent_ping_interval = 0.5;
inline constexpr double agent_silence_limit = 5.0;

/// The programs an agent runs, from its own bin folder: the solvers and the
/// coupler (not the launcher, whose [report] command may name any program).
inline const std::vector<std::string>& agent_programs() {
  static const std::vector<std::string> programs{"fdcosim-fe", "fdcosim-dem", "fdcosim-coupler"};
  return programs;
}

}  // namespace fdcosim::launcher
