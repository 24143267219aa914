// Dynamic relaxation (eq. 9 with mass-proportional damping, and with local
// damping on top) to the static solutions the pull-out depends on.
// - Bar pulled at one end by a force F (roller at the other end, so the
//   state is exactly uniform uniaxial stress, which the elements represent
//   exactly): u = F L / (E A) within 0.5 %, the budget for the residual of the
//   relaxation.
// - Pipe under a uniform axial shear tau on its outer surface, held axially
//   at the leading end: N(x) = tau P x and strain N / (E A) within 1 % of the
//   largest strain (x from the free trailing end), away from the end elements. P and A are the outer
//   perimeter and cross-section of the discretised tube (with 16 straight
//   sides: 0.64 % and 2.5 % below pi D and the annulus), for which the bar
//   solution is exact; what remains is shear lag through the wall and the
//   relaxation residual. The same with the pipe's mass scaled 100 times
//   (fe.mass_scaling): the static answer does not depend on the inertia.
#include "fe_test_support.hpp"

#include <fdcosim/fe/pipe_monitors.hpp>
#include <fdcosim/fe/pipe_simulation.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace fdcosim::fe {
namespace {

void relax(PipeSimulation& simulation, std::size_t max_steps, double tolerance) {
  for (std::size_t step = 0; step < max_steps; ++step) {
    simulation.advance();
    if (simulation.loading().loading_complete(simulation.solver().time()) &&
        simulation.relative_out_of_balance() < tolerance)
      return;
  }
  FAIL() << "did not relax in " << max_steps << " steps (out of balance "
         << simulation.relative_out_of_balance() << ")";
}

void expect_bar_stretches_by_fl_over_ea(const std::string& damping) {
  PipeSimulation simulation(testing::settings_from(testing::end_loaded_bar(damping)));
  relax(simulation, 200000, 1e-7);
  const PipeModel& model = simulation.model();
  const double expected = 2000.0 * 1.0 / (550e6 * model.cross_section_area);
  EXPECT_NEAR(simulation.leading_end_displacement() / expected, 1.0, 0.005);
}

TEST(StaticRelaxation, BarPulledAtOneEndStretchesByFLOverEA) { expect_bar_stretches_by_fl_over_ea("ratio = 1.0\n"); }

// Cundall's local damping (test_local_damping.cpp) acts on the unbalanced
// force only, so it relaxes to the same equilibrium.
TEST(StaticRelaxation, LocalDampingRelaxesToTheSameStretch) {
  expect_bar_stretches_by_fl_over_ea("ratio = 0.2\nlocal = 0.2\n");
}

void expect_axial_surface_shear_gives_linear_axial_force(const std::string& fe_keys) {
  const double tau = -4600.0;  // Pa, against the pull: about the paper's 6.4 kN peak on the full pipe
  PipeSimulation simulation(testing::settings_from("[fe]\n" + fe_keys + R"(
[fe.pipe]
length = 1.0
elements_along = 20
[fe.supports]
leading_end = "axial"
[fe.loads]
axial_shear = -4600.0
ramp_time = 0.002
[fe.damping]
ratio = 1.0
)"));
  relax(simulation, 40000, 1e-7);
  const PipeModel& model = simulation.model();
  const double ea = 550e6 * model.cross_section_area;
  // Global equilibrium: the holding force is the total shear.
  EXPECT_NEAR(simulation.pull_force() / (-tau * model.outer_perimeter * 1.0), 1.0, 0.01);
  const auto profiles = line_profiles(model, simulation.solver().displacement());
  const double largest = -tau * model.outer_perimeter * 1.0 / ea;
  // The end elements (within 5 cm, half a diameter, of each end) are left
  // out: there the eccentric surface load (on the outer face of the wall) and
  // the end conditions disturb the beam solution (Saint-Venant zone, 1.5 %).
  for (const LineProfile& line : profiles)
    for (std::size_t s = 1; s + 1 < line.x_mid.size(); ++s) {
      const double exact = -tau * model.outer_perimeter * line.x_mid[s] / ea;  // N(x) / (E A)
      EXPECT_NEAR(line.axial_strain[s], exact, 0.01 * largest) << line.name << " x = " << line.x_mid[s];
    }
}

TEST(StaticRelaxation, AxialSurfaceShearGivesLinearAxialForce) { expect_axial_surface_shear_gives_linear_axial_force(""); }

// Mass scaling changes the inertia of eq. (9) only: the relaxed state is the
// same static solution, within the same 1 % (the stable step grows tenfold,
// so does the time to relax; the steps stay about the same).
TEST(StaticRelaxation, MassScalingRelaxesToTheSameAxialForce) {
  expect_axial_surface_shear_gives_linear_axial_force("mass_scaling = 100.0\n");
}

}  // namespace
}  // namespace fdcosim::fe
