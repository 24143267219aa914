// [placement]: where each solver of a case runs (coupler/README.md,
// "Placement"). The coupler and the launcher stay on the launching host,
// where the results and the report end up.
#pragma once

#include <map>
#include <string>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/coupler/settings.hpp"

namespace fdcosim::launcher {

struct Placement {
  enum class Kind { local, manual, agent };
  Kind kind = Kind::local;
  std::string agent_endpoint;  ///< tcp://HOST:PORT of the fdcosim-agent there (Kind::agent)
};

struct PlacementSettings {
  std::map<protocol::Role, Placement> roles;  ///< a role absent: local
  Placement of(protocol::Role role) const;
  bool any_remote() const;
};

/// Reads and finishes [placement]: `fe`, `dem` each "local" (the default),
/// "manual" (the launcher prints the command to start it by hand and waits)
/// or "agent://HOST:PORT". A coupled case with a solver elsewhere needs a
/// [coupling] endpoint the other host can reach: tcp://ADDRESS:PORT with a
/// fixed port and this host's address (refused otherwise, naming the key).
PlacementSettings read_placement(const casefile::Section& root, const coupler::CouplingSettings& coupling,
                                 bool coupled);

}  // namespace fdcosim::launcher
