#include "fdcosim/dem/engine/triangle_geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fdcosim::dem {

namespace {

ClosestPointOnTriangle on_vertex(const Eigen::Vector3d& x, int index) {
  ClosestPointOnTriangle result{x, {0.0, 0.0, 0.0}, TriangleFeature::vertex, index};
  result.shape[index] = 1.0;
  return result;
}

// Point on edge `index` (vertex index -> index+1) at parameter t in (0, 1).
ClosestPointOnTriangle on_edge(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int index,
                               double t) {
  ClosestPointOnTriangle result{from + t * (to - from), {0.0, 0.0, 0.0}, TriangleFeature::edge,
                                index};
  result.shape[index] = 1.0 - t;
  result.shape[(index + 1) % 3] = t;
  return result;
}

// Closest point of the three edges, for degenerate (zero-area) triangles.
ClosestPointOnTriangle closest_on_edges(const Eigen::Vector3d& p,
                                        const std::array<Eigen::Vector3d, 3>& x) {
  ClosestPointOnTriangle best{};
  double best_distance = INFINITY;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& from = x[k];
    const Eigen::Vector3d& to = x[(k + 1) % 3];
    const Eigen::Vector3d edge = to - from;
    const double length2 = edge.squaredNorm();
    const double t = length2 > 0.0 ? std::clamp((p - from).dot(edge) / length2, 0.0, 1.0) : 0.0;
    ClosestPointOnTriangle candidate = t <= 0.0   ? on_vertex(from, k)
                                       : t >= 1.0 ? on_vertex(to, (k + 1) % 3)
                                                  : on_edge(from, to, k, t);
    const double distance = (candidate.point - p).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

}  // namespace

ClosestPointOnTriangle closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  if (ab.cross(ac).squaredNorm() <= 1e-30 * ab.squaredNorm() * ac.squaredNorm()) {
    return closest_on_edges(p, {a, b, c});
  }
  // Vertex region of a.
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return on_vertex(a, 0);
  // Vertex region of b.
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return on_vertex(b, 1);
  // Edge region ab (edge 0).
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return on_edge(a, b, 0, d1 / (d1 - d3));
  // Vertex region of c.
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return on_vertex(c, 2);
  // Edge region ca (edge 2 runs c -> a).
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return on_edge(c, a, 2, d6 / (d6 - d2));
  // Edge region bc (edge 1).
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return on_edge(b, c, 1, (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  // Face region.
  const double denominator = 1.0 / (va + vb + vc);
  const double v = vb * denominator;
  const double w = vc * denominator;
  return {a + v * ab + w * ac, {1.0 - v - w, v, w}, TriangleFeature::face, -1};
}

bool segment_crosses_triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, double* crossing_parameter) {
  const Eigen::Vector3d normal = (b - a).cross(c - a);
  const double side0 = normal.dot(p0 - a);
  const double side1 = normal.dot(p1 - a);
  // The segment must go from one side of the plane strictly to the other.
  if ((side0 > 0.0 && side1 > 0.0) || (side0 < 0.0 && side1 < 0.0) || side0 == side1) return false;
  const double t = side0 / (side0 - side1);
  const Eigen::Vector3d x = p0 + t * (p1 - p0);
  // Inside test: x is on the inner side of all three edges.
  const Eigen::Vector3d n0 = (b - a).cross(x - a);
  const Eigen::Vector3d n1 = (c - b).cross(x - b);
  const Eigen::Vector3d n2 = (a - c).cross(x - c);
  if (n0.dot(normal) < 0.0 || n1.dot(normal) < 0.0 || n2.dot(normal) < 0.0) return false;
  if (crossing_parameter != nullptr) *crossing_parameter = t;
  return true;
}

}  // namespace fdcosim::dem
