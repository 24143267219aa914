// Cundall's local non-viscous damping of the pipe nodes ([fe.damping] local),
// the damping the coupled pull-out uses so that the pipe does not ring
// against the grains (cases/pullout_quick/README.md).
// - It acts on the unbalanced force only: a pipe translating at constant
//   velocity with no force on it keeps that velocity to 1e-9 of it (the
//   round-off of f_int on the translated mesh is about 5e-11), where the
//   mass-proportional damping of eq. 9 at the paper pipe's c = 125 /s would
//   take 70 % of it over the same 10 ms. This is why it does not drag a
//   steady pull.
// - Free vibration in one mode: the unbalanced force is scaled by (1 - local)
//   while it drives the motion towards equilibrium and by (1 + local) while it
//   opposes it, so energy is conserved within each quarter cycle on the scaled
//   stiffness and the amplitude falls by sqrt((1 - local) / (1 + local)) every
//   half cycle (0.8165 for local = 0.2). Tolerance 2 %: the initial velocity
//   follows the continuum first mode, not the discrete one, and Poisson's
//   coupling to the radial modes mixes in a little of their faster decay.
// That it leaves the static solution where it was is checked with the other
// static solutions in test_static_relaxation.cpp.
#include "fe_test_support.hpp"

#include <fdcosim/fe/pipe_simulation.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fdcosim::fe {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(LocalDamping, DoesNotDragAnUnloadedTranslation) {
  PipeSimulation simulation(testing::settings_from(R"(
[fe.pipe]
length = 1.0
elements_around = 8
elements_along = 5
[fe.supports]
leading_end = "free"
trailing_end = "free"
[fe.damping]
ratio = 0.0
local = 0.5
)"));
  const std::size_t n = simulation.model().n_dofs();
  std::vector<double> velocity(n, 0.0);
  for (std::size_t d = 0; d < n; d += 3) velocity[d] = 0.075;  // the quick case's pull speed, along x
  simulation.solver().set_initial_velocity(velocity);
  for (int step = 0; step < 2000; ++step) simulation.advance();
  for (std::size_t d = 0; d < n; ++d)
    ASSERT_NEAR(simulation.solver().velocity()[d], velocity[d], 1e-9 * 0.075) << "dof " << d;
  EXPECT_NEAR(simulation.leading_end_displacement() / (0.075 * simulation.solver().time()), 1.0, 1e-9);
}

TEST(LocalDamping, FreeVibrationDecaysBySqrtOfOneMinusOverOnePlusEachHalfCycle) {
  const double local = 0.2;
  PipeSimulation simulation(testing::settings_from(R"(
[fe.pipe]
length = 1.0
elements_around = 8
elements_along = 20
[fe.supports]
leading_end = "free"
trailing_end = "axial"
[fe.damping]
ratio = 0.0
local = 0.2
)"));
  const PipeModel& model = simulation.model();
  const std::size_t n = model.n_dofs();
  std::vector<double> velocity(n, 0.0);
  // First axial mode of a bar held at x = 0 and free at x = L: sin(pi x / 2L).
  for (std::size_t node = 0; node < n / 3; ++node)
    velocity[3 * node] = 1e-3 * std::sin(kPi * model.reference_positions[3 * node] / (2.0 * 1.0));
  simulation.solver().set_initial_velocity(velocity);

  // Largest |u| of the leading end between successive zero crossings.
  std::vector<double> amplitudes;
  double previous = 0.0, largest = 0.0;
  for (int step = 0; step < 400000 && amplitudes.size() < 8; ++step) {
    simulation.advance();
    const double u = simulation.leading_end_displacement();
    if (step > 0 && u * previous < 0.0) {
      amplitudes.push_back(largest);
      largest = 0.0;
    }
    largest = std::max(largest, std::abs(u));
    previous = u;
  }
  ASSERT_GE(amplitudes.size(), 8u) << "fewer than 8 half cycles";
  const double expected = std::sqrt((1.0 - local) / (1.0 + local));
  // The first half cycle starts at u = 0 (a quarter cycle): compare from the second on.
  for (std::size_t k = 2; k < amplitudes.size(); ++k)
    EXPECT_NEAR(amplitudes[k] / amplitudes[k - 1], expected, 0.02 * expected) << "half cycle " << k;
}

}  // namespace
}  // namespace fdcosim::fe
