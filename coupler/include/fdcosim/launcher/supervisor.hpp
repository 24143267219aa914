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

/// What the launcher adds to the environment of a solver it starts on this
/// host. The DEM of a coupled run that shares this host with the FE gets
/// OMP_WAIT_POLICY=passive: while the DEM waits for the coupler (the FE's
/// step, in the serial scheme), OpenMP's idle threads spin by default and,
/// on a machine whose cores the FE needs too, take its core. The quick
/// pull-out's coupled run took 33.7 s so and 26.2 s with passive threads, the
/// same answer to the last bit (docs/speed-vs-error.md). Alone (a stage, a
/// solo run) the DEM keeps the spinning default (its packing is 10 % slower
/// with passive threads), and a policy the user set (OMP_WAIT_POLICY,
/// GOMP_SPINCOUNT) is left alone: then nothing is added.
std::vector<std::string> solver_environment(std::optional<protocol::Role> role, bool stage, bool coupled,
                                            bool fe_here);

}  // namespace fdcosim::launcher
