// The trace: every array exchanged in a coupled run, step by step, in one
// HDF5 file, so a run can be inspected afterwards and either solver can be
// replayed alone against what its partner sent (see replay.hpp).
//
// Layout of trace.h5:
//   /run                attributes dt, end_time, n_steps, fe_subcycles, scheme, protocol_version
//   /interface/node_ids, /interface/coordinates (N x 3), /interface/quads (Q x 4), /interface/triangles (T x 3)
//   /dt_changes         rows {effective_step, dt, n_steps, fe_subcycles}
//   /<stream>/values    rows of one exchanged array (row r = record r), float64
//   /<stream>/step      coupling step of each row, /<stream>/time its time, s
// Streams: fe/positions, fe/velocities, fe/monitor (received from the FE),
// fe/forces (sent to the FE), dem/positions, dem/velocities (sent to the
// DEM), dem/forces (received from the DEM).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fdcosim/protocol/messages.hpp"

namespace fdcosim::common {
class Hdf5File;
}

namespace fdcosim::coupler {

struct TraceRunInfo {
  double dt = 0.0;
  double end_time = 0.0;
  std::uint64_t n_steps = 0;
  std::uint32_t fe_subcycles = 1;
  std::string scheme;
};

struct TraceDtChange {
  std::uint64_t effective_step = 0;
  double dt = 0.0;
  std::uint64_t n_steps = 0;
  std::uint32_t fe_subcycles = 1;
};

class TraceWriter {
 public:
  explicit TraceWriter(const std::filesystem::path& path);  ///< creates (truncates) the file
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  void write_interface(const protocol::InterfaceMesh& mesh, const std::vector<std::int64_t>& triangles);
  void write_run(const TraceRunInfo& run);
  void record_dt_change(const TraceDtChange& change);
  /// Appends one array to a stream; every row of a stream has the same size.
  void record(const std::string& stream, std::uint64_t step, double time, const double* values, std::size_t size);
  /// Pushes everything written so far to disk.
  void flush();

 private:
  struct Stream;
  std::unique_ptr<common::Hdf5File> file_;
  std::map<std::string, std::unique_ptr<Stream>> streams_;
  std::vector<TraceDtChange> dt_changes_;
};

class TraceReader {
 public:
  explicit TraceReader(const std::filesystem::path& path);  ///< throws std::runtime_error if unreadable
  ~TraceReader();
  TraceReader(const TraceReader&) = delete;
  TraceReader& operator=(const TraceReader&) = delete;

  protocol::InterfaceMesh interface_mesh() const;
  std::vector<std::int64_t> triangles() const;
  TraceRunInfo run() const;
  std::vector<TraceDtChange> dt_changes() const;
  std::size_t n_records(const std::string& stream) const;  ///< 0 for a stream not in the file
  std::size_t width(const std::string& stream) const;
  /// Row `index` of a stream, with its step and time.
  std::vector<double> values(const std::string& stream, std::size_t index, std::uint64_t* step = nullptr,
                             double* time = nullptr) const;

 private:
  std::unique_ptr<common::Hdf5File> file_;
};

}  // namespace fdcosim::coupler
