#include <fdcosim/fe/pipe_simulation.hpp>
#include <fdcosim/fe/step_benchmark.hpp>

#include <chrono>
#include <ctime>
#include <sstream>

namespace fdcosim::fe {

std::string StepBenchmark::line() const {
  std::ostringstream out;
  out << "fdcosim-fe bench: elements=" << n_elements << " nodes=" << n_nodes << " dofs=" << n_dofs
      << " material=" << material << " steps=" << steps << " wall_ms=" << wall_ms << " step_ms=" << step_ms << " dt_bound=" << dt_bound
      << " dt_critical=" << dt_critical;
  return out.str();
}

StepBenchmark run_step_benchmark(FeSettings settings, std::size_t steps) {
  PipeSimulation simulation(std::move(settings));
  StepBenchmark result;
  result.n_elements = simulation.model().n_elements;
  result.n_nodes = simulation.model().n_nodes;
  result.n_dofs = simulation.model().n_dofs();
  result.material = simulation.settings().material->name();
  result.steps = steps;
  result.dt_bound = simulation.stable_step_bound();
  result.dt_critical = simulation.critical_step();
  for (int warm_up = 0; warm_up < 20; ++warm_up) simulation.advance();
  // CPU time of this thread (the machine may be shared) and wall time.
  timespec cpu_start{}, cpu_end{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu_start);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t s = 0; s < steps; ++s) simulation.advance();
  const std::chrono::duration<double, std::milli> elapsed = std::chrono::steady_clock::now() - start;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu_end);
  const double cpu_ms = 1e3 * double(cpu_end.tv_sec - cpu_start.tv_sec) + 1e-6 * double(cpu_end.tv_nsec - cpu_start.tv_nsec);
  result.step_ms = cpu_ms / double(steps);
  result.wall_ms = elapsed.count() / double(steps);
  return result;
}

}  // namespace fdcosim::fe
