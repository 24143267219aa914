// The stages of a case run by the launcher: each stage's solver alone
// (supervise_run with the stage's plan), through the stage cache.
#pragma once

#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/launcher/case_overrides.hpp"
#include "fdcosim/launcher/commands.hpp"
#include "fdcosim/launcher/stage_pipeline.hpp"

namespace fdcosim::launcher {

/// Runs or reuses every stage of `plans` in order (stage_pipeline.hpp), in
/// the cache of options.stage_cache (default StageCache::default_root()),
/// asking each stage's solver of options.bin_dir for the stage's version.
PreparedStages run_stages(const RunOptions& options, const ResolvedCase& resolved, const casefile::CaseFile& file,
                          const std::vector<StagePlan>& plans);

}  // namespace fdcosim::launcher
