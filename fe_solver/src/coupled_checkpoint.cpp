#include <fdcosim/common/durable_file.hpp>
#include <fdcosim/common/hdf5_file.hpp>
#include <fdcosim/fe/coupled_checkpoint.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace fdcosim::fe {
namespace {

using common::Hdf5File;

std::string exact(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// What a state fits, as texts compared exactly: a part of another case (mesh,
// material, damping) would restore arrays of the right size that mean
// something else.
std::vector<std::pair<std::string, std::string>> model_facts(const PipeSimulation& simulation) {
  const PipeModel& model = simulation.model();
  const FeSettings& settings = simulation.settings();
  const ExplicitSolver& solver = simulation.solver();
  return {{"n_nodes", std::to_string(model.n_nodes)},
          {"n_elements", std::to_string(model.n_elements)},
          {"nodes_per_element", std::to_string(model.nodes_per_element)},
          {"n_interface_nodes", std::to_string(model.interface.nodes.size())},
          {"incompatible_modes", model.enhanced_gradients.empty() ? "no" : "yes"},
          {"material", settings.material->describe()},
          {"kinematics", settings.kinematics == Kinematics::finite_strain ? "finite_strain" : "small_strain"},
          {"inertial_density", exact(settings.inertial_density())},
          {"damping_coefficient", exact(solver.damping_coefficient())},
          {"local_damping", exact(solver.local_damping())}};
}

std::int64_t flag(bool value) { return value ? 1 : 0; }

void write_energies(Hdf5File& file, const std::string& group, const EnergyBalance& e) {
  file.set_attribute(group, "kinetic", e.kinetic);
  file.set_attribute(group, "internal", e.internal);
  file.set_attribute(group, "applied_work", e.applied_work);
  file.set_attribute(group, "load_work", e.load_work);
  file.set_attribute(group, "damping_loss", e.damping_loss);
  file.set_attribute(group, "initial", e.initial);
}

EnergyBalance read_energies(const Hdf5File& file, const std::string& group) {
  EnergyBalance e;
  e.kinetic = file.attribute_double(group, "kinetic");
  e.internal = file.attribute_double(group, "internal");
  e.applied_work = file.attribute_double(group, "applied_work");
  e.load_work = file.attribute_double(group, "load_work");
  e.damping_loss = file.attribute_double(group, "damping_loss");
  e.initial = file.attribute_double(group, "initial");
  return e;
}

// The arrays of the solver's state by name (datasets under /solver), for
// writing and reading alike.
template <typename SolverState>
auto solver_arrays(SolverState& s) {
  auto arrays = s.arrays();
  arrays.insert(arrays.end(), {{"internal/history", &s.internal.history},
                               {"internal/mode_amplitudes", &s.internal.mode_amplitudes},
                               {"internal/mode_residuals", &s.internal.mode_residuals},
                               {"internal/last_displacement", &s.internal.last_displacement}});
  return arrays;
}

void write_simulation(Hdf5File& file, const PipeSimulation::State& state) {
  const ExplicitSolver::State& s = state.solver;
  for (const auto& [name, values] : solver_arrays(s)) file.write(std::string("/solver/") + name, *values);
  file.set_attribute("/solver", "time_step", s.time_step);
  file.set_attribute("/solver", "previous_half_step", s.previous_half_step);
  file.set_attribute("/solver", "time", s.time);
  file.set_attribute("/solver", "stable_step", s.stable_step);
  file.set_attribute("/solver", "stable_step_name", s.stable_step_name);
  file.set_attribute("/solver", "stable_step_evaluated_at", s.stable_step_evaluated_at);
  file.set_attribute("/solver", "step_count", s.step_count);
  file.set_attribute("/solver", "started", flag(s.started));
  file.set_attribute("/solver", "internal_force_pending", flag(s.internal_force_pending));
  file.set_attribute("/solver", "absolute_work", s.absolute_work);
  file.set_attribute("/solver", "half_step_kinetic", s.half_step_kinetic);
  write_energies(file, "/solver/energies", s.energies);
  file.set_attribute("/simulation", "last_stable_step", state.last_stable_step);
  file.set_attribute("/simulation", "announced_stable_step", state.announced_stable_step);
}

PipeSimulation::State read_simulation(const Hdf5File& file) {
  PipeSimulation::State state;
  ExplicitSolver::State& s = state.solver;
  for (const auto& [name, values] : solver_arrays(s)) *values = file.read_doubles(std::string("/solver/") + name);
  s.time_step = file.attribute_double("/solver", "time_step");
  s.previous_half_step = file.attribute_double("/solver", "previous_half_step");
  s.time = file.attribute_double("/solver", "time");
  s.stable_step = file.attribute_double("/solver", "stable_step");
  s.stable_step_name = file.attribute_text("/solver", "stable_step_name");
  s.stable_step_evaluated_at = file.attribute_uint64("/solver", "stable_step_evaluated_at");
  s.step_count = file.attribute_uint64("/solver", "step_count");
  s.started = file.attribute_int64("/solver", "started") != 0;
  s.internal_force_pending = file.attribute_int64("/solver", "internal_force_pending") != 0;
  s.absolute_work = file.attribute_double("/solver", "absolute_work");
  s.half_step_kinetic = file.attribute_double("/solver", "half_step_kinetic");
  s.energies = read_energies(file, "/solver/energies");
  state.last_stable_step = file.attribute_double("/simulation", "last_stable_step");
  state.announced_stable_step = file.attribute_double("/simulation", "announced_stable_step");
  return state;
}

void write_loop(Hdf5File& file, const CoupledLoopState& loop) {
  file.write("/loop/initial_forces", loop.initial_forces);
  file.set_attribute("/loop", "n_initial", loop.n_initial);
  file.set_attribute("/loop", "initial_written", flag(loop.initial_written));
  file.set_attribute("/loop", "monitor_pull_force", loop.monitor_pull_force);
}

CoupledLoopState read_loop(const Hdf5File& file) {
  CoupledLoopState loop;
  loop.initial_forces = file.read_doubles("/loop/initial_forces");
  loop.n_initial = file.attribute_uint64("/loop", "n_initial");
  loop.initial_written = file.attribute_int64("/loop", "initial_written") != 0;
  loop.monitor_pull_force = file.attribute_double("/loop", "monitor_pull_force");
  return loop;
}

void write_recorder(Hdf5File& file, const RunRecorder::State& r) {
  file.set_attribute("/recorder", "sample_interval", r.sample_interval);
  file.set_attribute("/recorder", "next_sample_time", r.next_sample_time);
  file.set_attribute("/recorder", "largest_energy_ratio", r.largest_energy_ratio);
  file.set_attribute("/recorder", "largest_energy_ratio_time", r.largest_energy_ratio_time);
  file.write("/recorder/pending_profiles", r.pending_profiles);
  const PullOutSummary::State& s = r.summary;
  const std::string group = "/recorder/summary";
  file.set_attribute(group, "n_samples", s.n_samples);
  file.set_attribute(group, "peak_time", s.peak_time);
  file.set_attribute(group, "peak_force", s.peak_force);
  file.set_attribute(group, "peak_displacement", s.peak_displacement);
  file.set_attribute(group, "peak_strain", s.peak_strain);
  file.set_attribute(group, "final_displacement", s.final_displacement);
  file.write(group + "/initial_forces", s.initial_forces);
  file.set_attribute(group, "has_strain_profile", flag(s.strain_profile.has_value()));
  if (s.strain_profile) {
    const std::string profile = group + "/strain_profile";
    file.set_attribute(profile, "profile", s.strain_profile->profile);
    file.set_attribute(profile, "leading_end_displacement", s.strain_profile->leading_end_displacement);
    file.set_attribute(profile, "front_strain", s.strain_profile->strain.front_strain);
    file.set_attribute(profile, "mid_strain", s.strain_profile->strain.mid_strain);
    file.set_attribute(profile, "ratio", s.strain_profile->strain.ratio);
  }
}

RunRecorder::State read_recorder(const Hdf5File& file) {
  RunRecorder::State r;
  r.sample_interval = file.attribute_double("/recorder", "sample_interval");
  r.next_sample_time = file.attribute_double("/recorder", "next_sample_time");
  r.largest_energy_ratio = file.attribute_double("/recorder", "largest_energy_ratio");
  r.largest_energy_ratio_time = file.attribute_double("/recorder", "largest_energy_ratio_time");
  r.pending_profiles = file.read_doubles("/recorder/pending_profiles");
  PullOutSummary::State& s = r.summary;
  const std::string group = "/recorder/summary";
  s.n_samples = file.attribute_uint64(group, "n_samples");
  s.peak_time = file.attribute_double(group, "peak_time");
  s.peak_force = file.attribute_double(group, "peak_force");
  s.peak_displacement = file.attribute_double(group, "peak_displacement");
  s.peak_strain = file.attribute_double(group, "peak_strain");
  s.final_displacement = file.attribute_double(group, "final_displacement");
  s.initial_forces = file.read_doubles(group + "/initial_forces");
  if (file.attribute_int64(group, "has_strain_profile") != 0) {
    const std::string profile = group + "/strain_profile";
    PullOutSummary::StrainProfile p;
    p.profile = file.attribute_text(profile, "profile");
    p.leading_end_displacement = file.attribute_double(profile, "leading_end_displacement");
    p.strain.front_strain = file.attribute_double(profile, "front_strain");
    p.strain.mid_strain = file.attribute_double(profile, "mid_strain");
    p.strain.ratio = file.attribute_double(profile, "ratio");
    s.strain_profile = p;
  }
  return r;
}

void check_format(const Hdf5File& file) {
  const std::int64_t format = file.has_attribute("/", "format") ? file.attribute_int64("/", "format") : -1;
  if (format != checkpoint_format)
    throw std::runtime_error(file.path().string() + ": FE checkpoint part of format " +
                             (format < 0 ? std::string("(none)") : std::to_string(format)) + ", expected format " +
                             std::to_string(checkpoint_format) + " (written by another version of fdcosim-fe)");
}

// The part's file, open for reading, checked against the format, the step
// and time of the resume, and the model.
void check_part(const Hdf5File& file, std::uint64_t step, double time, const PipeSimulation& simulation) {
  const std::string name = file.path().string();
  check_format(file);
  const std::uint64_t stored_step = file.attribute_uint64("/", "step");
  const double stored_time = file.attribute_double("/", "time");
  if (stored_step != step || stored_time != time)
    throw std::runtime_error(name + ": FE checkpoint part of step " + std::to_string(stored_step) + " (t = " +
                             exact(stored_time) + " s), expected step " + std::to_string(step) + " (t = " +
                             exact(time) + " s, the coupler's resume point)");
  for (const auto& [key, expected] : model_facts(simulation)) {
    const std::string found = file.attribute_text("/model", key);
    if (found != expected)
      throw std::runtime_error(name + ": FE checkpoint part of another model: " + key + " is " + found +
                               " in the checkpoint, " + expected + " in this case");
  }
}

// Runs `read` on the part's file, opened for reading, turning the failures
// of the file and of the sizes of its arrays into errors naming it.
template <typename Read>
void read_part(const std::filesystem::path& state_file, Read read) {
  try {
    const Hdf5File file(state_file, Hdf5File::Mode::read);
    read(file);
  } catch (const common::Hdf5Error& error) {
    throw std::runtime_error("FE checkpoint part " + state_file.string() +
                             " cannot be read (truncated, or not written by fdcosim-fe): " + error.what());
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error(state_file.string() + ": FE checkpoint part does not fit the model: " + error.what());
  }
}

}  // namespace

std::vector<std::filesystem::path> write_coupled_checkpoint(const std::filesystem::path& directory, std::uint64_t step,
                                                            double time, const PipeSimulation& simulation,
                                                            const CoupledLoopState& loop, const RunRecorder& recorder,
                                                            ResultsWriter& writer) {
  // The results as they stand at the start of the step: what a resumed run
  // continues.
  writer.flush();
  const std::filesystem::path results_copy = directory / checkpoint_results_file_name;
  common::copy_file_atomically(writer.h5_path(), results_copy);

  const std::filesystem::path state_file = directory / checkpoint_state_file_name;
  const std::filesystem::path partial = common::partial_path(state_file);
  errno = 0;
  try {
    Hdf5File file(partial, Hdf5File::Mode::create);
    file.set_attribute("/", "format", checkpoint_format);
    file.set_attribute("/", "step", step);
    file.set_attribute("/", "time", time);
    file.set_attribute("/", "results_file", std::string(checkpoint_results_file_name));
    for (const auto& [key, value] : model_facts(simulation)) file.set_attribute("/model", key, value);
    write_simulation(file, simulation.state());
    write_loop(file, loop);
    write_recorder(file, recorder.state());
    file.write("/results/snapshot_times", writer.state().snapshot_times);
    file.flush();
  } catch (const common::Hdf5Error& error) {
    const int reason = errno;
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw std::runtime_error("cannot write the FE checkpoint part " + state_file.string() + ": " + error.what() +
                             (reason ? std::string(" (") + std::strerror(reason) + ")" : std::string()));
  }
  common::commit_file(partial, state_file);
  return {state_file, results_copy};
}

ResultsWriter::State read_checkpoint_results_state(const std::filesystem::path& state_file) {
  ResultsWriter::State state;
  read_part(state_file, [&](const Hdf5File& file) {
    check_format(file);
    state.snapshot_times = file.read_doubles("/results/snapshot_times");
  });
  return state;
}

void restore_results_file(const std::filesystem::path& state_file, const std::filesystem::path& results_directory) {
  std::filesystem::create_directories(results_directory);
  common::copy_file_atomically(state_file.parent_path() / checkpoint_results_file_name,
                               results_directory / checkpoint_results_file_name);
}

void read_coupled_checkpoint(const std::filesystem::path& state_file, std::uint64_t step, double time,
                             PipeSimulation& simulation, CoupledLoopState& loop, RunRecorder& recorder) {
  read_part(state_file, [&](const Hdf5File& file) {
    check_part(file, step, time, simulation);
    CoupledLoopState stored_loop = read_loop(file);
    const std::size_t n_forces = 3 * simulation.model().interface.nodes.size();
    if (stored_loop.initial_forces.size() != n_forces)
      throw std::runtime_error(state_file.string() + ": /loop/initial_forces has " +
                               std::to_string(stored_loop.initial_forces.size()) + " values, expected " +
                               std::to_string(n_forces) + " (3 per interface node)");
    simulation.restore(read_simulation(file));
    recorder.restore(read_recorder(file));
    loop = std::move(stored_loop);
  });
}

}  // namespace fdcosim::fe
