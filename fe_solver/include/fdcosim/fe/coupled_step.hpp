// One coupling step of the FE participant without its messages, and the
// state the coupled loop carries from step to step. run_coupled
// (coupled_run.cpp) calls these between its sends and receives; a
// checkpoint keeps CoupledLoopState (coupled_checkpoint.hpp); the tests
// drive the loop's own arithmetic through them.
//
// Coupling step n, t = t_n, with f_int(u_n) pending from step n - 1:
//   positions(n) sent -> complete_coupling_state(n) -> forces(n) received
//   -> advance_coupling_step(n): subcycles substeps, the last one leaving
//      f_int(u_{n+1}) to step n + 1 (it overlaps the soil's step).
#pragma once

#include <fdcosim/fe/pipe_simulation.hpp>
#include <fdcosim/fe/run_recorder.hpp>

#include <cstdint>
#include <vector>

namespace fdcosim::fe {

struct CoupledLoopState {
  /// The soil's interface forces (3 per interface node) summed over the
  /// second half of the hold before the pull ([fe.pull] start_time), and
  /// their mean once written: the initial pressures of paper Table 3.
  std::vector<double> initial_forces;
  std::uint64_t n_initial = 0;  // steps summed into initial_forces
  bool initial_written = false;
  /// The pull force of the last completed state, for the coupler's monitor:
  /// positions(n) leave before f_int(u_n), hence the reaction at t_n, exists.
  double monitor_pull_force = 0.0;

  /// The state at step 0 of a pipe with `n_interface_nodes` interface nodes.
  static CoupledLoopState fresh(std::size_t n_interface_nodes) {
    CoupledLoopState state;
    state.initial_forces.assign(3 * n_interface_nodes, 0.0);
    return state;
  }
};

/// After positions(n) have left: f_int(u_n), the recorder's sample of t_n
/// (from n = 1 on) and the pull force of t_n for the next monitor.
void complete_coupling_state(PipeSimulation& simulation, RunRecorder& recorder, CoupledLoopState& loop,
                             std::uint64_t n);

/// With the soil's forces of step n (3 per interface node) at t = t_n: the
/// initial forces' average over the hold, then `subcycles` substeps of
/// dt / subcycles holding the forces, the last leaving f_int(u_{n+1})
/// pending. True when the stable step shrank (the coupler must be told).
bool advance_coupling_step(PipeSimulation& simulation, RunRecorder& recorder, CoupledLoopState& loop,
                           const double* forces, std::uint64_t n, double t, double dt, std::uint32_t subcycles);

}  // namespace fdcosim::fe
