#include "fdcosim/coupler/endpoints.hpp"

#include <unistd.h>

namespace fdcosim::coupler {

std::string default_endpoint(const std::filesystem::path& output_dir) {
  const std::filesystem::path socket = std::filesystem::absolute(output_dir) / "coupler.ipc";
  if (socket.string().size() <= 100) return "ipc://" + socket.string();
  const auto fallback = std::filesystem::temp_directory_path() /
                        ("fdcosim-" + std::to_string(::getpid()) + "-coupler.ipc");
  return "ipc://" + fallback.string();
}

std::string connect_endpoint(const std::string& bound) {
  for (const std::string wildcard : {"tcp://0.0.0.0:", "tcp://*:"})
    if (bound.rfind(wildcard, 0) == 0) return "tcp://127.0.0.1:" + bound.substr(wildcard.size());
  return bound;
}

std::string ipc_socket_file(const std::string& endpoint) {
  const std::string scheme = "ipc://";
  return endpoint.rfind(scheme, 0) == 0 ? endpoint.substr(scheme.size()) : std::string();
}

}  // namespace fdcosim::coupler
