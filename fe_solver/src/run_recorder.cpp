#include <fdcosim/fe/run_recorder.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

namespace fdcosim::fe {

RunRecorder::RunRecorder(PipeSimulation& simulation, ResultsWriter& writer, double sample_interval)
    : simulation_(simulation),
      writer_(writer),
      sample_interval_(sample_interval),
      summary_(simulation.model(), simulation.settings().asce),
      pending_profiles_(simulation.settings().output.profiles_at) {
  std::sort(pending_profiles_.begin(), pending_profiles_.end());
  // A resumed run's stable step may have changed since: the file keeps the
  // values of the start.
  if (writer.continues_file()) return;
  const FeSettings& s = simulation.settings();
  writer.run_attribute("material", s.material->describe());
  writer.run_attribute("kinematics", s.kinematics == Kinematics::finite_strain ? "finite_strain" : "small_strain");
  writer.run_attribute("density", s.density);
  writer.run_attribute("mass_scaling", s.mass_scaling);
  writer.run_attribute("damping_ratio", s.damping.ratio);
  writer.run_attribute("damping_coefficient", simulation.solver().damping_coefficient());
  writer.run_attribute("local_damping", simulation.solver().local_damping());
  writer.run_attribute("leading_end", to_string(s.leading_end));
  writer.run_attribute("trailing_end", to_string(s.trailing_end));
  writer.run_attribute("gauge_position", s.pipe.length - s.output.gauge_distance);
  writer.run_attribute("stable_step", simulation.last_stable_step());
  writer.run_attribute("stable_step_basis", to_string(s.timestep.basis));
  writer.run_attribute("axial_shear", s.loads.axial_shear);
  writer.run_attribute("youngs_modulus", s.material->initial_youngs_modulus());
  writer.run_attribute("pull_speed", s.pull.speed);
}

void RunRecorder::restore(const State& state) {
  sample_interval_ = state.sample_interval;
  next_sample_time_ = state.next_sample_time;
  pending_profiles_ = state.pending_profiles;
  largest_energy_ratio_ = state.largest_energy_ratio;
  largest_energy_ratio_time_ = state.largest_energy_ratio_time;
  summary_.restore(state.summary);
}

void RunRecorder::sample() {
  const ExplicitSolver& solver = simulation_.solver();
  const EnergyBalance& energies = solver.energies();
  writer_.add_sample({solver.time(), simulation_.leading_end_displacement(), simulation_.pull_force(),
                      simulation_.gauge_strain(), energies.kinetic, energies.internal,
                      simulation_.relative_out_of_balance(), solver.time_step(),
                      energies.applied_work - energies.load_work, energies.load_work, energies.damping_loss});
  summary_.observe_sample(solver.time(), simulation_.leading_end_displacement(), simulation_.pull_force(),
                          simulation_.gauge_strain());
  if (simulation_.loading().applied_fraction(solver.time()) < 0.1 || !(energies.internal > 0.0)) return;
  const double ratio = energies.kinetic / energies.internal;
  if (ratio > largest_energy_ratio_) {
    largest_energy_ratio_ = ratio;
    largest_energy_ratio_time_ = solver.time();
  }
}

void RunRecorder::record() {
  const double time = simulation_.solver().time();
  if (time >= next_sample_time_) {
    sample();
    next_sample_time_ = time + sample_interval_;
  }
  const double displacement = simulation_.leading_end_displacement();
  while (!pending_profiles_.empty() && displacement >= pending_profiles_.front() - 1e-12) {
    std::ostringstream label;
    label << "leading-end displacement " << pending_profiles_.front() << " m";
    snapshot(label.str());
    pending_profiles_.erase(pending_profiles_.begin());
  }
}

void RunRecorder::finish(const std::string& label, bool relaxed) {
  sample();
  const double scaling = simulation_.settings().mass_scaling;
  if (scaling > 1.0 && !relaxed && largest_energy_ratio_ > quasi_static_energy_ratio)
    std::cout << "fdcosim-fe: warning: fe.mass_scaling = " << scaling << ": the kinetic energy reached "
              << 100.0 * largest_energy_ratio_ << " % of the internal energy (t = " << largest_energy_ratio_time_
              << " s; above " << 100.0 * quasi_static_energy_ratio
              << " %): the scaled inertia is not small against the load, the run is not quasi-static; lower "
                 "fe.mass_scaling"
              << std::endl;
  writer_.run_attribute("largest_kinetic_to_internal_energy_ratio", largest_energy_ratio_);
  writer_.run_attribute("largest_kinetic_to_internal_energy_ratio_time", largest_energy_ratio_time_);
  writer_.run_attribute("quasi_static_energy_ratio", quasi_static_energy_ratio);
  writer_.run_attribute("initial_energy", simulation_.solver().energies().initial);  // kinetic + internal at t = 0
  snapshot(label);
  writer_.write_summary(summary_.to_json());
  writer_.flush();
}

void RunRecorder::snapshot(const std::string& label) {
  const double displacement = simulation_.leading_end_displacement();
  const std::vector<double>& u = simulation_.solver().displacement();
  summary_.observe_profile(writer_.add_snapshot(label, simulation_.solver().time(), displacement, u), displacement, u);
}

void RunRecorder::set_initial_interface_forces(const std::vector<double>& forces) {
  writer_.write_initial_interface_forces(forces);
  summary_.set_initial_interface_forces(forces);
}

}  // namespace fdcosim::fe
