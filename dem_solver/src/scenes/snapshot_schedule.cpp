#include "fdcosim/dem/scenes/snapshot_schedule.hpp"

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fdcosim::dem {

LeadingEnd::LeadingEnd(const std::vector<double>& reference_coordinates, double ring_tolerance) {
  if (reference_coordinates.empty() || reference_coordinates.size() % 3 != 0) {
    throw std::invalid_argument("leading end: " + std::to_string(reference_coordinates.size()) +
                                " coordinates are not whole points");
  }
  const std::size_t n_vertices = reference_coordinates.size() / 3;
  double largest_x = -std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < n_vertices; ++v) largest_x = std::max(largest_x, reference_coordinates[3 * v]);
  for (std::size_t v = 0; v < n_vertices; ++v) {
    if (reference_coordinates[3 * v] >= largest_x - ring_tolerance) {
      ring_.push_back(v);
      reference_x_.push_back(reference_coordinates[3 * v]);
    }
  }
}

double LeadingEnd::displacement(const double* positions) const {
  double sum = 0.0;
  for (std::size_t k = 0; k < ring_.size(); ++k) sum += positions[3 * ring_[k]] - reference_x_[k];
  return sum / double(ring_.size());
}

SnapshotSchedule::SnapshotSchedule(std::vector<double> displacements) : pending_(std::move(displacements)) {
  std::sort(pending_.begin(), pending_.end());
}

std::string SnapshotSchedule::after_step(double leading_end_displacement) {
  std::vector<std::string> reasons;
  if (!first_step_done_) {
    first_step_done_ = true;
    reasons.push_back("first_step");
  }
  if (!pull_started_ && leading_end_displacement > kPullStartThreshold) {
    pull_started_ = true;
    reasons.push_back("pull_start");
  }
  // Every target passed during this step (a fast pull may pass several).
  while (!pending_.empty() && leading_end_displacement >= pending_.front()) {
    std::ostringstream reason;
    reason << "displacement " << pending_.front() << " m";
    reasons.push_back(reason.str());
    pending_.erase(pending_.begin());
  }
  std::string joined;
  for (const std::string& r : reasons) joined += (joined.empty() ? "" : ", ") + r;
  return joined;
}

}  // namespace fdcosim::dem
