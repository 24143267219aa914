// Packings (sphere centres and radii) in and out of files, so that packings
// made by other codes are used as they are:
// - CSV `x,y,z,r` in metres, one sphere per line; lines starting with '#' are
//   comments, and a first comment `# box X0 Y0 Z0 X1 Y1 Z1 ...` (the format of
//   bench/anchor) gives the box the packing was made in.
// - YADE `export.text` files: `#format x_y_z_r` then `x y z r` separated by
//   blanks (further columns, e.g. YADE's material id, are ignored).
// - HDF5 (`save_packing` / `load_packing`): datasets /packing/positions (N×3),
//   /packing/radii (N) and the box as attributes; a packing left under a
//   flexible top wall also keeps that wall's node offsets
//   (/packing/top_membrane_offsets), so that a later stage puts the wall
//   back where the grains are instead of flat across them.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// An axis-aligned box.
struct Box {
  std::array<double, 3> lower{0.0, 0.0, 0.0};
  std::array<double, 3> upper{0.0, 0.0, 0.0};
  double volume() const {
    return (upper[0] - lower[0]) * (upper[1] - lower[1]) * (upper[2] - lower[2]);
  }
};

/// Spheres as they come from or go to a file (no velocities, no contacts).
struct Packing {
  std::vector<std::array<double, 3>> positions;
  std::vector<double> radii;
  std::optional<Box> box;
  /// Node offsets (m, downwards from box.upper.z) of the flexible top wall
  /// the packing was left under (wall_membrane.hpp); empty: a flat top.
  std::vector<double> top_membrane_offsets;

  std::size_t size() const { return radii.size(); }
  void add(const std::array<double, 3>& position, double radius) {
    positions.push_back(position);
    radii.push_back(radius);
  }
};

/// A file that could not be read; the message names the file and line.
class PackingFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads CSV (`x,y,z,r`) or YADE text (`x y z r`) from plain text (gunzip a
/// .csv.gz first); every radius must be > 0 and every number finite, and no
/// two spheres may overlap by more than kMaxImportedOverlap of the smaller
/// radius (coincident centres would give the contact law no normal, i.e.
/// NaN): the error names both lines and the overlap.
Packing read_packing_text(const std::filesystem::path& path);

/// The deepest overlap an imported packing may hold, as a fraction of the
/// smaller radius: a settled packing holds well under 1 %; beyond half the
/// radius two grains are one grain counted twice, not a contact.
constexpr double kMaxImportedOverlap = 0.5;

/// Writes CSV with a `# box ...` first line when the box is known.
void write_packing_csv(const Packing& packing, const std::filesystem::path& path);

/// HDF5 packing file (see the top of this header).
void save_packing(const Packing& packing, const std::filesystem::path& path);
Packing load_packing(const std::filesystem::path& path);

/// By extension: .h5/.hdf5 -> load_packing, anything else -> read_packing_text.
Packing read_packing(const std::filesystem::path& path);

}  // namespace fdcosim::dem
