#include <fdcosim/fe/run_recorder.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fdcosim::fe {

RunRecorder::RunRecorder(PipeSimulation& simulation, ResultsWriter& writer, double sample_interval)
    : simulation_(simulation),
      writer_(writer),
      sample_interval_(sample_interval),
      pending_profiles_(simulation.settings().output.profiles_at) {
  std::sort(pending_profiles_.begin(), pending_profiles_.end());
  const FeSettings& s = simulation.settings();
  writer.run_attribute("material", s.material->describe());
  writer.run_attribute("kinematics", s.kinematics == Kinematics::finite_strain ? "finite_strain" : "small_strain");
  writer.run_attribute("density", s.density);
  writer.run_attribute("damping_ratio", s.damping.ratio);
  writer.run_attribute("damping_coefficient", simulation.solver().damping_coefficient());
  writer.run_attribute("local_damping", simulation.solver().local_damping());
  writer.run_attribute("leading_end", to_string(s.leading_end));
  writer.run_attribute("trailing_end", to_string(s.trailing_end));
  writer.run_attribute("gauge_position", s.pipe.length - s.output.gauge_distance);
  writer.run_attribute("stable_step_bound", simulation.last_stable_step_bound());
  writer.run_attribute("axial_shear", s.loads.axial_shear);
  writer.run_attribute("youngs_modulus", s.material->initial_youngs_modulus());
  writer.run_attribute("pull_speed", s.pull.speed);
}

void RunRecorder::sample() {
  const ExplicitSolver& solver = simulation_.solver();
  writer_.add_sample({solver.time(), simulation_.leading_end_displacement(), simulation_.pull_force(),
                      simulation_.gauge_strain(), solver.energies().kinetic, simulation_.relative_out_of_balance(),
                      solver.time_step()});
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
    writer_.add_snapshot(label.str(), time, displacement, simulation_.solver().displacement());
    pending_profiles_.erase(pending_profiles_.begin());
  }
}

void RunRecorder::finish(const std::string& label) {
  sample();
  writer_.add_snapshot(label, simulation_.solver().time(), simulation_.leading_end_displacement(),
                       simulation_.solver().displacement());
  writer_.flush();
}

std::string progress_line(std::size_t step, std::size_t n_steps, double time, double end_time,
                          double pull_displacement, double pull_force) {
  std::ostringstream out;
  out << "@progress step=" << step << " n_steps=" << n_steps << " time=" << time << " end_time=" << end_time
      << " pull_displacement=" << pull_displacement << " pull_force=" << pull_force;
  return out.str();
}

}  // namespace fdcosim::fe
