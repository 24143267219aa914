// The stable step of the explicit scheme, paper eq. (10)-(11).
// - Gershgorin's theorem: the eq. (11) bound is never below the largest
//   eigenvalue of M^-1 K (Lanczos, converged to 1e-10, hence the 1e-8
//   margin), and on the paper mesh it is within a factor 2.5 of it (a
//   bound that wasted more would cost more FE substeps than the 1.6 of the
//   step it gives up, sqrt(2.5)).
// - Central differences are stable exactly up to dt = 2 / omega_max: a run
//   at 1.05 x the true critical step grows by ~1.9x per step in its highest
//   mode and must be stopped with a clear error; at 0.9 x it stays bounded.
// - A material that stiffens (4x at 1 % strain) halves the critical step:
//   re-evaluating eq. (10)-(11) on the tangent keeps the run stable by
//   lowering dt; without the re-evaluation the same run blows up.
// - A non-finite node stops the step that meets it, named.
#include "fe_test_support.hpp"

#include <fdcosim/fe/pipe_simulation.hpp>
#include <fdcosim/fe/strain_stiffening.hpp>
#include <fdcosim/fe/symmetric_tensor.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fdcosim::fe {
namespace {

void expect_bound_brackets_eigenvalue(PipeSimulation& simulation, double max_ratio) {
  const double dt_bound = simulation.stable_step_bound();
  const double dt_critical = simulation.critical_step();
  const double eigenvalue_ratio = std::pow(dt_critical / dt_bound, 2);  // lambda_bound / lambda_max
  EXPECT_GE(eigenvalue_ratio, 1.0 - 1e-8);
  EXPECT_LE(eigenvalue_ratio, max_ratio);
  ::testing::Test::RecordProperty("lambda_bound_over_lambda_max", std::to_string(eigenvalue_ratio));
}

TEST(StableStep, GershgorinBoundOnThePaperMesh) {
  PipeSimulation pulled(testing::settings_from("[fe]\n"));  // leading end pulled axially
  expect_bound_brackets_eigenvalue(pulled, 2.5);
  PipeSimulation free_pipe(testing::settings_from("[fe.supports]\nleading_end = \"free\"\n"));
  expect_bound_brackets_eigenvalue(free_pipe, 2.5);
}

TEST(StableStep, GershgorinBoundHoldsForQuadraticElementsAndThickWalls) {
  PipeSimulation quadratic(testing::settings_from(
      "[fe]\ndegree = 2\n[fe.pipe]\nlength = 0.4\nelements_around = 8\nelements_along = 4\n"));
  expect_bound_brackets_eigenvalue(quadratic, 10.0);
  PipeSimulation layered(testing::settings_from(
      "[fe.pipe]\nlength = 0.4\nelements_along = 8\nelements_through = 3\n"));
  expect_bound_brackets_eigenvalue(layered, 10.0);
}

// A short pipe hit by a sudden end force (every mode excited), undamped.
FeSettings step_loaded_pipe_with(const std::string& more, double damping_ratio = 0.0) {
  return testing::settings_from(R"(
[fe.pipe]
length = 0.5
elements_around = 8
elements_along = 10
[fe.supports]
leading_end = "free"
trailing_end = "fixed"
[fe.loads]
end_force = 1000.0
[fe.damping]
ratio = )" + std::to_string(damping_ratio) + "\n" + more);
}

FeSettings step_loaded_pipe(double damping_ratio) { return step_loaded_pipe_with("", damping_ratio); }

void run_steps(PipeSimulation& simulation, std::size_t steps) {
  for (std::size_t s = 0; s < steps; ++s) simulation.advance();
}

TEST(StableStep, RunAboveTheCriticalStepIsDetected) {
  for (double ratio : {0.0, 0.2}) {
    PipeSimulation simulation(step_loaded_pipe(ratio));
    simulation.set_time_step(1.05 * simulation.critical_step());
    try {
      run_steps(simulation, 3000);
      FAIL() << "a run at 1.05 x the critical step must blow up (damping ratio " << ratio << ")";
    } catch (const InstabilityError& error) {
      EXPECT_NE(std::string(error.what()).find("unstable"), std::string::npos);
      EXPECT_LT(simulation.solver().step_count(), 1000u);  // caught early, not after overflow
    }
  }
}

// [fe.timestep] basis = "eigenvalue" takes the step from Lanczos' largest
// eigenvalue: safety 1 is the critical step itself (the same computation,
// so to round-off), and the bound's step never exceeds it.
TEST(StableStep, TheEigenvalueBasisIsTheCriticalStep) {
  PipeSimulation critical(step_loaded_pipe_with("[fe.timestep]\nbasis = \"eigenvalue\"\nsafety = 1.0\n"));
  EXPECT_NEAR(critical.time_step() / critical.critical_step(), 1.0, 1e-12);
  EXPECT_NEAR(critical.last_stable_step() / critical.critical_step(), 1.0, 1e-12);
  PipeSimulation bound(step_loaded_pipe_with("[fe.timestep]\nsafety = 1.0\n"));
  EXPECT_LE(bound.time_step(), critical.time_step() * (1.0 + 1e-8));
}

// A NaN in the state (here a velocity at one node, as a NaN interface force
// would make) stops the step that meets it, naming the node and component.
TEST(StableStep, ANonFiniteNodeStopsTheStepNamingIt) {
  PipeSimulation simulation(testing::settings_from("[fe.supports]\nleading_end = \"free\"\n"));
  std::vector<double> velocity(simulation.model().n_dofs(), 0.0);
  velocity[3 * 5 + 1] = std::numeric_limits<double>::quiet_NaN();
  simulation.solver().set_initial_velocity(velocity);
  try {
    simulation.advance();
    FAIL() << "a NaN velocity passed a step";
  } catch (const InstabilityError& error) {
    EXPECT_NE(std::string(error.what()).find("node 5, component y"), std::string::npos) << error.what();
    EXPECT_EQ(simulation.solver().step_count(), 0u);  // stopped inside the first step
  }
}

TEST(StableStep, RunBelowTheCriticalStepStaysBounded) {
  PipeSimulation simulation(step_loaded_pipe(0.0));
  simulation.set_time_step(0.9 * simulation.critical_step());
  EXPECT_NO_THROW(run_steps(simulation, 3000));
  // Undamped step load: the end oscillates between 0 and twice the static
  // stretch F L / (E A); allow 2.2x for the higher modes.
  const double stretch = 1000.0 * 0.5 / (550e6 * simulation.model().cross_section_area);
  EXPECT_LT(std::abs(simulation.leading_end_displacement()), 2.2 * stretch);
}

FeSettings stiffening_pull(std::size_t recompute_every) {
  FeSettings settings = testing::settings_from(R"(
[fe.pipe]
length = 0.5
elements_around = 8
elements_along = 10
[fe.supports]
trailing_end = "fixed"
[fe.pull]
speed = 1.0
target_displacement = 0.005
[fe.damping]
ratio = 1.0
[fe.timestep]
recompute_every = )" + std::to_string(recompute_every) + "\n");
  settings.material = std::make_unique<StrainStiffening>(550e6, 0.46, 300.0);  // E 4x at 1 %
  return settings;
}

TEST(StableStep, StiffeningMaterialLowersTheStep) {
  PipeSimulation simulation(stiffening_pull(50));
  const double initial_dt = simulation.time_step();
  bool shrank = false;
  while (simulation.solver().time() < 0.006) shrank |= simulation.advance();
  EXPECT_TRUE(shrank);
  EXPECT_LT(simulation.time_step(), 0.7 * initial_dt);
  EXPECT_NEAR(simulation.leading_end_displacement(), 0.005, 1e-9);
}

TEST(StableStep, StiffeningMaterialWithoutReevaluationBlowsUp) {
  PipeSimulation simulation(stiffening_pull(100000000));
  EXPECT_THROW(
      {
        while (simulation.solver().time() < 0.006) simulation.advance();
      },
      InstabilityError);
}

}  // namespace
}  // namespace fdcosim::fe
