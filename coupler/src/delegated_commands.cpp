// The commands that hand over to another program of the project: the study
// runner (`fdcosim study`) and the two calibrations (`fdcosim calibrate`).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/launcher/commands.hpp"
#include "fdcosim/launcher/programs.hpp"

namespace fdcosim::launcher {
namespace {

/// Replaces this process with `argv` (argv[0] the program's path); returns 1,
/// saying why, only when it cannot start.
int exec_program(std::vector<std::string> argv) {
  std::vector<char*> pointers;
  for (auto& arg : argv) pointers.push_back(arg.data());
  pointers.push_back(nullptr);
  ::execv(argv[0].c_str(), pointers.data());
  std::cerr << "fdcosim: error: cannot start " << argv[0] << ": " << std::strerror(errno) << std::endl;
  return 1;
}

/// Replaces this process with the Python tool `script` of share/fdcosim/
/// under Debian's python3, telling it to run with the fdcosim of `bin_dir`.
int exec_tool(const std::filesystem::path& bin_dir, const std::string& script, const std::string& what,
              const std::vector<std::string>& args) {
  const std::filesystem::path program = tools_dir(bin_dir) / script;
  if (!std::filesystem::exists(program)) {
    std::cerr << "fdcosim: error: the " << what << " script " << program.string() << " is missing (build the project)"
              << std::endl;
    return 1;
  }
  const std::string launcher = (bin_dir / "fdcosim").string();
  std::vector<std::string> argv = {FDCOSIM_PYTHON, program.string(), "--fdcosim", launcher};
  argv.insert(argv.end(), args.begin(), args.end());
  return exec_program(std::move(argv));
}

/// The [dem] scene of a case, "" when it has none or cannot be read (the
/// triaxial calibration then says what is wrong with it, as it always did).
std::string dem_scene(const std::filesystem::path& case_path) {
  try {
    const casefile::CaseFile file = casefile::CaseFile::load(case_path);
    const auto dem = file.root().optional_section("dem");
    if (!dem || !dem->has("scene")) return "";
    return dem->text("scene", "", {}, "the DEM scene");
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

int run_study(const std::filesystem::path& bin_dir, const std::vector<std::string>& args) {
  return exec_tool(bin_dir, "study.py", "study", args);
}

int run_calibration(const std::filesystem::path& bin_dir, const std::vector<std::string>& args) {
  const bool help = !args.empty() && (args[0] == "--help" || args[0] == "-h");
  if (help)
    std::cout << "fdcosim calibrate CASE ...: by the case's [dem] scene:\n"
                 "  \"pullout\"   the interface friction matched to a target peak pull force\n"
                 "               (tools/calibrate_interface.py; fdcosim calibrate PULLOUT_CASE --help):\n"
                 "               fdcosim calibrate CASE --target-peak-force N [--key KEY] [--set KEY=VALUE ...]\n"
                 "               [--tolerance 0.02] [--bounds 15,45] [--max-runs 8] [--out DIR] [--stage-cache DIR]\n"
                 "  \"triaxial\"  the DEM micro-parameters against target macro properties (fdcosim-calibrate):\n\n"
              << std::flush;
  if (!args.empty() && !help && dem_scene(args[0]) == "pullout")
    return exec_tool(bin_dir, "calibrate_interface.py", "calibration", args);
  // One program per job: the triaxial calibration search lives in fdcosim-calibrate.
  std::vector<std::string> argv = {(bin_dir / "fdcosim-calibrate").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return exec_program(std::move(argv));
}

}  // namespace fdcosim::launcher
