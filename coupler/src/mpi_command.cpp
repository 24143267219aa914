#include "fdcosim/launcher/mpi_command.hpp"

#include <sched.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "fdcosim/launcher/child_process.hpp"

namespace fdcosim::launcher {
namespace {

bool executable_file(const std::filesystem::path& path) {
  std::error_code error;
  return std::filesystem::is_regular_file(path, error) && ::access(path.c_str(), X_OK) == 0;
}

std::string read_word(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string word;
  in >> word;
  return word;
}

/// The physical cores among the CPUs this process may run on: Open MPI
/// (through hwloc) gives a host as many slots as cores, not hardware threads,
/// and only those of its cpuset. Without the topology files, the CPUs.
int available_cores() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (::sched_getaffinity(0, sizeof mask, &mask) != 0) return std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  std::set<std::pair<std::string, std::string>> cores;
  int cpus = 0;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &mask)) continue;
    ++cpus;
    const std::filesystem::path topology = "/sys/devices/system/cpu/cpu" + std::to_string(cpu) + "/topology";
    const std::string package = read_word(topology / "physical_package_id");
    const std::string core = read_word(topology / "core_id");
    cores.insert({package.empty() ? std::to_string(cpu) : package, core.empty() ? std::to_string(cpu) : core});
  }
  return std::max(1, std::min(cpus, static_cast<int>(cores.size())));
}

bool mpiexec_name(const std::string& name) {
  for (const std::string family : {"mpirun", "mpiexec"})
    if (name == family || (name.rfind(family + ".", 0) == 0 && name.size() > family.size() + 1)) return true;
  return false;
}

}  // namespace

std::optional<MpiRequest> read_mpi_request(const casefile::Section& root) {
  const std::optional<casefile::Section> dem = root.optional_section("dem");
  if (!dem) return std::nullopt;
  const casefile::SolverLaunch launch = casefile::read_solver_launch(*dem);
  if (launch.ranks == 1) return std::nullopt;
  MpiRequest request;
  request.mpiexec = launch.mpiexec;
  request.ranks = launch.ranks;
  request.unbind = launch.threads != 1;
  return request;
}

std::optional<std::filesystem::path> find_program_on_path(const std::string& program) {
  if (program.empty()) return std::nullopt;
  if (program.find('/') != std::string::npos)
    return executable_file(program) ? std::optional<std::filesystem::path>(program) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::istringstream folders(path ? path : "");
  for (std::string folder; std::getline(folders, folder, ':');) {
    const std::filesystem::path candidate = std::filesystem::path(folder.empty() ? "." : folder) / program;
    if (executable_file(candidate)) return candidate;
  }
  return std::nullopt;
}

void require_mpiexec(const casefile::Section& root, const MpiRequest& request) {
  if (find_program_on_path(request.mpiexec)) return;
  const casefile::Section dem = root.section("dem");
  // fail() shows a value the case gives; the default is named here.
  const std::string value = dem.has("mpiexec") ? "" : "\"" + request.mpiexec + "\" (the default) ";
  const char* path = std::getenv("PATH");
  const std::string where = request.mpiexec.find('/') != std::string::npos
                                ? "not found (or not executable)"
                                : "not found on PATH (" + std::string(path ? path : "") + ")";
  dem.fail("mpiexec", value + where + ": expected the MPI launcher program that starts the DEM's " +
                          std::to_string(request.ranks) + " ranks ([dem] ranks); install an MPI (Open MPI's " +
                          "mpirun) or name yours");
}

MpiHost probe_mpi_host(const std::string& mpiexec) {
  MpiHost host;
  const std::optional<std::filesystem::path> found = find_program_on_path(mpiexec);
  host.mpiexec_path = found ? found->string() : mpiexec;
  std::string version;
  if (found) run_to_end({host.mpiexec_path, "--version"}, version);
  // Open MPI 4 prints "mpirun (Open MPI) 4.1.4", older ones "(OpenRTE)".
  host.open_mpi = version.find("Open MPI") != std::string::npos || version.find("OpenRTE") != std::string::npos;
  host.cores = available_cores();
  host.root = ::geteuid() == 0;
  host.omp_num_threads_set = std::getenv("OMP_NUM_THREADS") != nullptr;
  return host;
}

std::vector<std::string> mpi_command_line(const MpiRequest& request, const MpiHost& host) {
  std::vector<std::string> argv = {host.mpiexec_path, "-np", std::to_string(request.ranks)};
  if (host.open_mpi) {
    // Open MPI gives a host one slot per core and refuses more ranks than
    // slots; a case may ask for more (a test of the decomposition on a
    // small machine), which then share the cores. Within a cluster
    // allocation the slots of every node are filled first, so this changes
    // nothing there.
    if (request.ranks > host.cores) argv.push_back("--oversubscribe");
    // Open MPI refuses to run as root without it (containers often are).
    if (host.root) argv.push_back("--allow-run-as-root");
    if (request.unbind) argv.insert(argv.end(), {"--bind-to", "none"});
    // Ranks on the other nodes of an allocation get only the variables named
    // with -x; the DEM reads OMP_NUM_THREADS when [dem] threads is 0.
    if (host.omp_num_threads_set) argv.insert(argv.end(), {"-x", "OMP_NUM_THREADS"});
  }
  argv.insert(argv.end(), request.solver_argv.begin(), request.solver_argv.end());
  return argv;
}

std::vector<std::string> mpi_command_for_agent(const MpiRequest& request) {
  MpiHost neutral;  // none of the host's options: the agent adds its own
  neutral.mpiexec_path = request.mpiexec;
  neutral.open_mpi = true;  // so that --bind-to none travels
  neutral.cores = request.ranks;
  MpiRequest bare = request;
  if (!bare.solver_argv.empty())
    bare.solver_argv[0] = std::filesystem::path(bare.solver_argv[0]).filename().string();
  return mpi_command_line(bare, neutral);
}

std::optional<MpiRequest> parse_mpi_command_line(const std::vector<std::string>& argv,
                                                 const std::vector<std::string>& programs, std::string& why) {
  if (argv.empty() || !mpiexec_name(argv[0])) {
    why = "runs an MPI launcher only as a bare name mpirun, mpiexec, mpirun.* or mpiexec.* of its PATH, not \"" +
          (argv.empty() ? std::string() : argv[0]) + "\"";
    return std::nullopt;
  }
  MpiRequest request;
  request.mpiexec = argv[0];
  int ranks = 0;
  if (argv.size() > 2 && argv[1] == "-np") {
    std::size_t used = 0;
    try {
      ranks = std::stoi(argv[2], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != argv[2].size()) ranks = 0;
  }
  if (ranks < 1) {
    why = "expects " + argv[0] + " -np N (N a positive integer) first";
    return std::nullopt;
  }
  request.ranks = ranks;
  std::size_t k = 3;  // past MPIEXEC -np N: the options, then the program
  for (; k < argv.size(); ++k) {
    const std::string& word = argv[k];
    const std::string next = k + 1 < argv.size() ? argv[k + 1] : std::string();
    if (word == "--oversubscribe" || word == "--allow-run-as-root") continue;  // this host decides these
    if (word == "--bind-to" && next == "none") {
      request.unbind = true;
      ++k;
      continue;
    }
    if (word == "-x" && next == "OMP_NUM_THREADS") {  // this host decides too
      ++k;
      continue;
    }
    break;
  }
  if (k == argv.size() || std::find(programs.begin(), programs.end(), argv[k]) == programs.end()) {
    std::string names;
    for (const std::string& name : programs) names += (names.empty() ? "" : ", ") + name;
    why = "runs under " + argv[0] + " -np N only the options --oversubscribe, --allow-run-as-root, --bind-to none, "
          "-x OMP_NUM_THREADS and then " + names + ", not \"" + (k < argv.size() ? argv[k] : std::string()) + "\"";
    return std::nullopt;
  }
  request.solver_argv.assign(argv.begin() + static_cast<std::ptrdiff_t>(k), argv.end());
  return request;
}

}  // namespace fdcosim::launcher
