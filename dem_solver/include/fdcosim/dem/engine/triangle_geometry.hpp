// Point–triangle geometry for sphere–triangle contacts: the closest point of a
// triangle to a sphere centre, the feature (face, edge or vertex) it lies on
// and its barycentric coordinates, which are the linear triangle shape
// functions N_i at the contact point (paper eq. 13).
#pragma once

#include <Eigen/Core>

#include <array>

namespace fdcosim::dem {

/// Which part of a triangle the closest point lies on.
enum class TriangleFeature : unsigned char { face, edge, vertex };

/// The closest point of a triangle to a query point.
struct ClosestPointOnTriangle {
  Eigen::Vector3d point;
  /// Barycentric coordinates (shape functions N_0, N_1, N_2): point = sum N_i x_i,
  /// each N_i in [0, 1], summing to 1.
  std::array<double, 3> shape;
  TriangleFeature feature;
  /// For an edge: the edge index k joins vertices k and (k+1)%3. For a vertex:
  /// the vertex index. Unused for the face.
  int feature_index;
};

/// Closest point of triangle (a, b, c) to p, by Voronoi regions of the
/// triangle's features (Ericson, Real-Time Collision Detection, §5.1.5). A
/// degenerate triangle (zero area) is handled through its edges.
ClosestPointOnTriangle closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c);

/// Where a segment p0 -> p1 crosses the plane of triangle (a, b, c) inside the
/// triangle: true and the segment parameter in [0, 1] at the crossing, or
/// false. Used to detect a particle centre passing through a surface.
bool segment_crosses_triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, double* crossing_parameter = nullptr);

}  // namespace fdcosim::dem
