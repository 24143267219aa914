// The nodes of a flexible wall: a regular grid of nodes over an axis-aligned
// wall, each with its own offset along the wall normal (into the packing),
// the surface between them interpolated bilinearly. With every node servo-
// controlled to the same stress it is a membrane without bending stiffness:
// a dead load that follows the soil, the way the 0.35 m of sand that the
// surcharge replaces (paper §3.1, §3.3: 5.6 kPa) follows the soil beneath it.
//
// Why: a single rigid plate holds the *mean* stress. When the pull drags the
// soil against the front wall and it heaves there (paper §4.3, Figure 15:
// the movement "gradually changed to point upward near the front side of
// the box"), a rigid plate is lifted off the rest of the box and carries the
// whole surcharge near the front: measured in the quick case at 14 mm,
// 32 kPa over the front 0.5 m and 0 over the rear half. That raised the
// normal stress on the front of the pipe and with it the friction (eq. 5).
//
// A contact at in-plane point (u, v) sees the offset Σ_k w_k(u, v) h_k and
// the node speed Σ_k w_k ḣ_k (w_k: bilinear hat functions, which sum to 1);
// its normal force is returned to the nodes with the same weights (the shape
// functions of eq. 13), so the node forces sum to the wall force exactly.
// The contact normal stays the wall's: the node offsets are fractions of a
// millimetre over tens of centimetres, slopes below 1e-2.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace fdcosim::dem {

class WallMembrane {
 public:
  /// The bilinear weights of one in-plane point: four nodes and their
  /// weights (summing to 1).
  struct Weights {
    std::array<std::uint32_t, 4> node{};
    std::array<double, 4> weight{};
  };

  /// A grid over [lower, upper] of the wall's two in-plane axes (u, v) with
  /// cells of about `spacing` (at least one per axis).
  WallMembrane(std::array<double, 2> lower, std::array<double, 2> upper, double spacing);

  std::size_t n_nodes() const { return offset_.size(); }
  std::array<std::size_t, 2> n_cells() const { return {cells_[0], cells_[1]}; }
  /// In-plane coordinates of node k.
  std::array<double, 2> node_position(std::size_t k) const;
  /// Fraction of the wall's area node k carries (the integral of its hat
  /// function over the wall, divided by the wall's area); they sum to 1.
  double area_fraction(std::size_t k) const { return area_fraction_[k]; }

  /// Weights at (u, v); points outside the grid take the nearest edge.
  Weights weights(double u, double v) const;
  double offset_at(const Weights& w) const;
  double speed_at(const Weights& w) const;
  double max_offset() const;

  /// Starts the accumulation of node forces and stiffnesses of a step.
  void clear_loads();
  /// Adds a contact's normal force (N, pushing the wall), normal stiffness
  /// (N/m) and the particle's speed along the wall normal (m/s, positive
  /// into the packing) to the nodes, with the contact's weights.
  void deposit(const Weights& w, double normal_force, double stiffness, double particle_speed);
  /// A distributed run: the step's loads of this rank's grains, appended,
  /// and the sums over the ranks taken back (Boundary::pack_sums).
  void pack_loads(std::vector<double>& values) const;
  void unpack_loads(const double*& cursor);
  double node_force(std::size_t k) const { return force_[k]; }
  double node_stiffness(std::size_t k) const { return stiffness_[k]; }
  /// Weighted mean speed along the normal of the particles touching node k
  /// (0 without contacts): the speed at which the node keeps its contacts'
  /// overlaps, which the servo adds to its correction so that a steadily
  /// heaving soil does not lag the stress (servo_wall.cpp).
  double contact_speed(std::size_t k) const { return weight_[k] > 0.0 ? speed_sum_[k] / weight_[k] : 0.0; }

  /// Moves every node by dt · its speed, then takes out the area-weighted
  /// mean offset and returns it, so that the wall's plane keeps the mean
  /// position of the membrane (the box height the scene reports).
  double advance(double dt);
  void set_speed(std::size_t k, double speed) { speed_[k] = speed; }
  double speed(std::size_t k) const { return speed_[k]; }
  void set_speeds_to_zero();

  /// Offsets and speeds of all nodes (restart files).
  const std::vector<double>& offsets() const { return offset_; }
  const std::vector<double>& speeds() const { return speed_; }
  void restore(const std::vector<double>& offsets, const std::vector<double>& speeds);

  /// Largest motion of a node along the normal since mark_rebuild(), given
  /// how far the wall's plane moved since then (the offsets are relative to
  /// the plane, which advance() re-centres).
  double max_node_motion(double plane_shift) const;
  void mark_rebuild() { offset_at_rebuild_ = offset_; }

 private:
  std::size_t node_index(std::size_t i, std::size_t j) const { return j * (cells_[0] + 1) + i; }

  std::array<double, 2> lower_, cell_size_;
  std::array<std::size_t, 2> cells_{};
  std::vector<double> offset_, speed_, force_, stiffness_, weight_, speed_sum_, area_fraction_, offset_at_rebuild_;
};

}  // namespace fdcosim::dem
