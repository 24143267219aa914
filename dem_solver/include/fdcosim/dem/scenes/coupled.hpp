// The DEM side of a coupled run (paper §2.3, docs/architecture.md "One coupling step"),
// independent of the transport: the app feeds it what the coupler sends and
// sends back what it returns (dem_solver/app/coupled_mode.cpp), and tests
// drive it with a prescribed motion.
//
//   CoupledSoil soil(settings, packing);      // box, servo top, particles
//   double dt = soil.stable_timestep();       // -> HELLO
//   soil.attach_interface(triangles, xyz);    // <- START (3T indices, 3V coordinates)
//   soil.set_timestep(start.dt);
//   per step n: soil.prepare_step();          // optional: the grains' own forces, while the FE steps
//               forces = soil.step(x, v);     // vertices at t_n -> soil forces on them (eq. 13)
//
// The forces returned are those the particles exert on the interface, shared
// among each triangle's vertices with the shape functions at the contact
// point (eq. 13), 3V values in vertex order; their sum is the total soil
// force on the pipe and, summed with moments, its moment.
#pragma once

#include "fdcosim/dem/scenes/box_scenes.hpp"

#include <cmath>
#include <vector>

namespace fdcosim::dem {

class CoupledSoil {
 public:
  /// The box of `settings` with the particles of `packing` (its box if it
  /// has one), the servo top wall at the surcharge and no rigid pipe.
  CoupledSoil(const SceneSettings& settings, const Packing& packing);

  double stable_timestep() const { return model_.simulation->stable_timestep(); }
  void set_timestep(double dt) { model_.simulation->set_timestep(dt); }

  /// Adds the interface surface: `triangles` holds 3T vertex indices,
  /// `coordinates` 3V initial vertex positions (m). A grain whose centre is
  /// inside the pipe the surface wraps is refused, naming it and where; so is
  /// a surface with another number of vertices around than the packing's
  /// stand-in pipe has facets (the grains settled on the stand-in's chords).
  /// With [dem.pull] front_opening_radius, the front wall's opening is cut
  /// about the surface's axis.
  void attach_interface(const std::vector<std::int64_t>& triangles,
                        const std::vector<double>& coordinates);

  /// The part of step n that does not need the pipe's positions (the
  /// neighbour rebuild, the grain–grain and wall forces): called before the
  /// positions arrive, it overlaps with the FE's step; the numbers do not
  /// change. step() calls it if it was not called.
  void prepare_step();
  /// One step: sets the vertices (3V positions at t_n and velocities),
  /// advances the particles by dt, returns the 3V vertex forces of step n.
  const std::vector<double>& step(const double* positions, const double* velocities);

  /// The vertices' effective masses (START; InterfaceMap::vertex_masses).
  void set_vertex_masses(std::vector<double> masses);
  /// The step the last step's interface springs allow against the pipe's
  /// masses: 2 / sqrt(max_v S_v / m_v) (TriangleSurface::vertex_stiffness;
  /// central differences, paper eq. 10), with the vertex that sets it;
  /// infinity without masses or contacts. An explicit exchange of the soil's
  /// forces past it makes the pipe's surface ring and grow (a light pipe on
  /// stiff grains: cases/hard, `light-pipe`).
  struct InterfaceStep {
    double dt = INFINITY;
    std::size_t vertex = 0;
    double stiffness = 0.0, mass = 0.0;
  };
  InterfaceStep interface_stable_step() const;

  Simulation& simulation() { return *model_.simulation; }
  BoxScene& box() { return *model_.box; }
  TriangleSurface& interface() { return *interface_; }

 private:
  /// The pipe's outer surface as a tube along x: its axis (the mean y, z of
  /// the vertices) and its extent in x.
  struct Tube {
    double y = 0.0, z = 0.0, x_min = INFINITY, x_max = -INFINITY;
  };
  static Tube tube_of(const std::vector<double>& coordinates);
  void refuse_grains_inside(const std::vector<double>& coordinates, const Tube& tube) const;
  void refuse_surface_unlike_stand_in(const std::vector<double>& coordinates, const Tube& tube) const;

  SceneModel model_;
  TriangleSurface* interface_ = nullptr;
  std::vector<double> forces_;
  std::vector<double> vertex_masses_;
  std::size_t stand_in_around_ = 0;  // facets around the packing's stand-in pipe (0: none)
  double stand_in_radius_ = 0.0;
  double front_opening_radius_ = 0.0;
};

}  // namespace fdcosim::dem
