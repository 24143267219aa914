// Closest point of a triangle to a point, with its feature and shape
// functions (the N_i of paper eq. 13). Pure geometry: the answers are exact up
// to round-off, so tolerances are a few ulps of the coordinates (1e-12 m for
// unit-sized triangles).
#include "fdcosim/dem/engine/triangle_geometry.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fdcosim::dem {
namespace {

const Eigen::Vector3d a(0.0, 0.0, 0.0);
const Eigen::Vector3d b(1.0, 0.0, 0.0);
const Eigen::Vector3d c(0.0, 1.0, 0.0);

TEST(TriangleGeometry, PointAboveFaceProjectsOntoIt) {
  const auto closest = closest_point_on_triangle({0.2, 0.3, 0.5}, a, b, c);
  EXPECT_EQ(closest.feature, TriangleFeature::face);
  EXPECT_NEAR((closest.point - Eigen::Vector3d(0.2, 0.3, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(closest.shape[0], 0.5, 1e-12);
  EXPECT_NEAR(closest.shape[1], 0.2, 1e-12);
  EXPECT_NEAR(closest.shape[2], 0.3, 1e-12);
}

TEST(TriangleGeometry, EdgeAndVertexRegions) {
  // Beyond edge bc (edge 1): the foot is the point of bc nearest in the plane.
  const auto edge = closest_point_on_triangle({0.8, 0.8, 0.1}, a, b, c);
  EXPECT_EQ(edge.feature, TriangleFeature::edge);
  EXPECT_EQ(edge.feature_index, 1);
  EXPECT_NEAR((edge.point - Eigen::Vector3d(0.5, 0.5, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(edge.shape[1], 0.5, 1e-12);
  EXPECT_NEAR(edge.shape[2], 0.5, 1e-12);
  // Behind vertex a.
  const auto vertex = closest_point_on_triangle({-0.3, -0.2, 0.4}, a, b, c);
  EXPECT_EQ(vertex.feature, TriangleFeature::vertex);
  EXPECT_EQ(vertex.feature_index, 0);
  EXPECT_NEAR(vertex.shape[0], 1.0, 0.0);
  // Edge ca (edge 2 runs from c to a): shape functions on c and a only.
  const auto edge2 = closest_point_on_triangle({-0.5, 0.25, 0.0}, a, b, c);
  EXPECT_EQ(edge2.feature, TriangleFeature::edge);
  EXPECT_EQ(edge2.feature_index, 2);
  EXPECT_NEAR(edge2.shape[0], 0.75, 1e-12);
  EXPECT_NEAR(edge2.shape[2], 0.25, 1e-12);
}

// Against brute force: no point of a fine sampling of the triangle is nearer
// than the closest point (to within the sampling's own resolution, which can
// only make the sampled distance larger), and the shape functions reproduce
// the point (sum N_i x_i).
TEST(TriangleGeometry, NoSampledPointIsNearerAndShapeFunctionsInterpolate) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.5);
  const Eigen::Vector3d p0(0.1, -0.2, 0.3), p1(1.2, 0.1, -0.1), p2(0.4, 0.9, 0.2);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d p(coordinate(random), coordinate(random), coordinate(random));
    const auto closest = closest_point_on_triangle(p, p0, p1, p2);
    const Eigen::Vector3d interpolated =
        closest.shape[0] * p0 + closest.shape[1] * p1 + closest.shape[2] * p2;
    EXPECT_NEAR((interpolated - closest.point).norm(), 0.0, 1e-12);
    EXPECT_NEAR(closest.shape[0] + closest.shape[1] + closest.shape[2], 1.0, 1e-12);
    const double distance = (p - closest.point).norm();
    const int n = 60;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        const Eigen::Vector3d q = (1 - u - v) * p0 + u * p1 + v * p2;
        ASSERT_GE((p - q).norm(), distance - 1e-12);
      }
    }
  }
}

TEST(TriangleGeometry, DegenerateTriangleFallsBackToItsEdges) {
  const auto closest =
      closest_point_on_triangle({0.5, 1.0, 0.0}, a, b, Eigen::Vector3d(2.0, 0.0, 0.0));
  EXPECT_NEAR((closest.point - Eigen::Vector3d(0.5, 0.0, 0.0)).norm(), 0.0, 1e-12);
}

TEST(TriangleGeometry, SegmentCrossingInsideButNotOutside) {
  double t = -1.0;
  EXPECT_TRUE(segment_crosses_triangle({0.2, 0.2, 1.0}, {0.2, 0.2, -1.0}, a, b, c, &t));
  EXPECT_NEAR(t, 0.5, 1e-12);
  EXPECT_FALSE(segment_crosses_triangle({0.8, 0.8, 1.0}, {0.8, 0.8, -1.0}, a, b, c));
  EXPECT_FALSE(segment_crosses_triangle({0.2, 0.2, 1.0}, {0.2, 0.2, 0.5}, a, b, c));
}

}  // namespace
}  // namespace fdcosim::dem
