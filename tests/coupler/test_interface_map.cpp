// The interface elements of paper section 2.3 (eq. 12 and its transpose).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "scripted_peers.hpp"
#include "fdcosim/coupler/interface_map.hpp"

namespace fdcosim::coupler {
namespace {

// The paper's pipe surface: 1248 outer-surface nodes and 1232 quads give
// 4 x 1232 = 4928 triangles over 1248 + 1232 = 2480 vertices.
TEST(InterfaceMap, PaperMeshCounts) {
  const InterfaceMap map(testing::cylinder_mesh(16, 77));
  EXPECT_EQ(map.n_nodes(), 1248u);
  EXPECT_EQ(map.n_quads(), 1232u);
  EXPECT_EQ(map.n_triangles(), 4928u);
  EXPECT_EQ(map.n_vertices(), 2480u);
}

// Eq. 12: the centre node is the mean of the four corners; the triangles
// keep the quad's outward orientation (normal pointing away from the axis).
TEST(InterfaceMap, CentreNodeAndOrientation) {
  const auto mesh = testing::cylinder_mesh(8, 2);
  const InterfaceMap map(mesh);
  std::vector<double> vertices(3 * map.n_vertices());
  map.nodes_to_vertices(mesh.coordinates.data(), vertices.data());
  for (std::size_t q = 0; q < map.n_quads(); ++q)
    for (int d = 0; d < 3; ++d) {
      double mean = 0.0;
      for (int k = 0; k < 4; ++k) mean += 0.25 * mesh.coordinates[3 * mesh.quads[4 * q + k] + d];
      EXPECT_NEAR(vertices[3 * (map.n_nodes() + q) + d], mean, 1e-15);
    }
  const auto& triangles = map.triangles();
  for (std::size_t t = 0; t < map.n_triangles(); ++t) {
    const double* a = &vertices[3 * triangles[3 * t]];
    const double* b = &vertices[3 * triangles[3 * t + 1]];
    const double* c = &vertices[3 * triangles[3 * t + 2]];
    const double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double normal[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]};
    const double radial[3] = {0.0, c[1], c[2]};  // the centre node's offset from the x axis
    EXPECT_GT(normal[1] * radial[1] + normal[2] * radial[2], 0.0) << "triangle " << t << " faces inwards";
  }
}

// The effective vertex masses bound the interface springs' eigenvalues on
// the nodes: for random springs K_v (a symmetric, diagonally dominant
// vertex matrix whose Gershgorin row sums are S_v) and random node masses,
// the largest eigenvalue of M^-1 T K_v T^T (power iteration on the
// symmetrised M^-1/2 T K T^T M^-1/2, converged to 1e-10) never exceeds
// max_v S_v / m_v. On a uniform mesh the bound is within a factor 4 of it
// (the row sums of the springs against the quarter shares of the centres).
TEST(InterfaceMap, VertexMassesBoundTheSpringsOnTheNodes) {
  const auto mesh = testing::cylinder_mesh(8, 3);
  const InterfaceMap map(mesh);
  const std::size_t n = map.n_nodes(), v = map.n_vertices();
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> node_masses(n);
    for (double& m : node_masses) m = trial == 0 ? 0.01 : 0.001 + 0.01 * uniform(random);
    // One axis of the springs: K_v = sum over random contacts between two
    // vertices of k [[1, -1], [-1, 1]]-like couplings plus a grounded part.
    std::vector<double> k(v * v, 0.0), row_sum(v, 0.0);
    for (std::size_t a = 0; a < v; ++a) k[a * v + a] = 1e6 * uniform(random);
    for (int c = 0; c < 40; ++c) {
      const std::size_t a = std::size_t(uniform(random) * v) % v, b = std::size_t(uniform(random) * v) % v;
      const double s = 1e6 * uniform(random);
      k[a * v + a] += s, k[b * v + b] += s, k[a * v + b] -= s, k[b * v + a] -= s;
    }
    for (std::size_t a = 0; a < v; ++a)
      for (std::size_t b = 0; b < v; ++b) row_sum[a] += std::abs(k[a * v + b]);
    const std::vector<double> m = map.vertex_masses(node_masses);
    double bound = 0.0;
    for (std::size_t a = 0; a < v; ++a) bound = std::max(bound, row_sum[a] / m[a]);
    // T as a dense n x v matrix from vertices_to_nodes on unit vectors (x only).
    std::vector<double> t(n * v, 0.0), unit(3 * v, 0.0), column(3 * n);
    for (std::size_t a = 0; a < v; ++a) {
      unit[3 * a] = 1.0;
      map.vertices_to_nodes(unit.data(), column.data());
      for (std::size_t i = 0; i < n; ++i) t[i * v + a] = column[3 * i];
      unit[3 * a] = 0.0;
    }
    std::vector<double> a_nodes(n * n, 0.0);  // M^-1/2 T K T^T M^-1/2
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        double sum = 0.0;
        for (std::size_t p = 0; p < v; ++p)
          if (t[i * v + p] != 0.0)
            for (std::size_t q = 0; q < v; ++q) sum += t[i * v + p] * k[p * v + q] * t[j * v + q];
        a_nodes[i * n + j] = sum / std::sqrt(node_masses[i] * node_masses[j]);
      }
    std::vector<double> x(n, 1.0), y(n);
    double lambda = 0.0;
    for (int iteration = 0; iteration < 5000; ++iteration) {
      double norm = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        y[i] = 0.0;
        for (std::size_t j = 0; j < n; ++j) y[i] += a_nodes[i * n + j] * x[j];
        norm += y[i] * y[i];
      }
      norm = std::sqrt(norm);
      for (std::size_t i = 0; i < n; ++i) x[i] = y[i] / norm;
      if (std::abs(norm - lambda) < 1e-10 * norm) break;
      lambda = norm;
    }
    EXPECT_LE(lambda, bound * (1.0 + 1e-9)) << "trial " << trial;
    if (trial == 0) {
      EXPECT_GT(lambda, bound / 4.0);
    }
  }
}

// Conservation: random vertex forces mapped to the nodes keep the total
// force and the total moment about the pipe axis (x). Every node force is a
// sum of at most 1 + 4 x 1/4 terms and the totals sum ~2500 terms, so the
// round-off bound is a few ulp of the largest partial sum times the number
// of terms: 8 eps x n_terms x sum|f| (resp. sum|r x f|).
TEST(InterfaceMap, TotalForceAndAxialMomentAreConserved) {
  const auto mesh = testing::cylinder_mesh(16, 77);
  const InterfaceMap map(mesh);
  std::vector<double> vertex_xyz(3 * map.n_vertices());
  map.nodes_to_vertices(mesh.coordinates.data(), vertex_xyz.data());
  std::mt19937_64 random(42);
  std::uniform_real_distribution<double> force(-50.0, 50.0);
  std::vector<double> vertex_force(3 * map.n_vertices()), node_force(3 * map.n_nodes());
  for (double& f : vertex_force) f = force(random);
  map.vertices_to_nodes(vertex_force.data(), node_force.data());

  auto totals = [](const std::vector<double>& xyz, const std::vector<double>& f, double* sum_f, double* moment,
                   double* scale_f, double* scale_m) {
    for (int d = 0; d < 3; ++d) sum_f[d] = 0.0;
    *moment = *scale_f = *scale_m = 0.0;
    for (std::size_t i = 0; i < f.size() / 3; ++i) {
      for (int d = 0; d < 3; ++d) sum_f[d] += f[3 * i + d];
      // moment about the x axis: y f_z - z f_y
      const double m = xyz[3 * i + 1] * f[3 * i + 2] - xyz[3 * i + 2] * f[3 * i + 1];
      *moment += m;
      *scale_f += std::abs(f[3 * i]) + std::abs(f[3 * i + 1]) + std::abs(f[3 * i + 2]);
      *scale_m += std::abs(xyz[3 * i + 1] * f[3 * i + 2]) + std::abs(xyz[3 * i + 2] * f[3 * i + 1]);
    }
  };
  double vertex_sum[3], vertex_moment, scale_f, scale_m, node_sum[3], node_moment, unused_f, unused_m;
  totals(vertex_xyz, vertex_force, vertex_sum, &vertex_moment, &scale_f, &scale_m);
  totals(mesh.coordinates, node_force, node_sum, &node_moment, &unused_f, &unused_m);
  const double eps = std::numeric_limits<double>::epsilon();
  const double n_terms = static_cast<double>(map.n_vertices());
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(node_sum[d], vertex_sum[d], 8 * eps * n_terms * scale_f) << "component " << d;
  EXPECT_NEAR(node_moment, vertex_moment, 8 * eps * n_terms * scale_m);
  // The check has teeth: a map that dropped the centre-node forces would
  // miss the moment by far more than the tolerance.
  double corners_only_moment = 0.0;
  for (std::size_t i = 0; i < map.n_nodes(); ++i)
    corners_only_moment += vertex_xyz[3 * i + 1] * vertex_force[3 * i + 2] - vertex_xyz[3 * i + 2] * vertex_force[3 * i + 1];
  EXPECT_GT(std::abs(corners_only_moment - vertex_moment), 1e3 * 8 * eps * n_terms * scale_m);
}

}  // namespace
}  // namespace fdcosim::coupler
