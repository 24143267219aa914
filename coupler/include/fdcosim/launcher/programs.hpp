// Where the launcher finds the programs it starts: the coupler and the
// solvers beside it in the bin folder, the Python tools (tools/, copied by
// coupler/CMakeLists.txt) in share/fdcosim/ beside the bin folder.
#pragma once

#include <unistd.h>

#include <climits>
#include <cstring>
#include <filesystem>
#include <string>

#include "fdcosim/protocol/wire_types.hpp"

namespace fdcosim::launcher {

/// The folder the running program was started from (its siblings live
/// there): argv[0]'s folder when it is a path, else /proc/self/exe's.
inline std::filesystem::path running_program_folder(const char* argv0) {
  if (std::strchr(argv0, '/')) return std::filesystem::absolute(argv0).lexically_normal().parent_path();
  char path[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof path - 1);
  if (n <= 0) return std::filesystem::current_path();
  path[n] = '\0';
  return std::filesystem::path(path).parent_path();
}

/// The program `name` (fdcosim-coupler, fdcosim-fe, ...) of the bin folder.
inline std::filesystem::path program_path(const std::filesystem::path& bin_dir, const std::string& name) {
  return bin_dir / name;
}

/// "fdcosim-fe" for the FE solver, "fdcosim-dem" for the DEM solver.
inline std::string solver_program(protocol::Role role) { return "fdcosim-" + protocol::to_string(role); }

/// The project's tools as built: share/fdcosim/ beside the bin folder.
inline std::filesystem::path tools_dir(const std::filesystem::path& bin_dir) {
  return bin_dir.parent_path() / "share" / "fdcosim";
}

}  // namespace fdcosim::launcher
