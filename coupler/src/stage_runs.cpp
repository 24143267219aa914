#include "fdcosim/launcher/stage_runs.hpp"

#include <iostream>

#include "fdcosim/launcher/programs.hpp"
#include "fdcosim/launcher/stage_cache.hpp"
#include "fdcosim/launcher/supervisor.hpp"

namespace fdcosim::launcher {

PreparedStages run_stages(const RunOptions& options, const ResolvedCase& resolved, const casefile::CaseFile& file,
                          const std::vector<StagePlan>& plans) {
  const StageCache cache(options.stage_cache ? *options.stage_cache : StageCache::default_root());
  const auto version_of = [&](const StagePlan& plan) {
    return declared_stage_version(program_path(options.bin_dir, "fdcosim-" + plan.solver), plan.name);
  };
  const auto run_stage = [&](const StagePlan& plan, const std::vector<std::string>& earlier,
                             const std::filesystem::path& folder) {
    RunPlan stage_run;
    stage_run.stage = plan.name;
    stage_run.stage_solver = plan.solver == "fe" ? protocol::Role::fe : protocol::Role::dem;
    stage_run.out = folder;
    stage_run.solver_args = earlier;
    return supervise_run(options, resolved, stage_run).status;
  };
  return prepare_stages(file, plans, cache, version_of, run_stage, options.fresh_stages, std::cout);
}

}  // namespace fdcosim::launcher
