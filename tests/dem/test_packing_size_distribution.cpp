// Sampling sphere diameters from a sieve curve (diameter, % passing by mass).
// The physics checked: the sample's mass-passing curve reproduces the table
// (what a sieve analysis of the generated packing would show) and its solid
// volume is the one asked for, which fixes the porosity of the packing.
#include "fdcosim/dem/engine/particle_size_distribution.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace fdcosim::dem {
namespace {

constexpr double pi = 3.14159265358979323846;

// A three-segment sieve curve in the range of the scaled Fraser River sand.
ParticleSizeDistribution graded_sand() {
  return ParticleSizeDistribution({{4.0e-3, 0.0}, {6.0e-3, 20.0}, {8.0e-3, 60.0}, {12.0e-3, 100.0}});
}

TEST(PackingSizeDistribution, SolidVolumeIsExact) {
  const double volume = 2.0e-3;  // m³
  const std::vector<double> diameters = graded_sand().sample_diameters(volume, 3);
  double sum = 0.0;
  for (double d : diameters) sum += pi / 6.0 * d * d * d;
  // A common scale factor absorbs the rounding: only round-off remains.
  EXPECT_NEAR(sum / volume, 1.0, 1e-12);
}

TEST(PackingSizeDistribution, SieveCurveIsReproduced) {
  // About 4000 spheres. The per-interval mass is placed to within one sphere,
  // so the passing fraction at each row is within (one sphere's volume / total)
  // plus the common rescaling: below 1 % for this sample size. The tolerance
  // 1.5 percentage points is the "state" tolerance of a sieve analysis.
  const ParticleSizeDistribution psd = graded_sand();
  const std::vector<double> diameters = psd.sample_diameters(2.0e-3, 11);
  ASSERT_GT(diameters.size(), 2000u);
  for (const auto& row : psd.rows()) {
    EXPECT_NEAR(100.0 * passing_fraction_of(diameters, row.diameter), row.percent_passing, 1.5)
        << "at d = " << row.diameter;
  }
}

TEST(PackingSizeDistribution, MedianDiameterAndInterpolation) {
  const ParticleSizeDistribution psd = graded_sand();
  EXPECT_NEAR(psd.diameter_at_fraction(0.5), 7.5e-3, 1e-15);
  EXPECT_NEAR(psd.passing_fraction(7.0e-3), 0.40, 1e-12);
}

TEST(PackingSizeDistribution, SameSeedSameSample) {
  EXPECT_EQ(graded_sand().sample_diameters(1e-3, 5), graded_sand().sample_diameters(1e-3, 5));
}

TEST(PackingSizeDistribution, RejectsTablesThatAreNotSieveCurves) {
  using Rows = std::vector<ParticleSizeDistribution::Row>;
  EXPECT_THROW(ParticleSizeDistribution(Rows{{1e-3, 0.0}}), std::invalid_argument);
  EXPECT_THROW(ParticleSizeDistribution(Rows{{2e-3, 0.0}, {1e-3, 100.0}}), std::invalid_argument);
  EXPECT_THROW(ParticleSizeDistribution(Rows{{1e-3, 10.0}, {2e-3, 100.0}}), std::invalid_argument);
  EXPECT_THROW(ParticleSizeDistribution(Rows{{1e-3, 0.0}, {2e-3, 60.0}, {3e-3, 50.0}, {4e-3, 100.0}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace fdcosim::dem
