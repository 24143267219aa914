// The Love–Weber average stress from contact forces and branch vectors
// equals the traction on the boundary of a sample in equilibrium; here a
// simple cubic lattice of equal spheres under a known axial load, where both
// are known in closed form.
#include "fdcosim/dem/engine/stress_measure.hpp"

#include <gtest/gtest.h>

namespace fdcosim::dem {
namespace {

TEST(AverageStress, EqualsTheBoundaryTractionOfALoadedCubicLattice) {
  // n³ spheres of radius r on a cubic lattice of spacing 2r fill a box of
  // side L = 2 r n. Every x-row carries a compressive force F from the wall
  // at x = 0 to the wall at x = L: the wall stress is n² F / L² = F / (2r)².
  const int n = 4;
  const double r = 0.005, force = 2.0, side = 2 * r * n;
  AverageStressAccumulator accumulator;
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d row_origin(0.0, (2 * j + 1) * r, (2 * k + 1) * r);
      const Eigen::Vector3d first = row_origin + Eigen::Vector3d(r, 0, 0);
      const Eigen::Vector3d last = row_origin + Eigen::Vector3d((2 * n - 1) * r, 0, 0);
      // The sphere pushes the wall at x = 0 towards −x, the one at x = L towards +x.
      accumulator.add_boundary_contact(Eigen::Vector3d(-force, 0, 0), first, row_origin);
      accumulator.add_boundary_contact(Eigen::Vector3d(force, 0, 0), last,
                                       row_origin + Eigen::Vector3d(side, 0, 0));
      for (int i = 0; i + 1 < n; ++i)  // sphere i pushes sphere i+1 along +x
        accumulator.add_contact(Eigen::Vector3d(force, 0, 0), Eigen::Vector3d(2 * r, 0, 0));
    }
  const Eigen::Matrix3d stress = accumulator.stress(side * side * side);
  // Exact in equilibrium (the identity is algebraic): rounding only.
  EXPECT_NEAR(stress(0, 0), force / (4 * r * r), 1e-9 * force / (4 * r * r));
  EXPECT_NEAR(stress.cwiseAbs().sum() - std::abs(stress(0, 0)), 0.0, 1e-9);
  EXPECT_EQ(accumulator.n_contacts(), n * n * (n + 1));
  EXPECT_NEAR(accumulator.asymmetry(), 0.0, 1e-15);
}

TEST(AverageStress, ShearContactsGiveASymmetricStressAndFlagImbalance) {
  // One contact with a tangential force: f ⊗ l alone is not symmetric (the
  // pair is not in moment equilibrium); the symmetric part is returned and
  // the asymmetry reports the imbalance (here equal to the shear part: 1).
  AverageStressAccumulator accumulator;
  accumulator.add_contact(Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0));
  const Eigen::Matrix3d stress = accumulator.stress(1.0);
  EXPECT_DOUBLE_EQ(stress(0, 1), 0.5);
  EXPECT_DOUBLE_EQ(stress(1, 0), 0.5);
  EXPECT_DOUBLE_EQ(accumulator.asymmetry(), 1.0);
}

}  // namespace
}  // namespace fdcosim::dem
