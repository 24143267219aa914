// The box a packing lives in: a bottom and four frictionless side walls
// (paper §3.3: "no friction was considered between the rigid walls and the
// contained particles"), a top wall that is either fixed or servo-controlled
// to the surcharge (5.6 kPa, standing for the 0.35 m of sand above the
// model), and optionally a rigid triangulated pipe through it. Builds the
// boundaries into a Simulation (which owns them) and keeps handles to them.
#pragma once

#include <fdcosim/dem/scenes/packing.hpp>
#include <fdcosim/dem/engine/planar_wall.hpp>
#include <fdcosim/dem/engine/servo_wall.hpp>
#include <fdcosim/dem/engine/simulation.hpp>
#include <fdcosim/dem/engine/triangle_surface.hpp>

#include <array>
#include <optional>

namespace fdcosim::dem {

struct PipeSurfaceSettings {
  CylinderRegion region;
  std::size_t n_around = 24;  ///< facets around the circumference
  std::size_t n_along = 40;   ///< segments along the axis
  std::uint16_t material = 0;
  /// Set: the pipe moves along z under the soil and its weight.
  std::optional<VerticalFreedom> vertical_freedom;
};

struct BoxSceneSettings {
  Box box;
  std::uint16_t wall_material = 0;
  /// Servo-controlled top wall (stress mode) when set; a fixed wall otherwise.
  std::optional<StressServoSettings> servo_top;
  /// > 0: the servo top wall is flexible, its nodes this far apart, each
  /// holding the surcharge over its own area (wall_membrane.hpp); 0: a rigid plate.
  double top_node_spacing = 0.0;
  std::optional<PipeSurfaceSettings> pipe;
  /// The two side walls across the pipe (y− and y+) as servo walls, held in
  /// place until hold_side_stresses() (then at `side_servo`'s gain and speed
  /// cap, with the target each wall carries at that moment).
  bool stress_controlled_sides = false;
  /// The front wall (x+, the end the pipe is pulled out of) as a servo wall,
  /// held in place until hold_front_stress(), as the sides.
  bool stress_controlled_front = false;
  StressServoSettings side_servo;
};

class BoxScene {
 public:
  /// Adds the walls (and the pipe) to `simulation`. The top wall starts at
  /// box.upper.z; the box's other faces stay where they are.
  BoxScene(Simulation& simulation, const BoxSceneSettings& settings);

  /// The current box: the top face follows the top wall.
  Box box() const;
  /// Pore-space volume: box less the pipe's part, m³.
  double container_volume() const;
  /// 1 − solid/container volume of all particles (all are inside the box).
  double porosity(const Simulation& simulation) const;
  /// Normal stress on the top wall in the last step, Pa.
  double top_stress() const;
  /// Normal stress on the bottom wall in the last step, Pa.
  double bottom_stress() const;

  PlanarWall& bottom() { return *walls_[0]; }
  PlanarWall& wall(int k) { return *walls_[k]; }  ///< 0 bottom, 1..4 sides x−, x+, y−, y+
  PlanarWall& top() { return *top_; }
  const PlanarWall& top() const { return *top_; }
  ServoWall* servo_top() { return servo_; }
  /// From now on the y side walls hold the normal stress they carry now
  /// instead of their position (stress_controlled_sides); returns the two
  /// target stresses, Pa. Throws if the sides are not servo walls.
  std::array<double, 2> hold_side_stresses();
  /// Normal stress on the y− and y+ walls in the last step, Pa.
  std::array<double, 2> side_stresses() const;
  /// Area of a y side wall against the packing, m² (the height follows the top wall).
  double side_area() const;
  /// From now on the front wall holds the normal stress it carries now
  /// (stress_controlled_front); returns it, Pa. Throws if it is not a servo wall.
  double hold_front_stress();
  /// Normal stress on the front wall (x+) in the last step, Pa.
  double front_stress() const;
  /// Area of an x end wall against the packing, m².
  double end_area() const;
  TriangleSurface* pipe() { return pipe_; }
  const TriangleSurface* pipe() const { return pipe_; }
  const std::optional<CylinderRegion>& pipe_region() const { return pipe_region_; }

 private:
  Box initial_box_;
  std::array<PlanarWall*, 5> walls_{};
  PlanarWall* top_ = nullptr;
  ServoWall* servo_ = nullptr;
  /// Holds `wall` at the stress it carries now over `area`; returns it.
  double hold_stress(ServoWall& wall, double area);

  std::array<ServoWall*, 2> servo_sides_{};
  ServoWall* servo_front_ = nullptr;
  StressServoSettings side_servo_;
  TriangleSurface* pipe_ = nullptr;
  std::optional<CylinderRegion> pipe_region_;
};

/// Adds the packing's spheres to a particle store (material `material`).
void add_packing(ParticleStore& particles, const Packing& packing, std::uint16_t material,
                 const MaterialTable& materials);

/// The particles as a Packing (positions, radii; the box if given).
Packing packing_of(const ParticleStore& particles, const std::optional<Box>& box);

}  // namespace fdcosim::dem
