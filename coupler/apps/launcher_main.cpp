// fdcosim: the launcher. `fdcosim run CASE` starts the coupler and the
// solvers a case names; `fdcosim check CASE` validates a case.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "fdcosim/launcher/commands.hpp"
#include "fdcosim/launcher/programs.hpp"

namespace {

std::atomic<int> signal_received{0};
extern "C" void on_signal(int number) { signal_received = number; }

const char* usage =
    "usage: fdcosim run CASE [--set KEY=VALUE ...] [--out DIR] [--stage-cache DIR] [--fresh] [--resume [DIR]]\n"
    "       fdcosim check CASE [--set KEY=VALUE ...]\n"
    "       fdcosim calibrate CASE --target-peak-force N [--key KEY] [--set KEY=VALUE ...] [--tolerance 0.02]\n"
    "                         [--bounds 15,45] [--max-runs 8] [--out DIR] [--stage-cache DIR]   (a pull-out)\n"
    "       fdcosim calibrate CASE [options of fdcosim-calibrate]   (a triaxial case)\n"
    "       fdcosim study STUDY.toml [--out DIR] [--stage-cache DIR] [--check]\n"
    "       fdcosim --help | --version\n"
    "\n"
    "CASE is a case folder holding case.toml, or a .toml file.\n"
    "  run    starts what the case needs (fdcosim-coupler, fdcosim-fe, fdcosim-dem from\n"
    "         the folder of this program), shows one live progress line, writes every\n"
    "         process's log to DIR/logs/, stops all on Ctrl-C; exit 0 on success, 1 with\n"
    "         the failing process's message otherwise (130 when interrupted)\n"
    "  check  validates the case without running it: [case], [coupling], [output] here,\n"
    "         [fe] and [dem] through fdcosim-fe --check / fdcosim-dem --check\n"
    "  calibrate  a pull-out case ([dem] scene \"pullout\"): the interface friction angle (--key)\n"
    "         matched to a target peak pull force, secant and Illinois on the peaks of fdcosim run\n"
    "         (resumes; writes calibration.md and calibration.json into DIR, default\n"
    "         results/calibrate-NAME; README \"Calibrating the interface friction\"); a triaxial\n"
    "         case: searches DEM micro-parameters against target macro properties with triaxial\n"
    "         runs (fdcosim-calibrate --help)\n"
    "  study  a speed-against-error study: the variants of a study file, each over its packing\n"
    "         seeds, through fdcosim run (stages shared), against its reference; resumes where it\n"
    "         stopped; writes study.md, study.csv, study.json and pareto.png into DIR (default\n"
    "         results/study-NAME); --check validates it and every run's overrides only (README,\n"
    "         \"Studies\"; fdcosim study --help)\n"
    "  --out DIR  output folder (default: the case's [output] dir, results/<name>)\n"
    "  --stage-cache DIR  where the stages of a multi-stage case are saved and reused\n"
    "         (default: $XDG_CACHE_HOME/fdcosim/stages, else ~/.cache/fdcosim/stages)\n"
    "  --fresh    redo every stage even if a saved one has the same inputs\n"
    "  --resume [DIR]  continue a coupled run that stopped (killed, a lost host) from the newest\n"
    "         complete checkpoint in DIR/checkpoints (DIR: the run's output folder, default --out or\n"
    "         the case's); the case must have [checkpoint] and be unchanged in every key that\n"
    "         changes the run (README, \"Checkpoints and resume\")\n"
    "  --set KEY=VALUE  run (or check) a variant of the case without editing it; repeatable.\n"
    "         KEY is a dotted path (fe.pull.speed; missing tables are created), VALUE a TOML\n"
    "         value (0.01, \"kondner\", true, [1.0, 2.0]; a bare word is a string). The case\n"
    "         with its overrides is checked before anything starts, written as case.toml\n"
    "         into the output folder (and each stage's folder) and is what the processes\n"
    "         read; its relative paths still resolve against the original case's folder.\n"
    "         A stage is redone only if an override changes one of its keyed_on sections.\n"
    "           fdcosim run cases/pullout_quick --set fe.material.law=kondner --out results/kondner\n";

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "--help" || command == "-h" || command == "help") {
      std::cout << usage;
      return 0;
    }
    if (command == "--version") {
      std::cout << "fdcosim " << FDCOSIM_VERSION << std::endl;
      return 0;
    }
    if (command == "calibrate") {
      // One program per job: tools/calibrate_interface.py for a pull-out, fdcosim-calibrate for a triaxial case.
      return fdcosim::launcher::run_calibration(fdcosim::launcher::running_program_folder(argv[0]), std::vector<std::string>(argv + 2, argv + argc));
    }
    if (command == "study") {
      // One program per job: the study runner is tools/study.py.
      return fdcosim::launcher::run_study(fdcosim::launcher::running_program_folder(argv[0]), std::vector<std::string>(argv + 2, argv + argc));
    }
    if ((command != "run" && command != "check") || argc < 3) {
      std::cerr << usage;
      return 2;
    }
    fdcosim::launcher::RunOptions options;
    options.case_path = argv[2];
    options.bin_dir = fdcosim::launcher::running_program_folder(argv[0]);
    for (int i = 3; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--out" && i + 1 < argc && command == "run") {
        options.out = argv[++i];
      } else if (arg == "--stage-cache" && i + 1 < argc && command == "run") {
        options.stage_cache = std::filesystem::absolute(argv[++i]);
      } else if (arg == "--resume" && command == "run") {
        options.resume = true;
        if (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) options.out = argv[++i];
      } else if (arg == "--fresh" && command == "run") {
        options.fresh_stages = true;
      } else if (arg == "--set") {
        if (i + 1 >= argc) {
          std::cerr << "fdcosim: --set needs KEY=VALUE, e.g. --set fe.pull.speed=0.01\n";
          return 2;
        }
        try {
          options.overrides.push_back(fdcosim::launcher::parse_override(argv[++i]));
        } catch (const std::invalid_argument& error) {
          std::cerr << "fdcosim: error: " << error.what() << std::endl;
          return 2;
        }
      } else {
        std::cerr << "fdcosim: unknown argument " << arg << "\n" << usage;
        return 2;
      }
    }
    if (command == "check") return fdcosim::launcher::check_case(options);
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    options.signal_received = &signal_received;
    return fdcosim::launcher::run_case(options);
  } catch (const std::exception& error) {
    std::cerr << "fdcosim: error: " << error.what() << std::endl;
    return 1;
  }
}
