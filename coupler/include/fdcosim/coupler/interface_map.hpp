// The interface elements between the FE pipe surface and the DEM (paper
// section 2.3): every outer-surface quad of the FE mesh becomes four
// triangles around a temporary centre node X0 = (X1 + X2 + X3 + X4) / 4
// (eq. 12). The DEM sees the triangles; the FE sees its own nodes.
//
// Vertex numbering: vertex i < n_nodes is FE interface node i (hello order);
// vertex n_nodes + q is the centre node of quad q.
#pragma once

#include <cstdint>
#include <vector>

#include "fdcosim/protocol/messages.hpp"

namespace fdcosim::coupler {

class InterfaceMap {
 public:
  /// Throws protocol::DecodeError if the mesh is inconsistent.
  explicit InterfaceMap(const protocol::InterfaceMesh& mesh);

  std::size_t n_nodes() const { return n_nodes_; }
  std::size_t n_quads() const { return quads_.size() / 4; }
  std::size_t n_vertices() const { return n_nodes_ + n_quads(); }
  std::size_t n_triangles() const { return triangles_.size() / 3; }
  /// 3T vertex indices; quad (a, b, c, d) with centre m gives (a, b, m),
  /// (b, c, m), (c, d, m), (d, a, m): the quad's orientation is kept.
  const std::vector<std::int64_t>& triangles() const { return triangles_; }

  /// Positions or velocities (3 per entry) from the nodes to the triangle
  /// vertices: nodes copied, centre nodes by eq. 12. Velocities map the same
  /// way because eq. 12 is linear and constant in time.
  void nodes_to_vertices(const double* node_xyz, double* vertex_xyz) const;

  /// Forces (3 per entry) from the triangle vertices back to the nodes: the
  /// transpose of eq. 12, so each centre-node force goes 1/4 to each corner.
  /// Total force is kept exactly (up to round-off) and, because eq. 12 is
  /// linear, so is the total moment about any point or axis.
  void vertices_to_nodes(const double* vertex_force, double* node_force) const;

  /// Effective vertex masses m_v for the stability of the interface springs
  /// against the FE's lumped node masses M_n. With T the transpose of eq. 12
  /// (vertices_to_nodes) and S_v the Gershgorin row sum of the springs at
  /// vertex v (the DEM's sum over its contacts of N_v k), the springs' largest
  /// eigenvalue on the nodes, M^-1 T K T^T, is at most
  ///   max_n (sum_v T_nv S_v) / M_n <= max_v S_v max_{n: T_nv > 0} c_n / M_n,
  /// c_n = sum_v T_nv (1 plus a quarter per quad around the node), since
  /// every column of T sums to 1. So m_v = 1 / max_{n: T_nv > 0} (c_n / M_n),
  /// and an explicit exchange of those forces is stable for
  /// dt < 2 / sqrt(max_v S_v / m_v) (central differences, paper eq. 10).
  std::vector<double> vertex_masses(const std::vector<double>& node_masses) const;

 private:
  std::size_t n_nodes_;
  std::vector<std::int64_t> quads_;
  std::vector<std::int64_t> triangles_;
};

}  // namespace fdcosim::coupler
