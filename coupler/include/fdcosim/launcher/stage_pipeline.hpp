// The stages of a scene, run before its main run and cached.
//
// A case lists its stages in `[case] stages = ["packing"]` and describes each
// in `[stages.NAME]`:
//
//   [stages.packing]
//   solver = "dem"                      # who makes it
//   keyed_on = ["dem.soil", "dem.box"]  # the case sections that decide its result
//
// For each stage in order the launcher computes the stage key (stage_cache.hpp:
// the canonical text of the keyed sections, the key of the stage before it,
// the solver and the format version it declares for the stage, asked with
// `fdcosim-SOLVER --stage-version NAME`), reuses the saved stage folder if
// one with that key exists, and says so; otherwise it runs
//   fdcosim-SOLVER --case CASE --stage NAME --out FOLDER [--stage-dir PREV=DIR ...]
// into a fresh folder and keeps it only if the solver exits 0. The main run's
// solvers then get `--stage-dir NAME=FOLDER` for every stage, so a solver
// reads its starting state from there.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/launcher/stage_cache.hpp"

namespace fdcosim::launcher {

struct StagePlan {
  std::string name;
  std::string solver;                 ///< "fe" or "dem"
  std::vector<std::string> keyed_on;  ///< dotted case sections
};

/// Reads `[case] stages` and `[stages.*]` (validating both; an unknown or
/// missing stage table is a CaseError naming it). Empty when the case has none.
std::vector<StagePlan> read_stage_plans(const casefile::Section& root);

/// Runs one stage solo: the solver, its extra arguments, the folder to write.
/// Returns the solver's exit status.
using StageRun = std::function<int(const StagePlan& plan, const std::vector<std::string>& extra_args,
                                   const std::filesystem::path& folder)>;

struct PreparedStages {
  int status = 0;                         ///< non-zero: a stage failed (its exit status)
  std::vector<std::string> solver_args;   ///< "--stage-dir", "NAME=FOLDER", ... for the main run
};

/// The format version `solver` declares for `stage`: what
/// `SOLVER --stage-version STAGE` prints (one word). Throws runtime_error
/// naming the command and its output if it fails or prints anything else
/// (a solver built before the flag existed, or one that makes no such stage).
std::string declared_stage_version(const std::filesystem::path& solver, const std::string& stage);

/// The version the stage's solver declares for it (declared_stage_version in
/// the launcher; a stand-in in tests).
using StageVersion = std::function<std::string(const StagePlan& plan)>;

/// Runs or reuses every stage in order, reporting each on `log`.
/// `version_of(plan)` is the declared version of that stage; `fresh`
/// ignores saved stages (they are redone and saved again).
PreparedStages prepare_stages(const casefile::CaseFile& file, const std::vector<StagePlan>& plans,
                              const StageCache& cache, const StageVersion& version_of, const StageRun& run,
                              bool fresh, std::ostream& log);

}  // namespace fdcosim::launcher
