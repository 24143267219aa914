// fdcosim-fe: the deal.II pipe process. See `fdcosim-fe --help`.
#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/fe_case.hpp>
#include <fdcosim/fe/fe_runs.hpp>
#include <fdcosim/fe/step_benchmark.hpp>

#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace {

constexpr const char* usage = R"(fdcosim-fe: explicit finite-element pipe solver (deal.II), paper eq. (9)-(11), (14)

Usage:
  fdcosim-fe --case CASE --out DIR                  standalone run with the case's prescribed loads
  fdcosim-fe --case CASE --endpoint EP [--out DIR] [--stage-dir NAME=DIR ...]
                                                   coupled run as a participant of the coupler at EP
  fdcosim-fe --check CASE                           validate the [fe] section and exit
  fdcosim-fe --bench [CASE]                         time one explicit step (default: the paper's pipe)
  fdcosim-fe --stage-version NAME                   the declared format version of stage NAME (the FE makes none)
  fdcosim-fe --help | --version

CASE is a case folder holding case.toml, or a .toml file. Only the [fe] section is read.
)";

fdcosim::fe::FeSettings settings_of(const std::optional<std::string>& case_path) {
  using fdcosim::casefile::CaseFile;
  if (!case_path) return fdcosim::fe::read_fe_settings(CaseFile::parse("[fe]\n", "paper pipe").root().section("fe"));
  const CaseFile file = CaseFile::load(*case_path);
  return fdcosim::fe::read_fe_settings(file.root().section("fe"));
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty() || args[0] == "--help" || args[0] == "-h") {
      std::cout << usage;
      return args.empty() ? 2 : 0;
    }
    if (args[0] == "--version") {
      std::cout << "fdcosim-fe " << FDCOSIM_VERSION << "\n";
      return 0;
    }
    if (args[0] == "--stage-version") {
      // The launcher's stage cache asks the stage's solver for its version;
      // the pipe starts unloaded, so the FE makes no stage.
      if (args.size() != 2) throw std::invalid_argument("--stage-version takes one stage NAME");
      throw std::invalid_argument("fdcosim-fe makes no stages, so it has no version of stage \"" + args[1] + "\"");
    }
    if (args[0] == "--check") {
      if (args.size() != 2) throw std::invalid_argument("--check takes one CASE");
      settings_of(args[1]);
      std::cout << "fdcosim-fe: [fe] section of " << args[1] << " is valid\n";
      return 0;
    }
    if (args[0] == "--bench") {
      const std::optional<std::string> case_path = args.size() > 1 ? std::optional<std::string>(args[1]) : std::nullopt;
      std::cout << fdcosim::fe::run_step_benchmark(settings_of(case_path)).line() << std::endl;
      return 0;
    }
    std::optional<std::string> case_path, endpoint, out;
    for (std::size_t i = 0; i < args.size(); ++i) {
      const auto value = [&]() -> std::string {
        if (i + 1 >= args.size()) throw std::invalid_argument(args[i] + " needs a value");
        return args[++i];
      };
      if (args[i] == "--case") case_path = value();
      else if (args[i] == "--endpoint") endpoint = value();
      else if (args[i] == "--out") out = value();
      // Folders of the case's stages (the launcher's stage pipeline): the
      // pipe starts unloaded, so no stage made by another solver is read.
      else if (args[i] == "--stage-dir") value();
      else throw std::invalid_argument("unknown argument " + args[i] + "; see fdcosim-fe --help");
    }
    if (!case_path) throw std::invalid_argument("--case CASE is required; see fdcosim-fe --help");
    if (endpoint) return fdcosim::fe::run_coupled(*case_path, *endpoint, out ? *out : "");
    if (!out) throw std::invalid_argument("a standalone run needs --out DIR");
    return fdcosim::fe::run_standalone(*case_path, *out);
  } catch (const std::exception& error) {
    std::cerr << "fdcosim-fe: error: " << error.what() << "\n";
    return 1;
  }
}
