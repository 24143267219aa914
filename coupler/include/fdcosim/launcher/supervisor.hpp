// One run of the case's processes, watched to its end: the coupler and the
// two solvers of a coupled run, one solver of a solo run or of a stage.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/launcher/case_overrides.hpp"
#include "fdcosim/launcher/commands.hpp"
#include "fdcosim/protocol/wire_types.hpp"

namespace fdcosim::launcher {

/// What one supervised run starts: the case's own run, or one of its stages
/// (a solo run of the stage's solver with `--stage NAME`, into the stage's folder).
struct RunPlan {
  std::optional<std::string> stage;             ///< the stage's name, for a stage run
  std::optional<protocol::Role> stage_solver;   ///< its solver
  std::optional<std::filesystem::path> out;     ///< the stage's folder
  std::vector<std::string> solver_args;         ///< e.g. --stage-dir NAME=FOLDER for the earlier stages
  std::optional<std::filesystem::path> resume_from;  ///< a checkpoint folder the coupled run continues from
};

struct RunOutcome {
  int status = 0;                    ///< 0, 1 when a process failed, 130 when interrupted
  std::filesystem::path output_dir;  ///< where the run wrote its results
  std::string case_name;             ///< [case] name
};

/// Starts the processes the plan needs (the coupler first, the solvers once
/// it reports its endpoint), relays their output with a prefix and into
/// <out>/logs/, shows the live progress line, and on a failure, a missing
/// endpoint or a signal stops the others (their own stop first, then
/// SIGTERM, then SIGKILL). On a failure it says which process ended how, with
/// its last error lines.
RunOutcome supervise_run(const RunOptions& options, const ResolvedCase& resolved, const RunPlan& plan = {});

}  // namespace fdcosim::launcher
