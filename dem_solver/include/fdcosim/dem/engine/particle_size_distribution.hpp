// A particle-size distribution as a sieve table: rows (diameter m, percent
// passing by mass), the form of the paper's Figure 2 and of every
// laboratory grading curve.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace fdcosim::dem {

class ParticleSizeDistribution {
 public:
  struct Row {
    double diameter;         // m
    double percent_passing;  // % of the mass finer than `diameter`
  };

  /// Rows must have increasing diameters and non-decreasing percentages from
  /// 0 at the first row to 100 at the last (throws std::invalid_argument).
  explicit ParticleSizeDistribution(std::vector<Row> rows);

  /// A uniform distribution by number between d_min and d_max is not a sieve
  /// curve; this is the mass-passing curve of spheres whose diameters are
  /// spread uniformly by mass between the two (used by tests and benches).
  static ParticleSizeDistribution uniform_by_mass(double d_min, double d_max);

  const std::vector<Row>& rows() const { return rows_; }
  double min_diameter() const { return rows_.front().diameter; }
  double max_diameter() const { return rows_.back().diameter; }

  /// Fraction (0..1) of the mass finer than d, linear between the rows.
  double passing_fraction(double diameter) const;
  /// Diameter below which the given mass fraction lies (d50 for 0.5).
  double diameter_at_fraction(double fraction) const;

  /// Diameters of spheres whose volumes follow the curve by mass and add up
  /// to `solid_volume` exactly (the last small rounding is absorbed by a
  /// common scale factor, at most a part in 1e3 for a few hundred spheres).
  /// Within a row interval the mass is spread uniformly in diameter, so the
  /// number density there is proportional to d^-3. Deterministic for a seed.
  std::vector<double> sample_diameters(double solid_volume, std::uint64_t seed) const;

 private:
  std::vector<Row> rows_;
};

/// Mass-passing fraction of a set of sphere diameters at `diameter` (what a
/// sieve analysis of the packing would report).
double passing_fraction_of(const std::vector<double>& diameters, double diameter);

}  // namespace fdcosim::dem
