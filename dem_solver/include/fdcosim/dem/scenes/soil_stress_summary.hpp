// The soil stress along the box (slab_stress.hpp) at the two moments of the
// pull-out report's soil figures (paper Figures 15-16): before the pull and
// at the particle snapshot nearest 14 mm of pull. The coupled run feeds it
// at every snapshot and writes it at its end to DIR/dem_summary.json and to
// dem_interface.h5:
//
//   stress_along_box/pulled, before_pull    x_centre (m), xx, yy, zz (Pa) per slab
//   stress_along_box/pulled_leading_end_displacement_m, pulled_reason
//   stress_along_box/box_section_m2         the box's y-z section (grain extent)
//   stress_along_box/pipe_radius_m          the pipe's radius, taken out of the slabs
//
// In the HDF5 file the slabs are datasets under /summary/stress_along_box/
// {pulled,before_pull}, the rest attributes of /summary/stress_along_box.
#pragma once

#include "fdcosim/dem/engine/slab_stress.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fdcosim::dem {

/// The pipe's radius from its interface vertices (3 per vertex, the pipe
/// along x): the largest distance from the axis, the middle of their y-z
/// extent.
double interface_radius(const std::vector<double>& vertex_coordinates);

class SoilStressSummary {
 public:
  /// Figures 15 and 16b are at 14 mm of pull.
  static constexpr double pulled_displacement = 0.014;  // m
  static constexpr std::size_t n_slabs = 8;

  explicit SoilStressSummary(double pipe_radius);

  /// At each particle snapshot, with its reason (SnapshotSchedule's, or
  /// "end"): keeps the first "pull_start" state and the first of the states
  /// nearest pulled_displacement.
  void observe(const Simulation& simulation, const std::string& reason, double leading_end_displacement);

  /// The JSON file and the group in `h5_path` (appended to); nothing before
  /// any observation.
  void write(const std::filesystem::path& json_path, const std::filesystem::path& h5_path) const;

  /// A kept state, with the snapshot's reason and leading-end displacement (m).
  struct Moment {
    std::string reason;
    double leading_end_displacement;
    SoilContactState state;
  };
  const std::optional<Moment>& before_pull() const { return before_pull_; }
  const std::optional<Moment>& pulled() const { return pulled_; }
  /// A resumed run (checkpoints): the moments kept up to its checkpoint.
  void restore(std::optional<Moment> before_pull, std::optional<Moment> pulled) {
    before_pull_ = std::move(before_pull);
    pulled_ = std::move(pulled);
  }

 private:
  double pipe_radius_;
  std::optional<Moment> before_pull_, pulled_;
};

}  // namespace fdcosim::dem
