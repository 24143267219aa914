// The pipe's ring (ovalisation) stiffness against the thin-ring solution.
// Physics checked: a long tube squeezed between two opposite line loads P
// (N per m of length, at the crown and the invert) shortens its vertical
// diameter by ΔD = (π/4 − 2/π) P R³ / D_w (Timoshenko; R the mid-wall radius,
// D_w = E t³ / (12 (1 − ν²)) the wall's bending stiffness in cylindrical
// bending). This is what lets a buried flexible pipe ovalise and the soil
// arch over it: Hoeg's pressures (paper Table 3) depend on it.
// - Quadratic (27-node) elements, and trilinear ones with their Wilson-
//   Taylor incompatible modes (the default for degree 1): within 10 % of the
//   thin-ring value (the 16-sided mesh, the wall's t/R = 0.2, through which
//   the thin-ring value is itself about 5 % off, and the local indentation
//   under the line load).
// - Plain trilinear (8-node, the paper's) elements, one through the wall:
//   stiffer by shear locking (the 20 mm x 10 mm elements cannot bend without
//   shearing). The test states how much: between 2 and 10 times as stiff,
//   the range for linear hexahedra of aspect ratio 2 with nu = 0.46.
#include "fe_test_support.hpp"

#include <fdcosim/fe/pipe_simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace fdcosim::fe {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ΔD of the FE ring under line loads of `per_length` N/m, relaxed.
// `element` goes into [fe], `material` (optional) is a [fe.material] table.
double diameter_change(const std::string& element, double per_length, double& thin_ring,
                       const std::string& material = "") {
  PipeSimulation simulation(testing::settings_from(R"(
[fe]
)" + element + R"(
[fe.pipe]
length = 0.4
elements_along = 8
[fe.supports]
leading_end = "free"
trailing_end = "axial"
[fe.damping]
ratio = 1.0
)" + material));
  const PipeModel& model = simulation.model();
  const InterfaceMesh& mesh = model.interface;
  const std::size_t crown = nearest_line_around(mesh, 90.0), invert = nearest_line_around(mesh, 270.0);
  // The line load shared along the crown and the invert lines by the
  // lattice spacing (half at the two end nodes).
  std::vector<double> forces(3 * mesh.nodes.size(), 0.0);
  const double spacing = model.geometry.length / double(mesh.n_along_nodes - 1);
  for (std::size_t i = 0; i < mesh.n_along_nodes; ++i) {
    const double share = per_length * spacing * ((i == 0 || i + 1 == mesh.n_along_nodes) ? 0.5 : 1.0);
    forces[3 * (i * mesh.n_around + crown) + 2] = -share;
    forces[3 * (i * mesh.n_around + invert) + 2] = share;
  }
  for (std::size_t step = 0; step < 400000; ++step) {
    simulation.advance(forces.data());
    if (step > 1000 && simulation.relative_out_of_balance() < 1e-8) break;
  }
  EXPECT_LT(simulation.relative_out_of_balance(), 1e-6);
  const std::vector<double>& u = simulation.solver().displacement();
  const std::size_t middle = mesh.n_along_nodes / 2;
  const auto top = mesh.lattice_node(middle, crown), bottom = mesh.lattice_node(middle, invert);
  const double t = model.geometry.wall_thickness;
  const double radius = model.geometry.outside_diameter / 2.0 - t / 2.0;
  const double e = 550e6, nu = 0.46;
  const double wall_bending = e * t * t * t / (12.0 * (1.0 - nu * nu));
  thin_ring = (kPi / 4.0 - 2.0 / kPi) * per_length * radius * radius * radius / wall_bending;
  return u[3 * bottom + 2] - u[3 * top + 2];
}

TEST(RingBending, QuadraticElementsOvaliseAsTheThinRing) {
  double thin_ring = 0.0;
  const double change = diameter_change("degree = 2", 1000.0, thin_ring);
  std::printf("degree 2: diameter change %.4g m, thin ring %.4g m, ratio %.3f\n", change, thin_ring,
              change / thin_ring);
  EXPECT_NEAR(change / thin_ring, 1.0, 0.10);
}

TEST(RingBending, TrilinearElementsWithIncompatibleModesOvaliseAsTheThinRing) {
  double thin_ring = 0.0;
  const double change = diameter_change("degree = 1", 1000.0, thin_ring);
  std::printf("degree 1, incompatible modes: diameter change %.4g m, thin ring %.4g m, ratio %.3f\n", change,
              thin_ring, change / thin_ring);
  EXPECT_NEAR(change / thin_ring, 1.0, 0.10);
}

TEST(RingBending, PlainTrilinearElementsLockInBending) {
  double thin_ring = 0.0;
  const double change = diameter_change("degree = 1\nincompatible_modes = false", 1000.0, thin_ring);
  std::printf("degree 1, plain: diameter change %.4g m, thin ring %.4g m, ratio %.3f\n", change, thin_ring,
              change / thin_ring);
  EXPECT_GT(change / thin_ring, 0.1);
  EXPECT_LT(change / thin_ring, 0.5);
}

}  // namespace
}  // namespace fdcosim::fe

namespace fdcosim::fe {
namespace {

// The Newton path of the incompatible modes: the Kondner pipe (eq. 14,
// eta = 9) bent to wall strains of about 1e-3 has a secant modulus within
// 1 % of E_i, so it must ovalise as the linear pipe within 2 %; a mode
// solve that stopped short, or drifted from step to step, would not.
TEST(RingBending, KondnerPipeAtSmallStrainOvalisesAsTheLinearOne) {
  double thin_ring = 0.0;
  const double linear = diameter_change("degree = 1", 1000.0, thin_ring);
  const double kondner = diameter_change("degree = 1", 1000.0, thin_ring, R"(
[fe.material]
law = "kondner"
eta = 9.0
)");
  std::printf("degree 1, incompatible modes: kondner / linear diameter change %.4f\n", kondner / linear);
  EXPECT_GT(kondner / linear, 1.0);  // the law only softens
  EXPECT_LT(kondner / linear, 1.02);
}

}  // namespace
}  // namespace fdcosim::fe
