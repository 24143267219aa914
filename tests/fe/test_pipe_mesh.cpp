// The pipe mesh and the interface handed to the coupler.
// Geometry checks are exact up to round-off (1e-12 relative): the mesh is
// built from closed-form vertex positions, so counts, masses and areas must
// match the formulas for the discretised (polygonal) tube exactly.
#include <fdcosim/fe/pipe_model.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace fdcosim::fe {
namespace {

constexpr double pi = 3.14159265358979323846;

TEST(PipeMesh, PaperMeshHasThePapersCounts) {
  // Paper section 3.1: 1232 hexahedra of 5 cm x 2.25 cm; 16 x 77 x 1.
  const PipeModel model = build_pipe_model(PipeGeometry{}, 940.0);
  EXPECT_EQ(model.n_elements, 1232u);
  EXPECT_EQ(model.n_nodes, 2u * 16u * 78u);
  EXPECT_EQ(model.n_dofs(), 7488u);
  EXPECT_EQ(model.interface.nodes.size(), 1248u);
  EXPECT_EQ(model.interface.quads.size(), 1232u);
  EXPECT_EQ(model.leading_end_nodes.size(), 32u);
  EXPECT_EQ(model.trailing_end_nodes.size(), 32u);
  for (std::uint32_t n : model.leading_end_nodes) EXPECT_DOUBLE_EQ(model.reference_positions[3 * n], 3.85);
  // 5 cm along, 2.25 cm around the outside (pi D / 16).
  EXPECT_NEAR(3.85 / 77, 0.05, 1e-12);
  EXPECT_NEAR(pi * 0.1143 / 16, 0.0224, 1e-4);
}

TEST(PipeMesh, MassAndAreasAreThoseOfThePolygonalTube) {
  const PipeGeometry g;
  const PipeModel model = build_pipe_model(g, 940.0);
  const double ro = 0.5 * g.outside_diameter, ri = ro - g.wall_thickness;
  const double n = g.elements_around;
  const double polygon_area = 0.5 * n * std::sin(2 * pi / n) * (ro * ro - ri * ri);
  const double polygon_perimeter = 2 * n * ro * std::sin(pi / n);
  EXPECT_NEAR(model.cross_section_area / polygon_area, 1.0, 1e-12);
  EXPECT_NEAR(model.outer_perimeter / polygon_perimeter, 1.0, 1e-12);
  EXPECT_NEAR(model.total_mass() / (940.0 * polygon_area * g.length), 1.0, 1e-12);
  double face = 0.0;
  for (double w : model.leading_face_weights) face += w;
  EXPECT_NEAR(face / polygon_area, 1.0, 1e-12);
}

TEST(PipeMesh, InterfaceQuadsAreCounterClockwiseSeenFromOutside) {
  const PipeModel model = build_pipe_model(PipeGeometry{}, 940.0);
  const auto& p = model.reference_positions;
  const auto& nodes = model.interface.nodes;
  std::set<std::uint32_t> distinct(nodes.begin(), nodes.end());
  EXPECT_EQ(distinct.size(), nodes.size());
  for (const auto& quad : model.interface.quads) {
    double x[4][3];
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) x[k][c] = p[3 * nodes[quad[k]] + c];
    const double a[3] = {x[1][0] - x[0][0], x[1][1] - x[0][1], x[1][2] - x[0][2]};
    const double b[3] = {x[3][0] - x[0][0], x[3][1] - x[0][1], x[3][2] - x[0][2]};
    const double normal[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    const double centre_y = 0.25 * (x[0][1] + x[1][1] + x[2][1] + x[3][1]);
    const double centre_z = 0.25 * (x[0][2] + x[1][2] + x[2][2] + x[3][2]);
    EXPECT_GT(normal[1] * centre_y + normal[2] * centre_z, 0.0);  // outward
    EXPECT_NEAR(normal[0], 0.0, 1e-15);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(std::hypot(x[k][1], x[k][2]), 0.05715, 1e-12);  // on the outer circle
  }
}

TEST(PipeMesh, NamedLinesSitAtTheirAngles) {
  const PipeModel model = build_pipe_model(PipeGeometry{}, 940.0);
  const auto crown = model.interface.lattice_node(0, nearest_line_around(model.interface, 90.0));
  const auto invert = model.interface.lattice_node(0, nearest_line_around(model.interface, 270.0));
  EXPECT_NEAR(model.reference_positions[3 * crown + 2], 0.05715, 1e-12);   // top
  EXPECT_NEAR(model.reference_positions[3 * invert + 2], -0.05715, 1e-12); // bottom
}

TEST(PipeMesh, QuadraticElementsFollowTheCircle) {
  // With degree 2 the geometry is mapped on the cylinder (MappingQ2 on a
  // cylindrical manifold): the volume approaches the true annulus. A
  // quadratic arc over 22.5 degrees misses the circle's area by ~5e-5
  // (against 2.5 % for straight sides), hence 1e-4.
  PipeGeometry g;
  g.elements_along = 4;
  g.length = 0.4;
  g.degree = 2;  // incompatible modes unset: off for 27-node elements
  const PipeModel model = build_pipe_model(g, 1000.0);
  EXPECT_EQ(model.nodes_per_element, 27u);
  EXPECT_EQ(model.n_nodes, 3u * 32u * 9u);
  EXPECT_EQ(model.interface.nodes.size(), 32u * 9u);
  EXPECT_EQ(model.interface.quads.size(), 32u * 8u);
  const double ro = 0.05715, ri = ro - 0.0103;
  EXPECT_NEAR(model.cross_section_area / (pi * (ro * ro - ri * ri)), 1.0, 1e-4);
  for (double m : model.lumped_mass) EXPECT_GT(m, 0.0);  // row-sum lumping of Q2 stays positive
}

TEST(PipeMesh, RejectsImpossibleGeometry) {
  PipeGeometry g;
  g.wall_thickness = 0.06;
  EXPECT_THROW(build_pipe_model(g, 940.0), std::invalid_argument);
}

// The incompatible modes follow the degree unless set: on for the eight-node
// element, which locks without them, off for the 27-node one, and refused
// when asked for with degree 2.
TEST(PipeMesh, IncompatibleModesFollowTheDegreeUnlessSet) {
  PipeGeometry g;
  g.elements_along = 2;
  g.length = 0.1;
  EXPECT_FALSE(build_pipe_model(g, 940.0).enhanced_gradients.empty());
  g.incompatible_modes = false;
  EXPECT_TRUE(build_pipe_model(g, 940.0).enhanced_gradients.empty());
  g.degree = 2;
  g.incompatible_modes.reset();
  EXPECT_TRUE(build_pipe_model(g, 940.0).enhanced_gradients.empty());
  g.incompatible_modes = true;
  EXPECT_THROW(build_pipe_model(g, 940.0), std::invalid_argument);
}

}  // namespace
}  // namespace fdcosim::fe
