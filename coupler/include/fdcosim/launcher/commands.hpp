// The launcher's commands: `fdcosim run`, `fdcosim check`, `fdcosim study` and `fdcosim calibrate`.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/launcher/case_overrides.hpp"

namespace fdcosim::launcher {

struct RunOptions {
  std::filesystem::path case_path;               ///< folder with case.toml, or a .toml file
  std::optional<std::filesystem::path> out;      ///< overrides [output] dir
  std::filesystem::path bin_dir;                 ///< where fdcosim-coupler, -fe, -dem are
  const std::atomic<int>* signal_received = nullptr;  ///< set by SIGINT/SIGTERM handlers
  std::optional<std::filesystem::path> stage_cache;  ///< overrides StageCache::default_root()
  bool fresh_stages = false;                          ///< redo every stage, ignoring saved ones
  std::vector<CaseOverride> overrides;                ///< --set KEY=VALUE, in order (case_overrides.hpp)
  /// --resume: continue the coupled run in `out` (or the case's [output]
  /// dir) from its newest complete checkpoint (resume.hpp).
  bool resume = false;
};

/// Starts the coupler and the solvers the case names (a one-participant case
/// runs that solver alone), relays their logs with a prefix (and into
/// <out>/logs/), shows the live progress line, forwards a signal to all,
/// and returns the exit code: 0, or 1 with the failing process's message.
/// A case with stages (stage_pipeline.hpp) first runs or reuses each stage;
/// after a successful run the case's [report] command runs (report.hpp;
/// its exit status is then the result).
/// With overrides the case with them is checked first (check_case; nothing
/// starts if it fails), and each run folder gets it as case.toml, the file
/// its processes read.
int run_case(const RunOptions& options);

/// Validates [case], [coupling], [output], [stages], [report] and runs each
/// participant's `--check CASE` (with the overrides applied: an error naming a key an
/// override set is repeated naming the override). Returns 0 when every
/// section is valid. Uses case_path, bin_dir and overrides.
int check_case(const RunOptions& options);

/// `fdcosim study STUDY.toml [options]`: replaces this process with the study
/// runner, share/fdcosim/study.py (tools/study.py) under Debian's python3,
/// telling it to run the variants with the fdcosim of `bin_dir`. Returns
/// (1) only when that cannot start.
int run_study(const std::filesystem::path& bin_dir, const std::vector<std::string>& args);

/// `fdcosim calibrate CASE [options]`: replaces this process with the
/// calibration of the case's [dem] scene: a pull-out's interface friction
/// matched to a target peak force, share/fdcosim/calibrate_interface.py
/// (tools/calibrate_interface.py), or otherwise (a triaxial case) the
/// micro-parameter search fdcosim-calibrate of `bin_dir`, with `args` as
/// given. `--help` first says which is which. Returns (1) only when that
/// cannot start.
int run_calibration(const std::filesystem::path& bin_dir, const std::vector<std::string>& args);

}  // namespace fdcosim::launcher
