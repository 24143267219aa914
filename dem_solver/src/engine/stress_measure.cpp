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

}  // namespace fdcosim::dem
