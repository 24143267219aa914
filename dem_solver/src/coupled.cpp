#include "fdcosim/dem/coupled.hpp"

#include <stdexcept>
#include <string>

namespace fdcosim::dem {

CoupledSoil::CoupledSoil(const SceneSettings& settings, const Packing& packing)
    : model_(make_scene_model(settings, packing, /*rigid_pipe=*/false, packing.box)) {}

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

}  // namespace fdcosim::dem
