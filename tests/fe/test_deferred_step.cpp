// A coupled FE step sends u_{n+1} on before it evaluates f_int(u_{n+1}), so
// that the soil's step overlaps the costly half of the pipe's
// (ExplicitSolver::advance_kinematics / update_internal_force,
// fe_solver/src/coupled_run.cpp). The overlap must change no number: the
// split step is the same arithmetic in the same order as step(), so the
// displacements, the reaction and the energies must agree bit for bit (no
// tolerance), for the linear pipe with incompatible modes and for the
// Kondner pipe, whose stable step is re-evaluated along the way (a step
// that re-evaluates it is completed at once).
#include "fe_test_support.hpp"

#include <fdcosim/fe/pipe_simulation.hpp>

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace fdcosim::fe {
namespace {

// Axial surface loads standing in for the soil, changing every step.
std::vector<double> soil_forces(const PipeSimulation& simulation, int step) {
  std::vector<double> forces(3 * simulation.model().interface.nodes.size());
  for (std::size_t k = 0; k < forces.size(); ++k) forces[k] = (k % 3 == 0 ? -2.0 : 0.5) * (1.0 + 0.01 * (step % 13));
  return forces;
}

void expect_split_step_equals_step(const std::string& material) {
  PipeSimulation whole(testing::settings_from(testing::pulled_pipe(material)));
  PipeSimulation split(testing::settings_from(testing::pulled_pipe(material)));
  for (int n = 0; n < 60; ++n) {
    const std::vector<double> forces = soil_forces(whole, n);
    whole.advance(forces.data());
    split.advance(forces.data(), /*defer_internal_force=*/n % 3 != 2);
    if (split.solver().internal_force_pending()) {
      EXPECT_THROW(split.pull_force(), std::logic_error) << "the reaction needs f_int(u_n)";
    }
    split.complete_step();
    ASSERT_EQ(whole.solver().displacement(), split.solver().displacement()) << "step " << n;
    ASSERT_EQ(whole.pull_force(), split.pull_force()) << "step " << n;
    ASSERT_EQ(whole.solver().energies().internal, split.solver().energies().internal) << "step " << n;
  }
  EXPECT_GT(whole.pull_force(), 0.0);
}

TEST(DeferredStep, LinearPipeWithIncompatibleModesBitwise) { expect_split_step_equals_step(R"(
[fe.material]
law = "linear_elastic"
youngs_modulus = 550e6
poisson_ratio = 0.46
)"); }

TEST(DeferredStep, KondnerPipeWithStableStepRecomputationBitwise) { expect_split_step_equals_step(R"(
[fe.material]
law = "kondner"
)"); }

}  // namespace
}  // namespace fdcosim::fe
