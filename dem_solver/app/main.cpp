// fdcosim-dem: the DEM soil process. Thin: parses the mode and dispatches
// to the functions of modes.hpp.
#include "case_modes.hpp"
#include "modes.hpp"
#include "fdcosim/dem/scenes/scene.hpp"
#include "fdcosim/dem/engine/communicator.hpp"

#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef FDCOSIM_VERSION
#define FDCOSIM_VERSION "unknown"
#endif

namespace {

void print_help() {
  std::cout << "fdcosim-dem " FDCOSIM_VERSION " - the DEM soil process of fdcosim\n"
               "\n"
               "usage:\n"
               "  fdcosim-dem --bench PACKING.csv [--steps N] [--warmup N] [--threads T] [--paper-law]\n"
               "      runs the DEM speed benchmark scene (bench/anchor/README.md) on a packing\n"
               "      (CSV x,y,z,r with a '# box X0 Y0 Z0 X1 Y1 Z1' first line) and prints one\n"
               "      line ending in particle_steps_per_s=X. Defaults: 1000 steps after 200\n"
               "      warm-up steps, the OpenMP default thread count, YADE's forms of the\n"
               "      contact law (--paper-law: the paper's eq. 7-8 and rigid walls).\n"
               "  fdcosim-dem --check CASE\n"
               "      validates the [dem] section of a case (a folder with case.toml, or a .toml)\n"
               "  fdcosim-dem --case CASE [--out DIR]\n"
               "      runs the case's DEM scene alone; results in DIR (default: [output] dir\n"
               "      of the case)\n"
               "  fdcosim-dem --case CASE --endpoint EP --out DIR [--stage-dir NAME=DIR ...]\n"
               "      takes part in a coupled run through the coupler at EP\n"
               "  fdcosim-dem --case CASE --stage NAME --out DIR\n"
               "      makes stage NAME of a staged case (the launcher's stage pipeline)\n"
               "  fdcosim-dem --stage-version NAME\n"
               "      prints the declared format version of stage NAME, which the launcher's\n"
               "      stage cache is keyed on\n"
               "  fdcosim-dem --help | --version\n"
               "\n"
               "scenes ([dem] scene):\n";
  for (const fdcosim::dem::Scene* scene : fdcosim::dem::scenes()) {
    std::cout << "  " << scene->name() << ": " << scene->summary();
    if (scene->runs_coupled()) std::cout << " (coupled)";
    std::cout << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::unique_ptr<fdcosim::dem::MpiSession> mpi;
  try {
    mpi = std::make_unique<fdcosim::dem::MpiSession>(argc, argv);  // MPI_Init under mpirun only
  } catch (const std::exception& e) {
    std::cerr << "fdcosim-dem: error: " << e.what() << "\n";
    return 1;
  }
  const std::vector<std::string> args(argv + 1, argv + argc);
  const int rank = fdcosim::dem::Communicator::world().rank();
  const int n_ranks = fdcosim::dem::Communicator::world().size();
  // One voice: rank 0 prints the run's lines (the launcher and the user read
  // them); every rank still reports its own error on stderr.
  if (rank > 0) std::cout.setstate(std::ios::badbit);
  try {
    if (args.empty() || args[0] == "--help" || args[0] == "-h") {
      print_help();
      return args.empty() ? 2 : 0;
    }
    if (args[0] == "--version") {
      std::cout << "fdcosim-dem " FDCOSIM_VERSION "\n";
      return 0;
    }
    if (args[0] == "--stage-version") {
      if (args.size() != 2) throw std::invalid_argument("--stage-version takes one stage NAME");
      std::cout << fdcosim::dem::stage_version(args[1]) << "\n";
      return 0;
    }
    if (args[0] == "--bench") return fdcosim::dem::app::run_bench(args);
    if (args[0] == "--case" || args[0] == "--check") return fdcosim::dem::app::run_case(args);
    std::cerr << "fdcosim-dem: unknown mode '" << args[0] << "' (see --help)\n";
    return 2;
  } catch (const fdcosim::dem::CollectiveError& e) {
    // every rank stopped here with this message: said once, the ranks end together
    if (rank == 0) std::cerr << "fdcosim-dem: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "fdcosim-dem: error: " << (n_ranks > 1 ? "rank " + std::to_string(rank) + ": " : "") << e.what()
              << "\n";
    if (n_ranks > 1) fdcosim::dem::MpiSession::abort_all(1);  // the other ranks would wait for this one
    return 1;
  }
}
