#include "fdcosim/launcher/case_check.hpp"

#include <stdlib.h>

#include <algorithm>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/coupler/settings.hpp"
#include "fdcosim/launcher/child_process.hpp"
#include "fdcosim/launcher/commands.hpp"
#include "fdcosim/launcher/ensemble.hpp"
#include "fdcosim/launcher/mpi_command.hpp"
#include "fdcosim/launcher/placement.hpp"
#include "fdcosim/launcher/programs.hpp"
#include "fdcosim/launcher/report.hpp"
#include "fdcosim/launcher/stage_pipeline.hpp"

namespace fdcosim::launcher {
namespace {

using protocol::Role;

/// A fresh folder under the system's temporary folder, removed with its content.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "fdcosim-check-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary folder " + pattern);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The launcher's own reading of the case, which throws CaseError; with
/// overrides, an error naming a key one of them set names that override.
template <class Read>
auto read_naming_overrides(const std::vector<CaseOverride>& overrides, Read&& read) {
  try {
    return read();
  } catch (const casefile::CaseError& error) {
    if (auto blamed = blame_override(error.what(), overrides)) throw casefile::CaseError(*blamed);
    throw;
  }
}

}  // namespace

void check_dem_launch(const casefile::Section& root, const coupler::CaseSettings& settings,
                      const std::vector<StagePlan>& stages) {
  const std::optional<MpiRequest> request = read_mpi_request(root);
  if (!request) return;
  const bool coupled = settings.has(Role::fe) && settings.has(Role::dem);
  const Placement::Kind where =
      read_placement(root, coupler::read_coupling_settings(root, coupled), coupled).of(Role::dem).kind;
  const bool dem_stage = std::any_of(stages.begin(), stages.end(), [](const StagePlan& s) { return s.solver == "dem"; });
  const bool starts_here = where == Placement::Kind::local ? settings.has(Role::dem) || dem_stage
                                                           : where == Placement::Kind::manual && dem_stage;
  if (starts_here) require_mpiexec(root, *request);
}

int check_resolved_case(const ResolvedCase& resolved, const std::filesystem::path& bin_dir, std::ostream& out) {
  const std::vector<CaseOverride>& overrides = resolved.overrides();
  const casefile::CaseFile file = resolved.read();
  const casefile::Section root = file.root();
  const coupler::CaseSettings settings = read_naming_overrides(overrides, [&] {
    const coupler::CaseSettings case_settings = coupler::read_case_settings(root);
    const bool coupled = case_settings.has(Role::fe) && case_settings.has(Role::dem);
    coupler::read_coupling_settings(root, coupled);
    protocol::read_security_settings(file);
    return case_settings;
  });
  const std::vector<StagePlan> stages = read_naming_overrides(overrides, [&] {
    const std::vector<StagePlan> plans = read_stage_plans(root);
    read_report_command(root, tools_dir(bin_dir));
    read_ensemble(root, tools_dir(bin_dir), overrides);
    coupler::validate_top_level(root);
    return plans;
  });
  read_naming_overrides(overrides, [&] {
    check_dem_launch(root, settings, stages);
    return 0;
  });
  // [fe] and [dem] are checked by their solvers; one that does not run would
  // let an override of its section pass unread.
  for (const auto& override_ : overrides) {
    const auto role = protocol::parse_role(override_.key.substr(0, override_.key.find('.')));
    const bool stage_reads_it = std::any_of(stages.begin(), stages.end(), [&](const StagePlan& stage) {
      return role && stage.solver == protocol::to_string(*role);
    });
    if (role && !settings.has(*role) && !stage_reads_it)
      throw casefile::CaseError("--set " + override_.argument + ": no " + solver_program(*role) +
                                " runs in this case (see [case] participants), so [" + protocol::to_string(*role) +
                                "] is not read");
  }
  out << file.file().string() << (overrides.empty() ? "" : " with its --set overrides")
      << ": [case], [coupling], [output]" << (stages.empty() ? "" : ", [stages]")
      << (root.has("report") ? ", [report]" : "") << (root.has("ensemble") ? ", [ensemble]" : "") << " are valid"
      << std::endl;
  // The solvers check a file: with overrides, the resolved case written into a scratch folder.
  std::optional<ScratchFolder> scratch;
  if (!overrides.empty()) scratch.emplace();
  const std::filesystem::path case_file = resolved.file_for(scratch ? scratch->path() : std::filesystem::path());
  int status = 0;
  std::vector<std::string> blamed;
  for (Role role : settings.participants) {
    const std::string name = solver_program(role);
    const auto program = program_path(bin_dir, name);
    if (!std::filesystem::exists(program)) {
      out << name << " is not built yet (looked in " << bin_dir.string() << "): [" << protocol::to_string(role)
          << "] not checked" << std::endl;
      status = 1;
      continue;
    }
    std::string output;
    const int exit_status = run_to_end({program.string(), "--check", case_file.string()}, output);
    out << output;
    if (!output.empty() && output.back() != '\n') out << "\n";
    if (exit_status != 0) {
      out << name << " --check: [" << protocol::to_string(role) << "] is not valid" << std::endl;
      status = 1;
      std::istringstream lines(output);
      for (std::string line; std::getline(lines, line);)
        if (auto named = blame_override(line, overrides)) blamed.push_back(*named);
    }
  }
  for (const auto& line : blamed) out << "fdcosim: error: " << line << std::endl;
  return status;
}


int check_case(const RunOptions& options) {
  const ResolvedCase resolved(options.case_path, options.overrides);
  if (!options.overrides.empty())
    std::cout << "fdcosim: overrides applied: " << describe_overrides(options.overrides) << std::endl;
  return check_resolved_case(resolved, options.bin_dir, std::cout);
}

}  // namespace fdcosim::launcher
