// When the coupled pull-out writes a particle snapshot, so that the soil
// displacement field (paper Figure 15, at 14 mm of pull) and the contact-force
// network before the pull and at 14 mm (Figure 16 a, b) can be drawn from it:
//
//   after the first coupled step   the contacts exist (before it the pair list
//                                  is not built, so a snapshot has none); the
//                                  displacement field is measured from here
//   when the pull starts           the leading end first moves (Figure 16a)
//   at each listed leading-end     [dem.output] snapshots_at, default 14 mm
//   displacement                   (Figures 15, 16b)
//   at the end                     (written by the caller)
//
// The DEM knows the pull only through the interface vertices the coupler
// sends every step: the leading end is the ring of vertices with the largest
// reference x (the pulled face of the pipe), and its displacement is the mean
// x displacement of that ring.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// The pulled end of the interface, from the vertex coordinates at START.
class LeadingEnd {
 public:
  /// `reference_coordinates` holds 3V vertex positions (m); the ring is the
  /// vertices whose reference x lies within `ring_tolerance` of the largest.
  explicit LeadingEnd(const std::vector<double>& reference_coordinates, double ring_tolerance = 1e-6);

  /// Mean x displacement of the ring (m) for 3V current positions.
  double displacement(const double* positions) const;
  std::size_t n_ring_vertices() const { return ring_.size(); }

 private:
  std::vector<std::size_t> ring_;
  std::vector<double> reference_x_;  // of the ring vertices, in ring order
};

/// Decides, step by step, whether a snapshot is due and why.
class SnapshotSchedule {
 public:
  /// A leading end moved less than this has not started: far above the
  /// round-off of a prescribed zero (1e-16 of a metre-long pipe), far below
  /// one step of any pull (0.05 m/s × 25 µs = 1.3 µm in pullout_quick).
  static constexpr double kPullStartThreshold = 1e-7;  // m

  /// `displacements`: the leading-end displacements (m) to snapshot at.
  explicit SnapshotSchedule(std::vector<double> displacements);

  /// Call after every coupled step with the leading-end displacement the
  /// step was taken with. Returns why a snapshot is due now ("first_step",
  /// "pull_start", "displacement 0.014 m", joined by ", " when several fall
  /// on the same step), or an empty string when none is.
  std::string after_step(double leading_end_displacement);

  /// What the schedule carries from step to step (a checkpoint's).
  struct State {
    std::vector<double> pending;  ///< m, ascending, not yet reached
    bool first_step_done = false;
    bool pull_started = false;
  };
  State state() const { return {pending_, first_step_done_, pull_started_}; }
  void restore(const State& state) {
    pending_ = state.pending;
    first_step_done_ = state.first_step_done;
    pull_started_ = state.pull_started;
  }

 private:
  std::vector<double> pending_;  // ascending, not yet reached
  bool first_step_done_ = false;
  bool pull_started_ = false;
};

}  // namespace fdcosim::dem
