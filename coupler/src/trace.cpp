#include "fdcosim/coupler/trace.hpp"

#include <stdexcept>

#include "fdcosim/common/hdf5_file.hpp"

namespace fdcosim::coupler {

using common::Hdf5File;
using common::Hdf5GrowingDataset;

namespace {

/// A whole array as a rows x `columns` dataset (2-D even for one column).
template <class T>
void write_matrix(Hdf5File& file, const std::string& path, const std::vector<T>& data, std::size_t columns) {
  file.write(path, data, std::vector<std::size_t>{data.size() / columns, columns});
}

}  // namespace

struct TraceWriter::Stream {
  Hdf5GrowingDataset<double> values;
  Hdf5GrowingDataset<std::uint64_t> steps;
  Hdf5GrowingDataset<double> times;
  Stream(Hdf5File& file, const std::string& name, std::size_t width)
      : values(file, name + "/values", width), steps(file, name + "/step", 0), times(file, name + "/time", 0) {}
};

TraceWriter::TraceWriter(const std::filesystem::path& path)
    : file_(std::make_unique<Hdf5File>(path, Hdf5File::Mode::create)) {}

TraceWriter::~TraceWriter() { streams_.clear(); }

void TraceWriter::write_interface(const protocol::InterfaceMesh& mesh, const std::vector<std::int64_t>& triangles) {
  write_matrix(*file_, "interface/node_ids", mesh.node_ids, 1);
  write_matrix(*file_, "interface/coordinates", mesh.coordinates, 3);
  write_matrix(*file_, "interface/quads", mesh.quads, 4);
  write_matrix(*file_, "interface/triangles", triangles, 3);
}

void TraceWriter::write_run(const TraceRunInfo& run) {
  file_->set_attribute("run", "dt", run.dt);
  file_->set_attribute("run", "end_time", run.end_time);
  file_->set_attribute("run", "n_steps", run.n_steps);
  file_->set_attribute("run", "fe_subcycles", run.fe_subcycles);
  file_->set_attribute("run", "protocol_version", std::uint16_t{protocol::protocol_version});
  file_->set_attribute("run", "scheme", run.scheme);
}

void TraceWriter::record_dt_change(const TraceDtChange& change) {
  dt_changes_.push_back(change);
  std::vector<double> rows;
  for (const auto& c : dt_changes_)
    rows.insert(rows.end(), {static_cast<double>(c.effective_step), c.dt, static_cast<double>(c.n_steps),
                             static_cast<double>(c.fe_subcycles)});
  write_matrix(*file_, "dt_changes", rows, 4);
}

void TraceWriter::record(const std::string& stream, std::uint64_t step, double time, const double* values,
                         std::size_t size) {
  auto it = streams_.find(stream);
  if (it == streams_.end()) it = streams_.emplace(stream, std::make_unique<Stream>(*file_, stream, size)).first;
  Stream& s = *it->second;
  if (size != s.values.width())
    throw std::runtime_error("trace: stream " + stream + " changed its row size from " +
                             std::to_string(s.values.width()) + " to " + std::to_string(size));
  if (size > 0) s.values.append(values);
  s.steps.append(&step);
  s.times.append(&time);
}

void TraceWriter::flush() { file_->flush(); }

TraceReader::TraceReader(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("trace file " + path.string() + " does not exist");
  file_ = std::make_unique<Hdf5File>(path, Hdf5File::Mode::read);
}

TraceReader::~TraceReader() = default;

protocol::InterfaceMesh TraceReader::interface_mesh() const {
  protocol::InterfaceMesh mesh;
  mesh.node_ids = file_->read_int64("interface/node_ids");
  mesh.coordinates = file_->read_doubles("interface/coordinates");
  mesh.quads = file_->read_int64("interface/quads");
  return mesh;
}

std::vector<std::int64_t> TraceReader::triangles() const { return file_->read_int64("interface/triangles"); }

TraceRunInfo TraceReader::run() const {
  TraceRunInfo run;
  run.dt = file_->attribute_double("run", "dt");
  run.end_time = file_->attribute_double("run", "end_time");
  run.n_steps = file_->attribute_uint64("run", "n_steps");
  run.fe_subcycles = file_->attribute_uint32("run", "fe_subcycles");
  run.scheme = file_->attribute_text("run", "scheme");
  return run;
}

std::vector<TraceDtChange> TraceReader::dt_changes() const {
  std::vector<TraceDtChange> changes;
  if (!file_->exists("dt_changes")) return changes;
  const auto rows = file_->read_doubles("dt_changes");
  for (std::size_t i = 0; i + 3 < rows.size(); i += 4)
    changes.push_back({static_cast<std::uint64_t>(rows[i]), rows[i + 1], static_cast<std::uint64_t>(rows[i + 2]),
                       static_cast<std::uint32_t>(rows[i + 3])});
  return changes;
}

std::size_t TraceReader::n_records(const std::string& stream) const {
  if (!file_->exists(stream)) return 0;
  return file_->size_of(stream + "/step");
}

std::size_t TraceReader::width(const std::string& stream) const {
  const std::vector<std::size_t> shape = file_->shape(stream + "/values");
  return shape.size() == 2 ? shape[1] : 0;
}

std::vector<double> TraceReader::values(const std::string& stream, std::size_t index, std::uint64_t* step,
                                        double* time) const {
  if (index >= n_records(stream))
    throw std::runtime_error("trace: stream " + stream + " has no record " + std::to_string(index));
  std::vector<double> row;
  if (width(stream) > 0) row = file_->read_row_doubles(stream + "/values", index);
  if (step) *step = file_->read_row_uint64(stream + "/step", index).at(0);
  if (time) *time = file_->read_row_doubles(stream + "/time", index).at(0);
  return row;
}

}  // namespace fdcosim::coupler
