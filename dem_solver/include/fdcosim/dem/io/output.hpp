// Output of a DEM run, for ParaView and for scripts:
// - particle snapshots: one HDF5 file per frame (snapshots/particles_NNNNNN.h5:
//   /particles/{position, velocity, angular_velocity, radius, id,
//   displacement (position minus the position at the writer's first frame,
//   matched by id: the soil displacement field of paper Figure 15)}, with
//   attributes time, step and, when the caller gives them, reason and
//   leading_end_displacement; and the contact network (Figure 16)
//   /contacts/{ids (K×2 particle ids), slots (K×2 rows of /particles of the
//   same file), normal (K×3), overlap (K), normal_force (K), shear_force
//   (K×3), shear_force_magnitude (K), branch_centre (K×3)}), and
//   particles.xdmf beside them, a temporal collection that ParaView opens:
//   per time a spatial collection of grids, "particles" (Polyvertex
//   points with radius, velocity, displacement, id; apply a Glyph filter with
//   scale by radius to see spheres) and "contacts" (Polyline, one 2-node
//   line between the centres of each touching pair, cell attributes
//   normal_force and shear_force_magnitude; left out of a frame without
//   contacts, as an empty topology is not read everywhere; a Tube filter scaled by
//   normal_force draws Figure 16); with an interface surface given, also
//   /interface/{position (V×3), triangles (T×3), force (V×3, the soil's force
//   on each vertex, eq. 13)} and a third grid "interface" (the pipe surface
//   where it is at that time);
// - time series (energies, wall and surface forces, pull force, ...): a CSV
//   appended and flushed row by row, so an interrupted run keeps every row
//   it wrote, and the same columns as an HDF5 file at close().
#pragma once

#include <fdcosim/dem/engine/simulation.hpp>
#include <fdcosim/dem/engine/triangle_surface.hpp>

#include <filesystem>
#include <cstdint>
#include <fstream>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace fdcosim::dem {

/// Why a frame was written, stored as attributes of /particles (the
/// coupled pull-out's snapshot_schedule.hpp; empty / NaN: not stored).
struct SnapshotLabel {
  std::string reason;
  double leading_end_displacement = std::numeric_limits<double>::quiet_NaN();  ///< m
};

class SnapshotWriter {
 public:
  /// Writes into `directory` (created if missing).
  explicit SnapshotWriter(const std::filesystem::path& directory);

  /// Writes one frame (particles, their displacement since the first frame,
  /// and the contact network) and rewrites the XDMF. Returns the path of the
  /// frame's HDF5 file. A particle absent from the first frame has a NaN
  /// displacement.
  std::filesystem::path write(const Simulation& simulation, const SnapshotLabel& label = {},
                              const TriangleSurface* interface = nullptr);

  std::size_t n_frames() const { return frames_.size(); }
  const std::filesystem::path& xdmf_path() const { return xdmf_; }

  /// A written frame, as the XDMF lists it.
  struct Frame {
    std::string file;  ///< relative to the directory
    double time;
    std::size_t n_particles;
    std::size_t n_contacts;
    std::size_t n_interface_vertices, n_interface_triangles;  ///< 0: no interface
  };
  const std::vector<Frame>& frames() const { return frames_; }
  /// The first frame's positions by particle id (the displacements' origin).
  const std::unordered_map<std::uint32_t, Vec3>& first_positions() const { return first_position_; }
  /// A resumed run (checkpoints): the writer as it was after `frames`, with
  /// the first frame's positions. The frame files of the directory past
  /// those (an interrupted run's, written after its checkpoint) are removed,
  /// so that the resumed run writes the same frames under the same names;
  /// a listed frame missing from the directory is refused, naming it. The
  /// XDMF is rewritten.
  void resume(std::vector<Frame> frames, std::unordered_map<std::uint32_t, Vec3> first_positions);

 private:
  void write_xdmf() const;
  std::vector<double> displacements(const ParticleStore& particles);

  std::filesystem::path directory_;
  std::filesystem::path xdmf_;
  std::vector<Frame> frames_;
  std::unordered_map<std::uint32_t, Vec3> first_position_;  // by particle id
};

/// Named columns of numbers, one row per record() call.
class TimeSeries {
 public:
  /// `csv_path` is written at once (header) and then one line per row;
  /// close() also writes `h5_path` (one dataset per column under /series).
  TimeSeries(const std::filesystem::path& csv_path, const std::filesystem::path& h5_path,
             std::vector<std::string> columns);
  ~TimeSeries();
  TimeSeries(const TimeSeries&) = delete;
  TimeSeries& operator=(const TimeSeries&) = delete;

  /// Appends a row; its size must equal the number of columns.
  void record(const std::vector<double>& row);
  /// Writes the HDF5 file (also done by the destructor, errors then ignored).
  void close();
  /// A resumed run (checkpoints): the rows recorded up to the checkpoint,
  /// one vector per column, recorded again. The CSV is then byte for byte
  /// what the interrupted run had written up to there (the same numbers in
  /// the same format), whatever it wrote after or lost. Only on a series
  /// without rows.
  void restore_rows(const std::vector<std::vector<double>>& columns);
  /// Bytes of the CSV written so far (header and rows).
  std::uint64_t csv_bytes();

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t n_rows() const { return n_rows_; }
  /// Column values recorded so far.
  const std::vector<double>& column(std::size_t k) const { return data_[k]; }

 private:
  std::filesystem::path h5_path_;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> data_;
  std::ofstream csv_;
  std::size_t n_rows_ = 0;
  bool closed_ = false;
};

/// The standard columns of a DEM run's energy series (energy.hpp), in J.
std::vector<std::string> energy_columns();
std::vector<double> energy_row(const Simulation& simulation);

}  // namespace fdcosim::dem
