// fdcosim-agent: runs the participants of coupled runs that `fdcosim run`
// places on this host ([placement], coupler/README.md "Placement"), streams
// their output back line by line (progress lines too), forwards signals, and
// sends their result files back to the launching host (agent_wire.hpp).
// It runs only the fdcosim programs of its own bin folder (its fdcosim-dem
// also under MPIEXEC -np N, with this host's MPI options), and stops them
// when their launcher falls silent.
#pragma once

#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

#include "fdcosim/protocol/link_security.hpp"

namespace fdcosim::launcher {

struct AgentOptions {
  std::string listen;                      ///< the endpoint to bind, e.g. tcp://10.0.0.7:7100
  std::filesystem::path bin_dir;           ///< where its fdcosim programs are
  const std::atomic<int>* stop = nullptr;  ///< set by a signal: stop every process and return
  std::ostream* log = nullptr;             ///< one line per connection, process, refusal
  /// CurveZMQ: this agent's secret key and the launchers' public keys it
  /// accepts (a launcher uses its case's coupler key pair); none: plain.
  std::optional<protocol::ServerKeys> curve;
};

/// Serves until `stop` is set. Returns 0, or throws std::runtime_error when
/// the endpoint cannot be bound.
int run_agent(const AgentOptions& options);

}  // namespace fdcosim::launcher
