// An infinite plane that particles touch from one side (the side its normal
// points to): the walls of a box. Frictionless or frictional, with or
// without rolling resistance, by the pair properties of its material and the
// particle's (material.hpp; the box walls of the pull-out scene are
// frictionless, paper §3.1). It may move at a prescribed velocity (a servo
// wall sets that velocity every step).
//
// A sphere of radius r with centre x touches the plane when
// d = (x − p)·n < r; Δ = r − d (eq. 1 with the wall as body 1). A centre
// found behind the plane (d < 0) has tunnelled: it is counted, reported once
// on stderr, and kept in contact (it is pushed back out, never lost).
//
// An axis-aligned wall can be made flexible (make_flexible): its surface is
// then the plane plus the offsets of a WallMembrane's nodes
// (wall_membrane.hpp), d = (x − p)·n − h(x), and each contact's normal
// force is returned to the nodes, which a servo wall controls one by one.
//
// A wall can have a circular opening (set_opening), as the front wall of the
// laboratory box has one the pipe leaves through: a sphere whose foot on the
// plane falls inside the opening touches its rim instead, a circle of the
// plane (the nearest point of the rim to the centre, d = |x − e|, the
// contact normal along x − e), and a centre inside the opening behind the
// plane has not tunnelled.
#pragma once

#include <fdcosim/dem/engine/boundary.hpp>
#include <fdcosim/dem/engine/contact_history.hpp>
#include <fdcosim/dem/engine/wall_membrane.hpp>

#include <array>
#include <optional>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace fdcosim::dem {

class PlanarWall : public Boundary {
 public:
  /// point: a point of the plane; normal: towards the particles (normalised
  /// here); material: index in the scene's MaterialTable.
  PlanarWall(std::string name, const Vec3& point, const Vec3& normal, std::uint16_t material);

  std::string name() const override { return name_; }
  void on_rebuild(const RebuildContext& context) override;
  double displacement_since_rebuild() const override;
  void add_contact_forces(ParticleStore& particles, const StepContext& context) override;
  void advance(const ParticleStore& particles, const StepContext& context) override;
  Vec3 force() const override { return force_; }
  std::size_t n_contacts() const override { return n_contacts_; }
  std::size_t n_tunnelled() const override { return n_tunnelled_; }
  std::string first_tunnelling() const override { return first_tunnelling_; }
  /// For restart files: the tunnelling count and its first report (the
  /// warning is not printed again).
  void restore_tunnelling(std::size_t n_tunnelled, std::string first_tunnelling) {
    n_tunnelled_ = n_tunnelled;
    first_tunnelling_ = std::move(first_tunnelling);
    tunnel_reported_ = !first_tunnelling_.empty();
  }
  std::size_t memory_bytes() const override;
  void collect_history(std::vector<BoundaryHistoryEntry>& out) const override;
  void pack_sums(std::vector<double>& values) const override;
  void unpack_sums(const double*& cursor) override;

  const Vec3& point() const { return point_; }
  const Vec3& normal() const { return normal_; }
  void set_point(const Vec3& point) { point_ = point; }
  /// Prescribed velocity of the wall (translation), m/s.
  void set_velocity(const Vec3& velocity) { velocity_ = velocity; }
  const Vec3& velocity() const { return velocity_; }
  /// Normal force the particles exert on the wall (along −normal), N (≥ 0 when pushed).
  double normal_force() const { return -force_.dot(normal_); }
  /// The mean speed along the normal of the particles touching the wall
  /// (positive: away from it), at the last force pass; 0 without contacts.
  double mean_contact_normal_speed() const {
    return n_contacts_ ? contact_normal_speed_sum_ / double(n_contacts_) : 0.0;
  }
  /// Makes the wall a membrane with nodes about `spacing` apart over the
  /// rectangle [lower, upper] of its two in-plane axes (the world axes other
  /// than the normal's, in increasing order). Throws unless the normal is
  /// along a world axis.
  void make_flexible(std::array<double, 2> lower, std::array<double, 2> upper, double spacing);
  /// The membrane of a flexible wall, or nullptr.
  WallMembrane* membrane() { return membrane_ ? &*membrane_ : nullptr; }
  const WallMembrane* membrane() const { return membrane_ ? &*membrane_ : nullptr; }
  /// Cuts a circular opening of `radius` about `centre` (projected on the
  /// plane; it moves with the wall) out of the wall. Throws for a flexible
  /// wall or a radius ≤ 0.
  void set_opening(const Vec3& centre, double radius);
  /// Radius of the opening, m (0: none).
  double opening_radius() const { return opening_radius_; }
  /// The wall's two in-plane world axes (for a membrane's coordinates).
  const std::array<int, 2>& in_plane_axes() const { return in_plane_axes_; }
  /// Candidate slots (ascending) and their contact histories (restart files).
  const std::vector<std::uint32_t>& candidates() const { return candidates_; }
  std::vector<ContactHistory>& candidate_history() { return history_; }

 private:
  template <bool Rolling, bool Twisting>
  void add_forces_kernel(ParticleStore& particles, const StepContext& context);

  std::string name_;
  Vec3 point_, normal_;
  Vec3 velocity_ = Vec3::Zero();
  Vec3 point_at_rebuild_;
  std::uint16_t material_;
  std::vector<std::uint32_t> candidates_;      // slots, ascending
  std::vector<ContactHistory> history_;        // one per candidate
  std::vector<std::uint32_t> previous_slots_;  // scratch for carrying history
  std::vector<ContactHistory> previous_history_;
  Vec3 force_ = Vec3::Zero();
  std::size_t n_contacts_ = 0;
  double contact_normal_speed_sum_ = 0.0;
  std::size_t n_tunnelled_ = 0;
  bool tunnel_reported_ = false;
  std::string first_tunnelling_;
  std::optional<WallMembrane> membrane_;
  std::array<int, 2> in_plane_axes_{0, 1};
  Vec3 opening_offset_ = Vec3::Zero();  // the opening's centre less point_ (in the plane)
  double opening_radius_ = 0.0;
};

}  // namespace fdcosim::dem
