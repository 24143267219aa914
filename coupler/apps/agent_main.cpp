// fdcosim-agent: runs, on its host, the solvers that `fdcosim run` on
// another host places here ([placement] fe / dem = "agent://HOST:PORT";
// coupler/README.md, "Placement").
#include <signal.h>

#include <atomic>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "fdcosim/launcher/agent.hpp"
#include "fdcosim/launcher/programs.hpp"

namespace {

std::atomic<int> stop{0};
extern "C" void on_signal(int number) { stop = number; }

const char* usage =
    "usage: fdcosim-agent --listen tcp://ADDRESS:PORT [--secret-key FILE --authorized-key FILE ...]\n"
    "\n"
    "Waits for `fdcosim run` on other hosts: starts the fdcosim programs of its own bin\n"
    "folder that they ask for (fdcosim-fe, fdcosim-dem, fdcosim-coupler: nothing else),\n"
    "streams their output back, forwards signals, and sends their output folders back.\n"
    "Stops what a launcher started when that launcher falls silent for 5 s. Binds only\n"
    "ADDRESS: give this host's address on a private network the launcher reaches it by;\n"
    "whoever reaches the port can run those programs as this user.\n"
    "The case and the folders a solver reads must be at the same paths on this host as\n"
    "on the launching one (a shared file system, or the same checkout); the launcher\n"
    "sends the case file and the stage folders it names when they are missing here (an\n"
    "agent creates missing files only, never overwrites one).\n"
    "\n"
    "  --secret-key FILE      CurveZMQ: this agent's secret key (the secret key of the solver it\n"
    "                         runs, e.g. keys/dem.secret of fdcosim-coupler --keygen)\n"
    "  --authorized-key FILE  a launcher's public key it accepts (the case's coupler key,\n"
    "                         keys/coupler.public); repeatable. Both or neither.\n";

}  // namespace

int main(int argc, char** argv) {
  fdcosim::launcher::AgentOptions options;
  std::string secret_key;
  std::vector<std::string> authorized;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << usage;
      return 0;
    }
    if (arg == "--listen" && i + 1 < argc) {
      options.listen = argv[++i];
    } else if (arg == "--secret-key" && i + 1 < argc) {
      secret_key = argv[++i];
    } else if (arg == "--authorized-key" && i + 1 < argc) {
      authorized.push_back(argv[++i]);
    } else {
      std::cerr << "fdcosim-agent: unknown argument " << arg << "\n" << usage;
      return 2;
    }
  }
  if (options.listen.rfind("tcp://", 0) != 0) {
    std::cerr << "fdcosim-agent: error: --listen tcp://ADDRESS:PORT is required\n" << usage;
    return 2;
  }
  if (secret_key.empty() != authorized.empty()) {
    std::cerr << "fdcosim-agent: error: CurveZMQ needs both --secret-key and at least one --authorized-key\n";
    return 2;
  }
  try {
    if (!secret_key.empty()) {
      fdcosim::protocol::require_curve("fdcosim-agent --secret-key");
      fdcosim::protocol::ServerKeys keys;
      keys.secret_key = fdcosim::protocol::read_key_file(secret_key, "--secret-key");
      for (const std::string& file : authorized)
        keys.authorized.push_back(fdcosim::protocol::read_key_file(file, "--authorized-key"));
      options.curve = keys;
    }
  } catch (const std::exception& error) {
    std::cerr << "fdcosim-agent: error: " << error.what() << std::endl;
    return 2;
  }
  options.bin_dir = fdcosim::launcher::running_program_folder(argv[0]);
  options.stop = &stop;
  options.log = &std::cout;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  try {
    return fdcosim::launcher::run_agent(options);
  } catch (const std::exception& error) {
    std::cerr << "fdcosim-agent: error: " << error.what() << std::endl;
    return 1;
  }
}
