#include "fdcosim/dem/scenes/pullout_checkpoint.hpp"

#include "fdcosim/common/durable_file.hpp"
#include "fdcosim/dem/io/hdf5_file.hpp"
#include "fdcosim/dem/io/state_io.hpp"

#include <algorithm>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace fdcosim::dem {

namespace {

const std::string kRoot = "/checkpoint";

std::vector<double> flatten(const std::vector<Vec3>& values) {
  std::vector<double> flat;
  flat.reserve(3 * values.size());
  for (const Vec3& v : values) flat.insert(flat.end(), {v.x(), v.y(), v.z()});
  return flat;
}

std::vector<double> as_vector(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Reads a 3-vector, or K x 3 values, refusing another size by name.
Vec3 read_vec3(const Hdf5File& file, const std::string& dataset) {
  const std::vector<double> v = file.read_doubles(dataset);
  if (v.size() != 3)
    throw std::runtime_error(file.path().string() + ": " + dataset + " holds " + std::to_string(v.size()) +
                             " values, expected 3");
  return Vec3(v[0], v[1], v[2]);
}

std::vector<Vec3> read_vec3s(const Hdf5File& file, const std::string& dataset, std::size_t expected) {
  const std::vector<double> flat = file.read_doubles(dataset);
  if (flat.size() != 3 * expected)
    throw std::runtime_error(file.path().string() + ": " + dataset + " holds " + std::to_string(flat.size()) +
                             " values, expected " + std::to_string(3 * expected));
  std::vector<Vec3> values(expected);
  for (std::size_t i = 0; i < expected; ++i) values[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return values;
}

bool flag(const Hdf5File& file, const std::string& group, const std::string& name) {
  return file.attribute_int64(group, name) == 1;
}

// ---- writing ---------------------------------------------------------------

void write_loop(Hdf5File& file, const PulloutLoopState& loop) {
  const std::string group = kRoot + "/loop";
  file.ensure_group(group);
  file.set_attribute(group, "announced_step", loop.announced_step);
  file.set_attribute(group, "shortest_interface_step", loop.shortest_interface_step);
  file.set_attribute(group, "leading_end_displacement", loop.leading_end_displacement);
  file.set_attribute(group, "walls_held", std::int64_t(loop.walls_held ? 1 : 0));
  file.set_attribute(group, "record_every", std::uint64_t(loop.record_every));
}

void write_schedule(Hdf5File& file, const SnapshotSchedule::State& schedule) {
  const std::string group = kRoot + "/snapshot_schedule";
  file.ensure_group(group);
  file.write(group + "/pending", schedule.pending);
  file.set_attribute(group, "first_step_done", std::int64_t(schedule.first_step_done ? 1 : 0));
  file.set_attribute(group, "pull_started", std::int64_t(schedule.pull_started ? 1 : 0));
}

void write_snapshots(Hdf5File& file, const SnapshotWriter& snapshots) {
  const std::string group = kRoot + "/snapshots";
  file.ensure_group(group);
  std::vector<double> times;
  std::vector<std::uint64_t> counts;
  for (std::size_t k = 0; k < snapshots.frames().size(); ++k) {
    const SnapshotWriter::Frame& f = snapshots.frames()[k];
    times.push_back(f.time);
    counts.insert(counts.end(), {f.n_particles, f.n_contacts, f.n_interface_vertices, f.n_interface_triangles});
    file.set_attribute(group, "file_" + std::to_string(k), f.file);
  }
  file.write(group + "/time", times);
  file.write(group + "/counts", counts, 4);
  // By id, so that the file does not depend on the map's order.
  std::vector<std::uint64_t> ids;
  for (const auto& [id, position] : snapshots.first_positions()) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  std::vector<Vec3> positions;
  for (const std::uint64_t id : ids) positions.push_back(snapshots.first_positions().at(std::uint32_t(id)));
  file.write(group + "/first_ids", ids);
  file.write(group + "/first_positions", flatten(positions), 3);
}

void write_moment(Hdf5File& file, const std::string& group, const std::optional<SoilStressSummary::Moment>& moment) {
  if (!moment) return;
  file.ensure_group(group);
  file.set_attribute(group, "reason", moment->reason);
  file.set_attribute(group, "leading_end_displacement", moment->leading_end_displacement);
  std::vector<double> centre_x;
  std::vector<Vec3> terms;
  for (const ContactStressTerm& c : moment->state.contacts) {
    centre_x.push_back(c.centre_x);
    terms.push_back(c.force_times_branch);
  }
  file.write(group + "/centre_x", centre_x);
  file.write(group + "/force_times_branch", flatten(terms), 3);
  file.write(group + "/lower", as_vector(moment->state.lower));
  file.write(group + "/upper", as_vector(moment->state.upper));
}

void write_series(Hdf5File& file, const std::string& name, TimeSeries& series) {
  const std::string group = kRoot + "/series/" + name;
  file.ensure_group(group);
  for (std::size_t k = 0; k < series.columns().size(); ++k) file.write(group + "/" + series.columns()[k], series.column(k));
  file.set_attribute(group, "rows", std::uint64_t(series.n_rows()));
  file.set_attribute(group, "csv_bytes", series.csv_bytes());
}

// ---- reading ---------------------------------------------------------------

// Everything of the part but the soil, read and checked before anything of
// the run is changed.
struct RunPart {
  PulloutLoopState loop;
  SnapshotSchedule::State schedule;
  std::vector<SnapshotWriter::Frame> frames;
  std::unordered_map<std::uint32_t, Vec3> first_positions;
  std::optional<SoilStressSummary::Moment> before_pull, pulled;
  struct Series {
    std::vector<std::vector<double>> columns;
    std::uint64_t csv_bytes = 0;
  };
  Series interface_series;
  std::optional<Series> energy_series;
};

PulloutLoopState read_loop(const Hdf5File& file) {
  const std::string group = kRoot + "/loop";
  PulloutLoopState loop;
  loop.announced_step = file.attribute_double(group, "announced_step");
  loop.shortest_interface_step = file.attribute_double(group, "shortest_interface_step");
  loop.leading_end_displacement = file.attribute_double(group, "leading_end_displacement");
  loop.walls_held = flag(file, group, "walls_held");
  loop.record_every = file.attribute_uint64(group, "record_every");
  return loop;
}

SnapshotSchedule::State read_schedule(const Hdf5File& file) {
  const std::string group = kRoot + "/snapshot_schedule";
  return {file.read_doubles(group + "/pending"), flag(file, group, "first_step_done"), flag(file, group, "pull_started")};
}

void read_snapshots(const Hdf5File& file, RunPart& part) {
  const std::string group = kRoot + "/snapshots";
  const std::vector<double> times = file.read_doubles(group + "/time");
  const std::vector<std::uint64_t> counts = file.read_uint64(group + "/counts");
  if (counts.size() != 4 * times.size())
    throw std::runtime_error(file.path().string() + ": " + group + "/counts holds " + std::to_string(counts.size()) +
                             " values, expected 4 per frame of " + group + "/time (" + std::to_string(times.size()) +
                             ")");
  for (std::size_t k = 0; k < times.size(); ++k)
    part.frames.push_back({file.attribute_text(group, "file_" + std::to_string(k)), times[k], counts[4 * k],
                           counts[4 * k + 1], counts[4 * k + 2], counts[4 * k + 3]});
  const std::vector<std::uint64_t> ids = file.read_uint64(group + "/first_ids");
  const std::vector<Vec3> positions = read_vec3s(file, group + "/first_positions", ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) part.first_positions[std::uint32_t(ids[i])] = positions[i];
}

std::optional<SoilStressSummary::Moment> read_moment(const Hdf5File& file, const std::string& group) {
  if (!file.exists(group)) return std::nullopt;
  SoilStressSummary::Moment moment;
  moment.reason = file.attribute_text(group, "reason");
  moment.leading_end_displacement = file.attribute_double(group, "leading_end_displacement");
  const std::vector<double> centre_x = file.read_doubles(group + "/centre_x");
  const std::vector<Vec3> terms = read_vec3s(file, group + "/force_times_branch", centre_x.size());
  for (std::size_t k = 0; k < centre_x.size(); ++k) moment.state.contacts.push_back({centre_x[k], terms[k]});
  moment.state.lower = read_vec3(file, group + "/lower");
  moment.state.upper = read_vec3(file, group + "/upper");
  return moment;
}

RunPart::Series read_series(const Hdf5File& file, const std::string& name, const TimeSeries& series) {
  const std::string group = kRoot + "/series/" + name;
  if (!file.exists(group))
    throw std::runtime_error(file.path().string() + ": no " + group + " (the run that wrote it kept no " + name +
                             " series; [dem.output] energy_balance differs)");
  RunPart::Series part;
  const std::uint64_t rows = file.attribute_uint64(group, "rows");
  for (const std::string& column : series.columns()) {
    part.columns.push_back(file.read_doubles(group + "/" + column));
    if (part.columns.back().size() != rows)
      throw std::runtime_error(file.path().string() + ": " + group + "/" + column + " holds " +
                               std::to_string(part.columns.back().size()) + " rows, expected " +
                               std::to_string(rows) + " (" + group + "@rows)");
  }
  part.csv_bytes = file.attribute_uint64(group, "csv_bytes");
  return part;
}

// Opens the part and refuses one of another format, step, time or model.
void check_part(const Hdf5File& file, std::uint64_t step, double time, const Simulation& simulation,
                std::uint64_t n_grains) {
  const std::string& path = file.path().string();
  if (!file.exists(kRoot) || !file.has_attribute(kRoot, "format"))
    throw std::runtime_error(path + ": not a DEM checkpoint part (no " + kRoot + "@format)");
  if (const std::int64_t format = file.attribute_int64(kRoot, "format"); format != kPulloutCheckpointFormat)
    throw std::runtime_error(path + ": " + kRoot + "@format is " + std::to_string(format) + ", this fdcosim-dem reads " +
                             std::to_string(kPulloutCheckpointFormat) + " (a checkpoint of another version)");
  if (const std::uint64_t saved = file.attribute_uint64(kRoot, "step"); saved != step)
    throw std::runtime_error(path + ": " + kRoot + "@step is " + std::to_string(saved) + ", the resume is at step " +
                             std::to_string(step));
  if (const double saved = file.attribute_double(kRoot, "time"); saved != time) {
    std::ostringstream message;
    message.precision(17);
    message << path << ": " << kRoot << "@time is " << saved << " s, the resume is at " << time << " s";
    throw std::runtime_error(message.str());
  }
  if (const std::uint64_t grains = file.size_of("/state/particles/id"); grains != n_grains)
    throw std::runtime_error(path + ": /state/particles holds " + std::to_string(grains) +
                             " grains, the model built from the case's packing " + std::to_string(n_grains) +
                             " (another packing or case)");
  if (const auto threads = file.attribute_int64(kRoot, "threads"); threads != simulation.threads())
    std::cerr << "fdcosim-dem: warning: " << path << " was written with " << threads << " threads, this run has "
              << simulation.threads() << ": the resumed run differs from the uninterrupted one at round-off level"
              << std::endl;
}

}  // namespace

std::vector<std::filesystem::path> write_pullout_checkpoint(const std::filesystem::path& directory,
                                                            std::uint64_t step, double time, PulloutSoilRun& run) {
  const std::filesystem::path final_path = directory / kPulloutCheckpointFile;
  const std::filesystem::path partial = common::partial_path(final_path);
  Simulation& simulation = run.soil().simulation();
  const std::uint64_t n_grains = simulation.n_particles_total();  // collective when distributed
  std::string error;
  try {
    save_state(simulation, partial);  // collective when distributed: rank 0 writes
    if (run.writes()) {
      {
        Hdf5File file(partial, Hdf5File::Mode::append);
        file.ensure_group(kRoot);
        file.set_attribute(kRoot, "format", kPulloutCheckpointFormat);
        file.set_attribute(kRoot, "step", std::uint64_t(step));
        file.set_attribute(kRoot, "time", time);
        file.set_attribute(kRoot, "threads", std::int64_t(simulation.threads()));
        file.set_attribute(kRoot, "grains", n_grains);
        write_loop(file, run.loop());
        write_schedule(file, run.snapshot_schedule().state());
        write_snapshots(file, run.snapshots());
        write_moment(file, kRoot + "/soil_stress/before_pull", run.soil_stress().before_pull());
        write_moment(file, kRoot + "/soil_stress/pulled", run.soil_stress().pulled());
        write_series(file, "dem_interface", run.interface_series());
        if (TimeSeries* energy = run.energy_series()) write_series(file, "dem_energy", *energy);
        file.flush();  // a full disk shows here, not in the destructor's close
      }
      common::commit_file(partial, final_path);
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (simulation.distributed()) {  // rank 0's failure stops every rank with its reason
    try {
      Communicator::world().throw_together(error);
    } catch (const CollectiveError& e) {
      error = e.what();
    }
  }
  if (!error.empty()) {
    std::error_code ignored;
    if (run.writes()) std::filesystem::remove(partial, ignored);
    throw std::runtime_error("the DEM's checkpoint part " + final_path.string() + " of step " +
                             std::to_string(step) + " could not be written: " + error);
  }
  return {final_path};
}

void read_pullout_checkpoint(const std::filesystem::path& file_path, std::uint64_t step, double time,
                             PulloutSoilRun& run) {
  Simulation& simulation = run.soil().simulation();
  const std::uint64_t n_grains = simulation.n_particles_total();  // collective when distributed
  RunPart part;
  // Every rank reads the loop's numbers and the state; rank 0, which writes
  // the files, the series and the snapshots' record too.
  try {
    const Hdf5File file(file_path, Hdf5File::Mode::read);
    check_part(file, step, time, simulation, n_grains);
    part.loop = read_loop(file);
    part.schedule = read_schedule(file);
    read_snapshots(file, part);
    part.before_pull = read_moment(file, kRoot + "/soil_stress/before_pull");
    part.pulled = read_moment(file, kRoot + "/soil_stress/pulled");
    if (run.writes()) part.interface_series = read_series(file, "dem_interface", run.interface_series());
    if (const TimeSeries* energy = run.energy_series()) part.energy_series = read_series(file, "dem_energy", *energy);
    else if (run.writes() && file.exists(kRoot + "/series/dem_energy"))
      throw std::runtime_error(file_path.string() + ": the run that wrote it kept the dem_energy series, this one does "
                               "not ([dem.output] energy_balance differs)");
  } catch (const Hdf5Error& error) {  // missing objects, a truncated or damaged file
    throw std::runtime_error("the DEM's checkpoint part " + file_path.string() +
                             " cannot be read (damaged, truncated or of another layout): " + error.what());
  }
  try {
    load_state(simulation, file_path);
  } catch (const std::exception& error) {
    throw std::runtime_error("the DEM's checkpoint part " + file_path.string() +
                             " does not fit this run's model: " + error.what());
  }
  run.loop() = part.loop;
  run.snapshot_schedule().restore(part.schedule);
  run.soil_stress().restore(std::move(part.before_pull), std::move(part.pulled));
  if (!run.writes()) return;
  run.snapshots().resume(std::move(part.frames), std::move(part.first_positions));
  const auto restore = [&](TimeSeries& series, const RunPart::Series& saved, const std::string& name) {
    series.restore_rows(saved.columns);
    if (series.csv_bytes() != saved.csv_bytes)
      throw std::runtime_error(file_path.string() + ": the " + name + " CSV written again from the part's " +
                               std::to_string(series.n_rows()) + " rows holds " + std::to_string(series.csv_bytes()) +
                               " bytes, the interrupted run's held " + std::to_string(saved.csv_bytes));
  };
  restore(run.interface_series(), part.interface_series, "dem_interface");
  if (part.energy_series) restore(*run.energy_series(), *part.energy_series, "dem_energy");
}

}  // namespace fdcosim::dem
