#include <fdcosim/fe/coupled_step.hpp>

namespace fdcosim::fe {

void complete_coupling_state(PipeSimulation& simulation, RunRecorder& recorder, CoupledLoopState& loop,
                             std::uint64_t n) {
  // f_int(u_n), the costly half of the step, while the soil computes its
  // step n against these positions: the forces it returns are the serial
  // scheme's, so the overlap changes no number (coupler/README.md).
  simulation.complete_step();
  if (n > 0) recorder.record();
  loop.monitor_pull_force = simulation.pull_force();
}

bool advance_coupling_step(PipeSimulation& simulation, RunRecorder& recorder, CoupledLoopState& loop,
                           const double* forces, std::uint64_t n, double t, double dt, std::uint32_t subcycles) {
  // The soil load before the pull (Table 3): the mean nodal force over the
  // second half of the hold [fe.pull] start_time, once the soil has settled
  // on the deformable pipe; the first step's forces when there is no hold.
  const double pull_start = simulation.settings().pull.start_time;
  if (!loop.initial_written && (pull_start > 0.0 ? t >= 0.5 * pull_start : n == 0)) {
    for (std::size_t k = 0; k < loop.initial_forces.size(); ++k) loop.initial_forces[k] += forces[k];
    ++loop.n_initial;
  }
  if (!loop.initial_written && t + dt >= pull_start) {
    for (double& f : loop.initial_forces) f /= double(loop.n_initial);
    recorder.set_initial_interface_forces(loop.initial_forces);
    loop.initial_written = true;
  }
  simulation.set_time_step(dt / subcycles);
  bool shrank = false;
  // The last substep leaves f_int(u_{n+1}) to the next step, after the
  // positions are sent.
  for (std::uint32_t k = 0; k < subcycles; ++k)
    shrank |= simulation.advance(forces, /*defer_internal_force=*/k + 1 == subcycles);
  return shrank;
}

}  // namespace fdcosim::fe
