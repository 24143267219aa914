#include "fdcosim/launcher/placement.hpp"

namespace fdcosim::launcher {

Placement PlacementSettings::of(protocol::Role role) const {
  const auto it = roles.find(role);
  return it == roles.end() ? Placement{} : it->second;
}

bool PlacementSettings::any_remote() const {
  for (const auto& [role, placement] : roles)
    if (placement.kind != Placement::Kind::local) return true;
  return false;
}

PlacementSettings read_placement(const casefile::Section& root, const coupler::CouplingSettings& coupling,
                                 bool coupled) {
  PlacementSettings settings;
  const std::optional<casefile::Section> section = root.optional_section("placement");
  if (!section) return settings;
  for (const protocol::Role role : {protocol::Role::fe, protocol::Role::dem}) {
    const std::string key = protocol::to_string(role);
    const std::string value = section->text(
        key, "local", {},
        "where the " + key + " runs: \"local\", \"manual\" (started by hand from the command the launcher prints) "
        "or \"agent://HOST:PORT\" (an fdcosim-agent on that host)");
    Placement placement;
    if (value == "manual") {
      placement.kind = Placement::Kind::manual;
    } else if (value.rfind("agent://", 0) == 0 && value.size() > 8 && value.find(':', 8) != std::string::npos) {
      placement.kind = Placement::Kind::agent;
      placement.agent_endpoint = "tcp://" + value.substr(8);
    } else if (value != "local") {
      section->fail(key, "\"" + value + "\": expected \"local\", \"manual\" or \"agent://HOST:PORT\"");
    }
    settings.roles[role] = placement;
  }
  section->finish();
  if (coupled && settings.any_remote()) {
    const std::string& endpoint = coupling.endpoint;
    const bool fixed_tcp = endpoint.rfind("tcp://", 0) == 0 && endpoint.find('*') == std::string::npos &&
                           endpoint.find("0.0.0.0") == std::string::npos &&
                           endpoint.find("127.0.0.1") == std::string::npos;
    if (!fixed_tcp)
      root.section("coupling").fail(
          "endpoint", "\"" + endpoint + "\": a solver on another host ([placement]) connects to the coupler here, so "
                      "the endpoint must be tcp://ADDRESS:PORT with this host's address as the other host reaches "
                      "it and a fixed port (not ipc, not 0.0.0.0, 127.0.0.1 or *)");
  }
  return settings;
}

}  // namespace fdcosim::launcher
