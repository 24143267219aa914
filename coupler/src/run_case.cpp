#include <signal.h>

#include <chrono>
#include <iostream>
#include <sstream>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/launcher/case_check.hpp"
#include "fdcosim/launcher/commands.hpp"
#include "fdcosim/launcher/ensemble.hpp"
#include "fdcosim/launcher/programs.hpp"
#include "fdcosim/coupler/settings.hpp"
#include "fdcosim/launcher/report.hpp"
#include "fdcosim/launcher/resume.hpp"
#include "fdcosim/launcher/stage_runs.hpp"
#include "fdcosim/launcher/supervisor.hpp"

namespace fdcosim::launcher {

int run_case(const RunOptions& options) {
  ::signal(SIGPIPE, SIG_IGN);
  const auto begin = std::chrono::steady_clock::now();
  const ResolvedCase resolved(options.case_path, options.overrides);
  if (!options.overrides.empty()) {
    std::cout << "fdcosim: overrides applied: " << describe_overrides(options.overrides) << std::endl;
    // The case file was checked by whoever wrote it; an override was not:
    // check the case with it before anything starts.
    std::ostringstream check_output;
    if (check_resolved_case(resolved, options.bin_dir, check_output) != 0) {
      std::cerr << check_output.str()
                << "fdcosim: error: the case with its --set overrides is not valid; nothing was started" << std::endl;
      return 1;
    }
  }
  const casefile::CaseFile file = resolved.read();
  if (const auto ensemble = read_ensemble(file.root(), tools_dir(options.bin_dir), options.overrides)) {
    if (options.resume)
      throw std::runtime_error(std::string("the case runs over the packings of [ensemble] seeds: resume one of its "
                                           "runs, fdcosim run CASE --set ") +
                               ensemble_seed_key + "=S --resume OUT/seed-S");
    const std::filesystem::path out =
        options.out ? *options.out : coupler::read_case_settings(file.root()).output_dir;
    return run_ensemble(options, *ensemble, file, out,
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
  }
  // Read before anything starts: a bad [report] is refused now, not after the run.
  const std::optional<ReportCommand> report = read_report_command(file.root(), tools_dir(options.bin_dir));
  const std::vector<StagePlan> stages = read_stage_plans(file.root());
  check_dem_launch(file.root(), coupler::read_case_settings(file.root()), stages);
  RunPlan main_run;
  if (options.resume) {
    const std::filesystem::path results =
        options.out ? *options.out : coupler::read_case_settings(file.root()).output_dir;
    if (coupler::read_coupling_settings(file.root(), true).trace)
      throw std::runtime_error("[coupling] trace = true: a resumed run cannot continue its trace (a killed run's "
                               "trace.h5 may be torn); resume with --set coupling.trace=false");
    const coupler::ResumePoint point = choose_resume_point(results, resolved.file_for(results), std::cout);
    coupler::remove_checkpoints_after(point.folder.parent_path(), point.manifest.step);
    std::cout << "fdcosim: resuming from the checkpoint of step " << point.manifest.step << " (t = "
              << point.manifest.time << " s) in " << point.folder.string() << std::endl;
    main_run.resume_from = point.folder;
  }
  if (!stages.empty()) {
    const PreparedStages prepared = run_stages(options, resolved, file, stages);
    if (prepared.status != 0) return prepared.status;
    main_run.solver_args = prepared.solver_args;
    if (options.signal_received && options.signal_received->load()) return 130;
  }
  const RunOutcome outcome = supervise_run(options, resolved, main_run);
  if (outcome.status != 0) return outcome.status;
  if (!report) {
    std::cout << "fdcosim: the case has no [report] command: no report written" << std::endl;
    return 0;
  }
  const double wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return write_report(*report, {outcome.output_dir, outcome.case_name, wall_seconds});
}

}  // namespace fdcosim::launcher
