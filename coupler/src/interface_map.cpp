#include "fdcosim/coupler/interface_map.hpp"

#include <algorithm>
#include <stdexcept>

namespace fdcosim::coupler {

InterfaceMap::InterfaceMap(const protocol::InterfaceMesh& mesh) : n_nodes_(mesh.n_nodes()), quads_(mesh.quads) {
  mesh.validate();
  triangles_.reserve(3 * 4 * n_quads());
  for (std::size_t q = 0; q < n_quads(); ++q) {
    const auto centre = static_cast<std::int64_t>(n_nodes_ + q);
    for (int k = 0; k < 4; ++k) {
      triangles_.push_back(quads_[4 * q + k]);
      triangles_.push_back(quads_[4 * q + (k + 1) % 4]);
      triangles_.push_back(centre);
    }
  }
}

void InterfaceMap::nodes_to_vertices(const double* node_xyz, double* vertex_xyz) const {
  std::copy(node_xyz, node_xyz + 3 * n_nodes_, vertex_xyz);
  for (std::size_t q = 0; q < n_quads(); ++q) {
    const std::int64_t* corner = &quads_[4 * q];
    double* centre = vertex_xyz + 3 * (n_nodes_ + q);
    for (int d = 0; d < 3; ++d)  // paper eq. (12)
      centre[d] = 0.25 * (node_xyz[3 * corner[0] + d] + node_xyz[3 * corner[1] + d] + node_xyz[3 * corner[2] + d] +
                          node_xyz[3 * corner[3] + d]);
  }
}

void InterfaceMap::vertices_to_nodes(const double* vertex_force, double* node_force) const {
  std::copy(vertex_force, vertex_force + 3 * n_nodes_, node_force);
  for (std::size_t q = 0; q < n_quads(); ++q) {
    const std::int64_t* corner = &quads_[4 * q];
    const double* centre = vertex_force + 3 * (n_nodes_ + q);
    for (int k = 0; k < 4; ++k)  // transpose of eq. (12)
      for (int d = 0; d < 3; ++d) node_force[3 * corner[k] + d] += 0.25 * centre[d];
  }
}

std::vector<double> InterfaceMap::vertex_masses(const std::vector<double>& node_masses) const {
  if (node_masses.size() != n_nodes_) throw std::invalid_argument("InterfaceMap::vertex_masses: one mass per node expected");
  std::vector<double> share(n_nodes_, 1.0);  // c_n = sum_v T_nv
  for (std::size_t q = 0; q < n_quads(); ++q)
    for (int k = 0; k < 4; ++k) share[quads_[4 * q + k]] += 0.25;
  std::vector<double> masses(n_vertices());
  for (std::size_t n = 0; n < n_nodes_; ++n) masses[n] = node_masses[n] / share[n];
  for (std::size_t q = 0; q < n_quads(); ++q) {
    double largest = 0.0;  // max over the corners of c_n / M_n
    for (int k = 0; k < 4; ++k) {
      const auto n = quads_[4 * q + k];
      largest = std::max(largest, share[n] / node_masses[n]);
    }
    masses[n_nodes_ + q] = 1.0 / largest;
  }
  return masses;
}

}  // namespace fdcosim::coupler
