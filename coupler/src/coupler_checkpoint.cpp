#include "fdcosim/coupler/coupler_checkpoint.hpp"

#include "fdcosim/common/durable_file.hpp"
#include "fdcosim/common/hdf5_file.hpp"
#include "fdcosim/coupler/checkpoint_store.hpp"

namespace fdcosim::coupler {
namespace {

using common::Hdf5File;

void write_arrays(Hdf5File& file, const std::string& group, const std::map<std::uint64_t, std::vector<double>>& arrays) {
  file.ensure_group(group);
  for (const auto& [step, values] : arrays) file.write(group + "/" + std::to_string(step), values);
}

std::map<std::uint64_t, std::vector<double>> read_arrays(const Hdf5File& file, const std::string& group,
                                                         const std::vector<std::uint64_t>& steps) {
  std::map<std::uint64_t, std::vector<double>> arrays;
  for (std::uint64_t step : steps) arrays[step] = file.read_doubles(group + "/" + std::to_string(step));
  return arrays;
}

std::vector<std::uint64_t> steps_of(const std::map<std::uint64_t, std::vector<double>>& arrays) {
  std::vector<std::uint64_t> steps;
  for (const auto& entry : arrays) steps.push_back(entry.first);
  return steps;
}

}  // namespace

void write_coupler_checkpoint(const std::filesystem::path& path, const CouplerCheckpoint& state) {
  const std::filesystem::path partial = common::partial_path(path);
  try {
    Hdf5File file(partial, Hdf5File::Mode::create);
    file.ensure_group("coupler");
    file.set_attribute("coupler", "format", std::int64_t{checkpoint_format});
    file.set_attribute("coupler", "step", state.step);
    file.set_attribute("coupler", "time", state.time);
    file.set_attribute("coupler", "initial_dt", state.initial_dt);
    file.set_attribute("coupler", "initial_n_steps", state.initial_n_steps);
    file.set_attribute("coupler", "initial_subcycles", state.initial_subcycles);
    file.set_attribute("coupler", "fe_stable_dt", state.fe_stable_dt);
    file.set_attribute("coupler", "dem_stable_dt", state.dem_stable_dt);
    file.set_attribute("coupler", "scheme", state.scheme);
    std::vector<double> changes;
    for (const TraceDtChange& c : state.dt_changes)
      changes.insert(changes.end(), {static_cast<double>(c.effective_step), c.dt, static_cast<double>(c.n_steps),
                                     static_cast<double>(c.fe_subcycles)});
    file.write("coupler/dt_changes", changes, std::vector<std::size_t>{state.dt_changes.size(), 4});
    write_arrays(file, "coupler/fe_forces", state.fe_forces);
    write_arrays(file, "coupler/dem_positions", state.dem_positions);
    write_arrays(file, "coupler/dem_velocities", state.dem_velocities);
    file.write("coupler/fe_force_steps", steps_of(state.fe_forces));
    file.write("coupler/dem_position_steps", steps_of(state.dem_positions));
    file.write("coupler/previous_dem_forces", state.previous_dem_forces);
  } catch (const common::Hdf5Error& error) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw CheckpointError(std::string("cannot write the coupler's checkpoint: ") + error.what());
  }
  common::commit_file(partial, path);
}

CouplerCheckpoint read_coupler_checkpoint(const std::filesystem::path& path) {
  CouplerCheckpoint state;
  try {
    const Hdf5File file(path, Hdf5File::Mode::read);
    const std::int64_t format = file.attribute_int64("coupler", "format");
    if (format != checkpoint_format)
      throw CheckpointFormatError(path.string() + ": the coupler's checkpoint has format " + std::to_string(format) +
                                  ", this fdcosim reads format " + std::to_string(checkpoint_format));
    state.step = file.attribute_uint64("coupler", "step");
    state.time = file.attribute_double("coupler", "time");
    state.initial_dt = file.attribute_double("coupler", "initial_dt");
    state.initial_n_steps = file.attribute_uint64("coupler", "initial_n_steps");
    state.initial_subcycles = file.attribute_uint32("coupler", "initial_subcycles");
    state.fe_stable_dt = file.attribute_double("coupler", "fe_stable_dt");
    state.dem_stable_dt = file.attribute_double("coupler", "dem_stable_dt");
    state.scheme = file.attribute_text("coupler", "scheme");
    const std::vector<double> changes = file.read_doubles("coupler/dt_changes");
    for (std::size_t i = 0; i + 3 < changes.size(); i += 4)
      state.dt_changes.push_back({static_cast<std::uint64_t>(changes[i]), changes[i + 1],
                                  static_cast<std::uint64_t>(changes[i + 2]),
                                  static_cast<std::uint32_t>(changes[i + 3])});
    const std::vector<std::uint64_t> force_steps = file.read_uint64("coupler/fe_force_steps");
    const std::vector<std::uint64_t> position_steps = file.read_uint64("coupler/dem_position_steps");
    state.fe_forces = read_arrays(file, "coupler/fe_forces", force_steps);
    state.dem_positions = read_arrays(file, "coupler/dem_positions", position_steps);
    state.dem_velocities = read_arrays(file, "coupler/dem_velocities", position_steps);
    state.previous_dem_forces = file.read_doubles("coupler/previous_dem_forces");
  } catch (const common::Hdf5Error& error) {
    throw CheckpointError(std::string("cannot read the coupler's checkpoint: ") + error.what());
  }
  return state;
}

}  // namespace fdcosim::coupler
