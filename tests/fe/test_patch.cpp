// Patch test: a displacement field linear in X (constant strain) must be an
// exact equilibrium state of the discretisation: the internal force vanishes
// at every node not on the boundary, for curved (trapezoidal) hexahedra,
// both element degrees, the eight-node element with and without its
// incompatible modes (whose Taylor form must leave them at zero for a
// uniform strain), both kinematics and every material law (the stress
// is the same at every quadrature point). Exact up to round-off: the
// tolerance 1e-10 of the largest nodal force is about 1e6 x machine epsilon,
// allowing for sums over the 27 nodes of an element and 8 elements per node.
// The strain energy u . f_int / 2 must equal the volume times the closed
// form of the energy density of the uniform state (linear law, 1e-10).
#include <fdcosim/fe/internal_force.hpp>
#include <fdcosim/fe/kondner_hyperbolic.hpp>
#include <fdcosim/fe/linear_elastic.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace fdcosim::fe {
namespace {

constexpr double gradient[3][3] = {{1.2e-3, -0.4e-3, 0.7e-3}, {0.3e-3, -0.5e-3, 0.2e-3}, {-0.6e-3, 0.1e-3, 0.9e-3}};

PipeModel patch_mesh(unsigned degree, bool incompatible_modes = true) {
  PipeGeometry g;
  g.incompatible_modes = degree == 1 && incompatible_modes;
  g.length = 0.3;
  g.elements_around = 6;
  g.elements_along = 3;
  g.elements_through = 3;  // interior nodes inside the wall
  g.degree = degree;
  return build_pipe_model(g, 940.0);
}

bool on_boundary(const PipeModel& model, std::size_t n) {
  const double* p = &model.reference_positions[3 * n];
  const double r = std::hypot(p[1], p[2]);
  const double ro = 0.5 * model.geometry.outside_diameter, ri = ro - model.geometry.wall_thickness;
  return p[0] < 1e-12 || p[0] > model.geometry.length - 1e-12 || r > ro - 1e-9 || r < ri + 1e-9;
}

void expect_patch_passes(const PipeModel& model, const Material& law, Kinematics kinematics) {
  std::vector<double> u(model.n_dofs()), f(model.n_dofs());
  for (std::size_t n = 0; n < model.n_nodes; ++n)
    for (int i = 0; i < 3; ++i) {
      u[3 * n + i] = 1e-4 * (i + 1);  // a rigid translation on top
      for (int j = 0; j < 3; ++j) u[3 * n + i] += gradient[i][j] * model.reference_positions[3 * n + j];
    }
  InternalForce internal(model, law, kinematics);
  internal.compute(u.data(), f.data());
  double largest = 0.0;
  for (double value : f) largest = std::max(largest, std::abs(value));
  ASSERT_GT(largest, 0.0);
  std::size_t n_interior = 0;
  for (std::size_t n = 0; n < model.n_nodes; ++n) {
    if (on_boundary(model, n)) continue;
    ++n_interior;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[3 * n + i] / largest, 0.0, 1e-10) << law.name() << " node " << n;
  }
  EXPECT_GT(n_interior, 0u);
}

TEST(PatchTest, LinearFieldIsInEquilibriumForEveryLawDegreeAndKinematics) {
  const LinearElastic linear(550e6, 0.46);
  const KondnerHyperbolic kondner(550e6, 0.46, 9.0);
  for (const auto& [degree, modes] : {std::pair{1u, true}, std::pair{1u, false}, std::pair{2u, false}}) {
    const PipeModel model = patch_mesh(degree, modes);
    for (const Material* law : {static_cast<const Material*>(&linear), static_cast<const Material*>(&kondner)})
      for (Kinematics kinematics : {Kinematics::small_strain, Kinematics::finite_strain}) {
        SCOPED_TRACE("degree " + std::to_string(degree) + (modes ? " with incompatible modes, " : ", ") + law->name() +
                     (kinematics == Kinematics::finite_strain ? ", finite strain" : ", small strain"));
        expect_patch_passes(model, *law, kinematics);
      }
  }
}

TEST(PatchTest, StrainEnergyOfTheUniformStateIsExact) {
  const LinearElastic linear(550e6, 0.46);
  const PipeModel model = patch_mesh(1);
  std::vector<double> u(model.n_dofs()), f(model.n_dofs());
  for (std::size_t n = 0; n < model.n_nodes; ++n)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) u[3 * n + i] += gradient[i][j] * model.reference_positions[3 * n + j];
  InternalForce internal(model, linear, Kinematics::small_strain);
  internal.compute(u.data(), f.data());
  double energy = 0.0;
  for (std::size_t d = 0; d < u.size(); ++d) energy += 0.5 * u[d] * f[d];
  const Sym6 eps{gradient[0][0], gradient[1][1], gradient[2][2], 0.5 * (gradient[1][2] + gradient[2][1]),
                 0.5 * (gradient[0][2] + gradient[2][0]), 0.5 * (gradient[0][1] + gradient[1][0])};
  const double density = 0.5 * double_contraction(linear.stress(eps, nullptr), eps);
  const double volume = model.cross_section_area * model.geometry.length;
  EXPECT_NEAR(energy / (density * volume), 1.0, 1e-10);
}

TEST(PatchTest, RigidRotationIsStressFreeUnderFiniteStrain) {
  // A finite rotation (30 degrees about x) has E = 0 under total Lagrangian
  // kinematics: zero internal force everywhere, up to round-off.
  const LinearElastic linear(550e6, 0.46);
  const PipeModel model = patch_mesh(1);
  const double angle = 3.14159265358979323846 / 6, c = std::cos(angle), s = std::sin(angle);
  std::vector<double> u(model.n_dofs()), f(model.n_dofs());
  for (std::size_t n = 0; n < model.n_nodes; ++n) {
    const double* p = &model.reference_positions[3 * n];
    u[3 * n + 1] = c * p[1] - s * p[2] - p[1];
    u[3 * n + 2] = s * p[1] + c * p[2] - p[2];
  }
  InternalForce internal(model, linear, Kinematics::finite_strain);
  internal.compute(u.data(), f.data());
  for (double value : f) EXPECT_NEAR(value, 0.0, 1e-9 * 550e6 * model.cross_section_area);
}

}  // namespace
}  // namespace fdcosim::fe
