// The cell of a true-triaxial DEM test: six frictionless planar walls around
// a cuboid sample, each either servo-controlled to a normal stress (the
// confining pressure) or driven at a prescribed speed (the axial platens of a
// strain-controlled compression). The axial direction is z.
//
// The cell measures what a laboratory cell measures — wall stresses, sample
// dimensions and volume, hence axial and volumetric strain — and what only a
// DEM can: the average stress of the contacts inside the sample (Love–Weber,
// stress_measure.hpp), so that the two can be checked against each other.
//
// Servo law: servo_control.hpp (Newton step on the wall's contact stiffness,
// capped speed), with the wall's contact stiffness estimated as its number of
// contacts times the K_N = 2 E r̄ of a mean particle on a rigid wall (eq. 4,
// the rigid-wall form of the scene), plus an integral term. Why the integral:
// the contact stiffness is that of the wall's own contacts, rigidly backed,
// some 25 times the sample's (so the Newton step is stable against the wave
// delay behind the first layer), which leaves a proportional servo a steady
// error of v·k_wall·dt/gain when the wall has to keep moving: 8 % of 25 kPa
// for a lateral wall following a dilating sample at 0.5 %/ms. The integral
// term learns that speed, v_i ← v_i + v_p dt/τ, with τ well above the wave
// transit time of the sample, and removes the steady error.
//
// Optionally (follow_boundary) the wall also moves with the sample's
// boundary: the mean normal speed of the particles touching it is added to
// the servo speed. The overlaps of the wall's contacts then change only by
// the servo's own term, as if the contacts were rigidly backed, so the
// Newton step is exact and the wall keeps up with a sudden change of the
// sample's lateral speed (a slip event, where the integral term alone lags by
// its integral time and σ3 misses by 3–6 %). This is what a cell's fluid
// does: the pressure on the membrane does not depend on how fast it moves.
#pragma once

#include "fdcosim/dem/engine/planar_wall.hpp"
#include "fdcosim/dem/engine/servo_control.hpp"
#include "fdcosim/dem/engine/simulation.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace fdcosim::dem {

class TriaxialCell {
 public:
  /// Faces in the order x−, x+, y−, y+, z−, z+; the axial ones are z.
  enum Face : int { x_min = 0, x_max, y_min, y_max, z_min, z_max };
  static constexpr int n_faces = 6;

  /// Adds six walls of `wall_material` on the faces of the box [lower, upper]
  /// to the simulation (which owns them), all at rest.
  TriaxialCell(Simulation& simulation, const Vec3& lower, const Vec3& upper,
               std::uint16_t wall_material);

  Vec3 lower() const;
  Vec3 upper() const;
  Vec3 dimensions() const { return upper() - lower(); }
  double volume() const;
  /// Area of a face (product of the two other dimensions), m².
  double face_area(int face) const;

  /// Normal stress on a face from the force the particles exerted on it in
  /// the last step, Pa, compression positive.
  double wall_stress(int face) const;
  /// Mean of the two opposite faces, per axis: (σ_xx, σ_yy, σ_zz) on the walls.
  Vec3 axis_wall_stresses() const;
  std::size_t n_wall_contacts(int face) const;

  /// Sets the face's speed for the next step from the servo law driving its
  /// stress to `settings.target_stress` (positive speed: into the sample),
  /// with integral time `integral_time` (s; 0: proportional only).
  /// With `follow_boundary`, adds the boundary speed (see above).
  void servo(int face, const StressServoSettings& settings, double mean_particle_stiffness,
             double integral_time, bool follow_boundary = false);
  /// Mean speed along the face's inward normal of the particles touching it
  /// (m/s; 0 without contacts): how fast the sample's boundary moves away
  /// from the wall.
  double boundary_speed(int face) const;
  /// Moves the face into the sample at `speed` (m/s; negative: outwards) and
  /// clears its servo's integral term.
  void drive(int face, double speed);

  /// The stress balance of the cell at the instant the forces of the last
  /// step were evaluated (positions x(t) = x(t+dt) − dt v(t+dt/2) and wall
  /// planes rolled back by one step: the forces of a step belong to the
  /// configuration at its start, so mixing them with the moved positions and
  /// walls would compare two instants).
  ///
  /// Summing f ⊗ l over every contact and regrouping the terms by body
  /// (stress_measure.hpp) gives, exactly,
  ///   V σ_LW = Σ_walls Σ_contacts f ⊗ (x_c − x̄) + Σ_p F_p ⊗ (x_p − x̄),
  /// with F_p the net contact force on particle p and x̄ the cell centre. On
  /// the diagonal the wall term is the mean stress of the two walls of that
  /// axis times V, so σ_LW,ii = (σ_wall,i− + σ_wall,i+)/2 + σ_unbalanced,ii: the contact stress
  /// equals the wall stress when every particle is in equilibrium, and the
  /// difference is the moment of the unbalanced forces (the particles'
  /// inertia, with the local damping's share), which is measured here too.
  struct StressBalance {
    /// Love–Weber average over the cell volume, compression positive: the
    /// sphere–sphere contacts plus each particle's contact with the walls
    /// (frictionless: F = K_N (r − d) along the wall normal, branch to the
    /// contact point on the plane).
    Eigen::Matrix3d contact = Eigen::Matrix3d::Zero();
    /// (1/V) Σ_p F_p ⊗ (x_p − x̄), symmetric part: zero in static equilibrium.
    Eigen::Matrix3d unbalanced = Eigen::Matrix3d::Zero();
    /// Normal stress of each face (x−, x+, y−, y+, z−, z+): the wall's force
    /// of the step over the face area of the same instant.
    Eigen::Matrix<double, 6, 1> wall = Eigen::Matrix<double, 6, 1>::Zero();
  };
  StressBalance stress_balance() const;
  Eigen::Matrix3d contact_stress() const { return stress_balance().contact; }

 private:
  PlanarWall& wall(int face) const { return *walls_[face]; }

  Simulation& simulation_;
  std::array<PlanarWall*, n_faces> walls_{};
  std::array<double, n_faces> integral_speed_{};
  std::uint16_t wall_material_;
};

}  // namespace fdcosim::dem
