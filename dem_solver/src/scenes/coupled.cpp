#include "fdcosim/dem/scenes/coupled.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fdcosim::dem {

CoupledSoil::CoupledSoil(const SceneSettings& settings, const Packing& packing)
    : model_(make_scene_model(settings, packing, /*rigid_pipe=*/false, packing.box)),
      stand_in_around_(settings.has_pipe ? settings.pipe_n_around : 0),
      stand_in_radius_(settings.pipe_radius),
      front_opening_radius_(settings.front_opening_radius) {
  apply_pull_guards(settings, *model_.simulation);
  // Under an MPI launcher the box is cut among the ranks (one rank
  // included: the same code path); every rank built the whole scene.
  distribute_under_mpi(model_);
}

CoupledSoil::Tube CoupledSoil::tube_of(const std::vector<double>& coordinates) {
  Tube tube;
  const std::size_t n = coordinates.size() / 3;
  for (std::size_t v = 0; v < n; ++v) {
    tube.y += coordinates[3 * v + 1] / double(n);
    tube.z += coordinates[3 * v + 2] / double(n);
    tube.x_min = std::min(tube.x_min, coordinates[3 * v]);
    tube.x_max = std::max(tube.x_max, coordinates[3 * v]);
  }
  return tube;
}

void CoupledSoil::refuse_surface_unlike_stand_in(const std::vector<double>& coordinates, const Tube& tube) const {
  // The packing stage settles the grains on a stand-in pipe of n flat facets
  // around, chords of the pipe's circle. The FE's outer surface has its own
  // vertices around (fe.degree x elements_around), all on the circle: with
  // more of them, the surface stands out of the stand-in's chords by up to
  // the sag R (1 - cos(pi / n)), and the grains resting there start that
  // deep in it (the 27-node pipe on 8 facets: 4.35 mm, a quarter of a
  // grain's radius, 253 J of kinetic energy in the pipe's first steps).
  const std::size_t n = coordinates.size() / 3;
  if (stand_in_around_ == 0 || n == 0) return;
  std::size_t around = 0;  // the vertices of the ring at the trailing end
  for (std::size_t v = 0; v < n; ++v)
    if (coordinates[3 * v] - tube.x_min <= 1e-9 * (tube.x_max - tube.x_min)) ++around;
  if (around == stand_in_around_) return;
  const std::vector<double>& radii = model_.simulation->particles().radius;
  const double r_min = radii.empty() ? stand_in_radius_ : *std::min_element(radii.begin(), radii.end());
  const double sag = stand_in_radius_ * (1.0 - std::cos(M_PI / double(std::min(around, stand_in_around_))));
  std::ostringstream message;
  message << "the FE pipe's outer surface has " << around << " vertices around (fe.degree x "
          << "fe.pipe.elements_around), the packing's stand-in pipe " << stand_in_around_
          << " facets ([dem.pipe] n_around = " << stand_in_around_ << "): the grains settled on the "
          << (around > stand_in_around_ ? "stand-in's chords, which lie up to " : "stand-in, whose surface stands up to ")
          << sag * 1e3 << " mm (" << sag / r_min << " of the smallest grain's radius) "
          << (around > stand_in_around_ ? "inside the FE's surface, and would start that deep in it"
                                        : "outside the FE's chords, and the pipe would start in a gap")
          << "; set [dem.pipe] n_around = " << around << " (the packing is remade for it)";
  throw std::invalid_argument(message.str());
}

void CoupledSoil::refuse_grains_inside(const std::vector<double>& coordinates, const Tube& tube) const {
  // The pipe's outer surface is a tube along x: its axis is the mean (y, z)
  // of the vertices, its radius the least distance of a vertex from it. A
  // surface that is not such a tube (radii differing by more than a half)
  // is left to the tunnelling count.
  const std::size_t n = coordinates.size() / 3;
  if (n == 0) return;
  const double y = tube.y, z = tube.z, x_min = tube.x_min, x_max = tube.x_max;
  double r_min = INFINITY, r_max = 0.0;
  for (std::size_t v = 0; v < n; ++v) {
    const double r = std::hypot(coordinates[3 * v + 1] - y, coordinates[3 * v + 2] - z);
    r_min = std::min(r_min, r);
    r_max = std::max(r_max, r);
  }
  if (!(r_min > 0.0) || r_max > 1.5 * r_min) return;
  const ParticleStore& particles = model_.simulation->particles();
  for (std::size_t i = 0; i < model_.simulation->n_owned(); ++i) {
    const Vec3& p = particles.position[i];
    const double radial = std::hypot(p.y() - y, p.z() - z);
    if (p.x() < x_min || p.x() > x_max || radial >= r_min) continue;
    std::ostringstream message;
    message << "grain " << particles.id[i] << " at (" << p.x() << ", " << p.y() << ", " << p.z()
            << ") m has its centre inside the pipe: " << radial << " m from its axis (y = " << y << ", z = " << z
            << "), whose outer radius is " << r_min
            << " m; the packing does not fit this pipe (its [dem.pipe] stand-in, or [fe.pipe] axis_position and "
               "outside_diameter)";
    throw std::invalid_argument(message.str());
  }
}

void CoupledSoil::attach_interface(const std::vector<std::int64_t>& triangles,
                                   const std::vector<double>& coordinates) {
  if (interface_ != nullptr) throw std::logic_error("the interface is attached already");
  if (triangles.empty() || triangles.size() % 3 != 0 || coordinates.size() % 3 != 0) {
    throw std::invalid_argument("interface: " + std::to_string(triangles.size()) + " triangle indices and " +
                                std::to_string(coordinates.size()) + " coordinates are not whole triangles/points");
  }
  const std::size_t n_vertices = coordinates.size() / 3;
  std::vector<TriangleSurface::Triangle> list(triangles.size() / 3);
  for (std::size_t t = 0; t < list.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::int64_t v = triangles[3 * t + k];
      if (v < 0 || std::size_t(v) >= n_vertices) {
        throw std::invalid_argument("interface triangle " + std::to_string(t) + " uses vertex " +
                                    std::to_string(v) + " of " + std::to_string(n_vertices));
      }
      list[t][k] = static_cast<std::uint32_t>(v);
    }
  }
  const Tube tube = tube_of(coordinates);
  if (!model_.simulation->distributed()) {
    refuse_surface_unlike_stand_in(coordinates, tube);
    refuse_grains_inside(coordinates, tube);
  } else {  // a grain inside the pipe is on one rank: every rank stops with its reason
    std::string error;
    try {
      refuse_surface_unlike_stand_in(coordinates, tube);
      refuse_grains_inside(coordinates, tube);
    } catch (const std::invalid_argument& e) {
      error = e.what();
    }
    Communicator::world().throw_together(error);
  }
  if (front_opening_radius_ > 0.0) {
    PlanarWall& front = model_.box->wall(2);
    front.set_opening(Vec3(front.point().x(), tube.y, tube.z), front_opening_radius_);
  }
  auto surface = std::make_unique<TriangleSurface>("interface", n_vertices, std::move(list),
                                                   model_.materials.interface);
  const std::vector<double> zero(coordinates.size(), 0.0);
  surface->set_vertices(coordinates.data(), zero.data());
  interface_ = static_cast<TriangleSurface*>(&model_.simulation->add_boundary(std::move(surface), /*external=*/true));
  forces_.assign(coordinates.size(), 0.0);
}

void CoupledSoil::prepare_step() {
  if (interface_ == nullptr) throw std::logic_error("prepare_step before attach_interface");
  model_.simulation->prepare_step();
}

const std::vector<double>& CoupledSoil::step(const double* positions, const double* velocities) {
  if (interface_ == nullptr) throw std::logic_error("step before attach_interface");
  interface_->set_vertices(positions, velocities);
  model_.simulation->finish_step();  // prepares first unless prepare_step() did
  const std::vector<Vec3>& f = interface_->vertex_forces();
  for (std::size_t v = 0; v < f.size(); ++v) {
    forces_[3 * v] = f[v].x();
    forces_[3 * v + 1] = f[v].y();
    forces_[3 * v + 2] = f[v].z();
  }
  return forces_;
}

void CoupledSoil::set_vertex_masses(std::vector<double> masses) {
  if (interface_ == nullptr || masses.size() != interface_->n_vertices())
    throw std::invalid_argument("CoupledSoil::set_vertex_masses: one mass per interface vertex, after attach_interface");
  vertex_masses_ = std::move(masses);
}

CoupledSoil::InterfaceStep CoupledSoil::interface_stable_step() const {
  InterfaceStep step;
  if (interface_ == nullptr || vertex_masses_.empty()) return step;
  const std::vector<double>& stiffness = interface_->vertex_stiffness();
  double largest = 0.0;  // max_v S_v / m_v
  for (std::size_t v = 0; v < stiffness.size(); ++v)
    if (const double ratio = stiffness[v] / vertex_masses_[v]; ratio > largest) {
      largest = ratio;
      step = {0.0, v, stiffness[v], vertex_masses_[v]};
    }
  step.dt = largest > 0.0 ? 2.0 / std::sqrt(largest) : INFINITY;
  return step;
}

}  // namespace fdcosim::dem
