// A planar wall whose motion is controlled: either servo-controlled to hold a
// normal stress on it (the 5.6 kPa surcharge on top of the pull-out box,
// paper §3.3, standing for the 0.35 m of sand above the model), or driven at
// a prescribed normal speed (strain-rate control, the platens of a triaxial
// test). Any orientation; the axis-aligned box walls of the scenes are the
// usual use. The control law and its stability are documented in
// servo_control.hpp: v = gain·(σ_target·A − F)/(k_wall·dt), capped, with
// k_wall the number of contacts on the wall times the mean K_N of a particle
// against the wall (eq. 3–4 with the pair's WallStiffness), which is the
// stiffness a unit displacement of the wall meets when its contact springs
// are rigidly backed (an upper bound of the real one, so the step never
// overshoots).
#pragma once

#include <fdcosim/dem/engine/planar_wall.hpp>
#include <fdcosim/dem/engine/servo_control.hpp>

#include <string>

namespace fdcosim::dem {

class ServoWall : public PlanarWall {
 public:
  enum class Mode { stress, speed };

  /// `normal` points into the packing; `area` is the loaded area of the wall
  /// (m², for the stress). Starts in stress mode with `settings`.
  ServoWall(std::string name, const Vec3& point, const Vec3& normal, std::uint16_t material,
            double area, const StressServoSettings& settings);

  /// Stress control towards settings.target_stress.
  void control_stress(const StressServoSettings& settings);
  /// Prescribed speed along the normal (positive: into the packing), m/s.
  void drive(double speed);
  Mode mode() const { return mode_; }
  const StressServoSettings& settings() const { return settings_; }
  double speed() const { return velocity().dot(normal()); }

  void set_area(double area) { area_ = area; }
  double area() const { return area_; }
  /// Normal stress on the wall in the last step, Pa, compression positive.
  double stress() const { return normal_force() / area_; }

  void on_rebuild(const RebuildContext& context) override;
  /// Moves the wall, then sets its speed for the next step.
  void advance(const ParticleStore& particles, const StepContext& context) override;

  /// Restores the controller's state (restart files): mode, speed.
  void restore(Mode mode, double speed, const StressServoSettings& settings);

 private:
  double mean_contact_stiffness(const ParticleStore& particles, const MaterialTable& materials);

  Mode mode_ = Mode::stress;
  StressServoSettings settings_;
  std::uint16_t wall_material_;
  double area_;
  double contact_stiffness_ = 0.0;  // mean K_N of one contact; 0: recompute
};

}  // namespace fdcosim::dem
