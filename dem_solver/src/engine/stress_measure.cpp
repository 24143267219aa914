#include "fdcosim/dem/engine/stress_measure.hpp"

namespace fdcosim::dem {

Eigen::Matrix3d AverageStressAccumulator::stress(double volume) const {
  return 0.5 * (moment_sum_ + moment_sum_.transpose()) / volume;
}

double AverageStressAccumulator::asymmetry() const {
  const Eigen::Matrix3d symmetric = 0.5 * (moment_sum_ + moment_sum_.transpose());
  const Eigen::Matrix3d antisymmetric = 0.5 * (moment_sum_ - moment_sum_.transpose());
  const double scale = symmetric.cwiseAbs().maxCoeff();
  return scale > 0.0 ? antisymmetric.cwiseAbs().maxCoeff() / scale : 0.0;
}

void AverageStressAccumulator::sum_over(Communicator& communicator) {
  double sums[10];
  for (int k = 0; k < 9; ++k) sums[k] = moment_sum_(k / 3, k % 3);
  sums[9] = static_cast<double>(n_contacts_);
  communicator.sum(sums, 10);
  for (int k = 0; k < 9; ++k) moment_sum_(k / 3, k % 3) = sums[k];
  n_contacts_ = static_cast<long>(sums[9] + 0.5);
}

}  // namespace fdcosim::dem
