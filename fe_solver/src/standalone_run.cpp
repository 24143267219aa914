#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/fe_runs.hpp>
#include <fdcosim/fe/run_recorder.hpp>
#include <fdcosim/protocol/progress_line.hpp>

#include <chrono>
#include <cmath>
#include <iostream>

namespace fdcosim::fe {
namespace {

// Simulated time of a standalone run when [fe.run] duration is 0: the
// loading history plus 20 / c, in which the slowest (reference) mode's
// amplitude falls by exp(-10).
double automatic_duration(const FeSettings& s, double damping) {
  double loading = s.loads.ramp_time;
  if (s.leading_end == EndSupport::pulled) loading = std::max(loading, s.pull.end_time());
  return loading + (damping > 0.0 ? 20.0 / damping : 0.1);
}

}  // namespace

int run_standalone(const std::filesystem::path& case_path, const std::filesystem::path& output_dir) {
  const casefile::CaseFile file = casefile::CaseFile::load(case_path);
  PipeSimulation simulation(read_fe_settings(file.root().section("fe")));
  const FeSettings& s = simulation.settings();
  const double c = simulation.solver().damping_coefficient();
  const double duration = s.run.duration > 0.0 ? s.run.duration : automatic_duration(s, c);
  const double dt = simulation.time_step();
  const auto n_steps = std::size_t(std::ceil(duration / dt));
  const double interval = s.output.series_interval > 0.0 ? s.output.series_interval : duration / 2000.0;

  ResultsWriter writer(output_dir, simulation.model());
  writer.run_attribute("mode", "standalone");
  writer.run_attribute("case", file.file().string());
  RunRecorder recorder(simulation, writer, interval);
  std::cout << "fdcosim-fe: " << simulation.model().n_elements << " elements, " << simulation.model().n_nodes
            << " nodes, " << s.material->describe() << ", c = " << c << " 1/s, dt = " << dt
            << " s (stable step " << simulation.last_stable_step() << " s on basis "
            << to_string(s.timestep.basis) << "), up to " << n_steps
            << " steps (" << duration << " s)" << std::endl;

  auto last_report = std::chrono::steady_clock::now();
  std::string outcome = "end of run";
  for (std::size_t step = 0; simulation.solver().time() < duration; ++step) {
    if (simulation.advance())
      std::cout << "fdcosim-fe: stable step shrank: dt lowered to " << simulation.time_step() << " s" << std::endl;
    recorder.record();
    const double t = simulation.solver().time();
    if (s.run.relaxed_tolerance > 0.0 && simulation.loading().loading_complete(t) &&
        simulation.relative_out_of_balance() < s.run.relaxed_tolerance) {
      outcome = "relaxed";
      break;
    }
    if (std::chrono::steady_clock::now() - last_report > std::chrono::seconds(1)) {
      last_report = std::chrono::steady_clock::now();
      // Named as the coupler names the FE's monitor frame: the leading-end
      // displacement in mm, the pull force in N (progress_line.hpp).
      std::cout << protocol::progress_line(step, n_steps, t, duration,
                                           {{"pull_mm", 1e3 * simulation.leading_end_displacement()},
                                            {"pull_force_n", simulation.pull_force()}})
                << std::endl;
    }
  }
  recorder.finish(outcome, outcome == "relaxed");
  std::cout << "fdcosim-fe: " << outcome << " at t = " << simulation.solver().time() << " s after "
            << simulation.solver().step_count() << " steps: pull force " << simulation.pull_force()
            << " N, leading-end displacement " << simulation.leading_end_displacement() << " m, gauge strain "
            << simulation.gauge_strain() << "; kinetic energy at most " << 100.0 * recorder.largest_energy_ratio()
            << " % of the internal energy; results in " << writer.h5_path().string() << std::endl;
  return 0;
}

}  // namespace fdcosim::fe
