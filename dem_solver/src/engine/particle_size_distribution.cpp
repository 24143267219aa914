#include "fdcosim/dem/engine/particle_size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fdcosim::dem {

namespace {

constexpr double pi = 3.14159265358979323846;

double sphere_volume(double diameter) { return pi / 6.0 * diameter * diameter * diameter; }

// Diameter drawn from a number density proportional to d^-3 on [a, b], which
// spreads the mass uniformly in d (inverse of its cumulative distribution).
double draw_inverse_cube(double a, double b, double u) {
  if (b <= a) return a;
  const double inv_a2 = 1.0 / (a * a);
  const double inv_b2 = 1.0 / (b * b);
  return 1.0 / std::sqrt(inv_a2 - u * (inv_a2 - inv_b2));
}

}  // namespace

ParticleSizeDistribution::ParticleSizeDistribution(std::vector<Row> rows) : rows_(std::move(rows)) {
  if (rows_.size() < 2) throw std::invalid_argument("a size distribution needs at least two rows");
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const Row& row = rows_[i];
    if (!(row.diameter > 0.0)) {
      throw std::invalid_argument("size distribution row " + std::to_string(i + 1) +
                                  ": diameter must be > 0");
    }
    if (i > 0 && !(row.diameter > rows_[i - 1].diameter)) {
      throw std::invalid_argument("size distribution row " + std::to_string(i + 1) +
                                  ": diameters must increase");
    }
    if (i > 0 && row.percent_passing < rows_[i - 1].percent_passing) {
      throw std::invalid_argument("size distribution row " + std::to_string(i + 1) +
                                  ": percent passing must not decrease");
    }
  }
  if (rows_.front().percent_passing != 0.0 || rows_.back().percent_passing != 100.0) {
    throw std::invalid_argument(
        "size distribution: percent passing must start at 0 and end at 100 (got " +
        std::to_string(rows_.front().percent_passing) + " and " +
        std::to_string(rows_.back().percent_passing) + ")");
  }
}

ParticleSizeDistribution ParticleSizeDistribution::uniform_by_mass(double d_min, double d_max) {
  return ParticleSizeDistribution({{d_min, 0.0}, {d_max, 100.0}});
}

double ParticleSizeDistribution::passing_fraction(double diameter) const {
  if (diameter <= rows_.front().diameter) return rows_.front().percent_passing / 100.0;
  if (diameter >= rows_.back().diameter) return 1.0;
  const auto upper = std::upper_bound(rows_.begin(), rows_.end(), diameter,
                                      [](double d, const Row& row) { return d < row.diameter; });
  const Row& hi = *upper;
  const Row& lo = *(upper - 1);
  const double t = (diameter - lo.diameter) / (hi.diameter - lo.diameter);
  return (lo.percent_passing + t * (hi.percent_passing - lo.percent_passing)) / 100.0;
}

double ParticleSizeDistribution::diameter_at_fraction(double fraction) const {
  const double percent = std::clamp(fraction, 0.0, 1.0) * 100.0;
  for (std::size_t i = 1; i < rows_.size(); ++i) {
    if (rows_[i].percent_passing >= percent && rows_[i].percent_passing > rows_[i - 1].percent_passing) {
      const double t = (percent - rows_[i - 1].percent_passing) /
                       (rows_[i].percent_passing - rows_[i - 1].percent_passing);
      return rows_[i - 1].diameter + std::max(0.0, t) * (rows_[i].diameter - rows_[i - 1].diameter);
    }
  }
  return rows_.back().diameter;
}

std::vector<double> ParticleSizeDistribution::sample_diameters(double solid_volume,
                                                               std::uint64_t seed) const {
  if (!(solid_volume > 0.0)) throw std::invalid_argument("solid volume must be > 0");
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> diameters;
  double placed_volume = 0.0;
  double target_volume = 0.0;
  for (std::size_t i = 1; i < rows_.size(); ++i) {
    const double fraction = (rows_[i].percent_passing - rows_[i - 1].percent_passing) / 100.0;
    if (fraction <= 0.0) continue;
    // Each interval receives its share of the mass. The running total (not
    // per interval) is compared, so rounding never accumulates: a sphere is
    // added while it brings the placed volume closer to the target.
    target_volume += fraction * solid_volume;
    for (;;) {
      const double d = draw_inverse_cube(rows_[i - 1].diameter, rows_[i].diameter, unit(random));
      const double v = sphere_volume(d);
      if (placed_volume + 0.5 * v > target_volume) break;
      diameters.push_back(d);
      placed_volume += v;
    }
  }
  if (diameters.empty()) {
    throw std::invalid_argument("solid volume is smaller than one particle of the distribution");
  }
  const double scale = std::cbrt(solid_volume / placed_volume);
  for (double& d : diameters) d *= scale;
  // Largest first: a cloud inserts the hard-to-place spheres while there is room.
  std::sort(diameters.begin(), diameters.end(), std::greater<>());
  return diameters;
}

double passing_fraction_of(const std::vector<double>& diameters, double diameter) {
  double finer = 0.0;
  double total = 0.0;
  for (double d : diameters) {
    const double v = sphere_volume(d);
    total += v;
    if (d <= diameter) finer += v;
  }
  return total > 0.0 ? finer / total : 0.0;
}

}  // namespace fdcosim::dem
