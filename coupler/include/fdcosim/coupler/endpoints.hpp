// Endpoint conventions shared by the coupler and the launcher.
#pragma once

#include <filesystem>
#include <string>

namespace fdcosim::coupler {

/// The default endpoint: an ipc socket in the run's output folder. Linux
/// limits socket paths to 107 bytes; a longer path falls back to the system
/// temp folder (named after the run so two runs never share it).
std::string default_endpoint(const std::filesystem::path& output_dir);

/// What a solver on this host connects to when the coupler bound `bound`:
/// a tcp wildcard address (0.0.0.0, *) becomes 127.0.0.1.
std::string connect_endpoint(const std::string& bound);

/// The socket file of an ipc endpoint ("ipc:///r/coupler.ipc" gives
/// "/r/coupler.ipc"); empty for tcp and inproc.
std::string ipc_socket_file(const std::string& endpoint);

}  // namespace fdcosim::coupler
