// Records a run into a ResultsWriter: time-series samples at a fixed
// simulated-time interval, a profile snapshot each time the leading-end
// displacement first reaches one of [fe.output] profiles_at, and a final
// snapshot, and at the end the run's pull-out numbers (pullout_summary.hpp).
// Shared by the standalone and the coupled runs.
#pragma once

#include <fdcosim/fe/pipe_simulation.hpp>
#include <fdcosim/fe/pullout_summary.hpp>
#include <fdcosim/fe/results_writer.hpp>

namespace fdcosim::fe {

class RunRecorder {
 public:
  /// Writes the run's set-up as /run attributes, unless the writer
  /// continues a file (which has them from the run's start).
  RunRecorder(PipeSimulation& simulation, ResultsWriter& writer, double sample_interval);

  /// Call after every step (or coupling step).
  void record();
  /// The soil's interface nodal forces before the pull (coupled runs): the
  /// initial pressures of the summary.
  void set_initial_interface_forces(const std::vector<double>& forces);
  /// The last sample, a snapshot labelled `label` and the summary; flushes
  /// the file.
  /// Warns (stdout) if the run was mass-scaled and its energy ratio passed
  /// quasi_static_energy_ratio, unless it `relaxed` to a static state (which
  /// does not depend on the mass).
  void finish(const std::string& label, bool relaxed = false);

  /// The largest kinetic-to-internal energy ratio of the samples taken once
  /// a tenth of the loading is applied (before, the internal energy is near
  /// zero and the ratio means nothing), and when: the quasi-static check of
  /// a mass-scaled run. 0 before such a sample.
  double largest_energy_ratio() const { return largest_energy_ratio_; }
  double largest_energy_ratio_time() const { return largest_energy_ratio_time_; }

  /// What the recorder has done so far: when the next sample is due, the
  /// profiles not reached yet, the energy ratio's largest and the summary's
  /// observations (a checkpoint keeps it; the samples and snapshots already
  /// written are in the results file).
  struct State {
    double sample_interval = 0.0, next_sample_time = 0.0;
    std::vector<double> pending_profiles;
    double largest_energy_ratio = 0.0, largest_energy_ratio_time = 0.0;
    PullOutSummary::State summary;
  };
  State state() const {
    return {sample_interval_, next_sample_time_, pending_profiles_, largest_energy_ratio_, largest_energy_ratio_time_,
            summary_.state()};
  }
  void restore(const State& state);

  /// Above this ratio a mass-scaled run is not quasi-static: the inertia it
  /// added carries a force comparable with the load.
  static constexpr double quasi_static_energy_ratio = 0.05;

 private:
  void sample();
  void snapshot(const std::string& label);

  PipeSimulation& simulation_;
  ResultsWriter& writer_;
  double sample_interval_;
  double next_sample_time_ = 0.0;
  PullOutSummary summary_;
  std::vector<double> pending_profiles_;  // displacements not reached yet, ascending
  double largest_energy_ratio_ = 0.0, largest_energy_ratio_time_ = 0.0;
};

}  // namespace fdcosim::fe
