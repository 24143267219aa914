// Energy of the explicit scheme.
// - Undamped free vibration from a smooth initial velocity (the first axial
//   mode shape of a bar held at one end): kinetic + strain energy conserved
//   within 0.1 % over 10 000 steps (central differences conserve a shadow
//   energy; the measured one differs from it by ~(omega dt)^2 / 8, about 1e-5
//   here, with no drift).
// - Mass-proportional damping c damps every mode's energy as exp(-c t): the
//   energy and the peak kinetic energy fall from one period of the first mode
//   to the next (by exp(-c T) = 0.08 each), and after c t = 3 the energy lies
//   within a factor 2 of exp(-c t) (the factor covers the within-cycle
//   exchange of a mode damped at ratio 0.2; a c wrong by 2x is off by 4.5x).
// - The quasi-static check of a mass-scaled run: a bar held at one end and
//   pulled at the other at speed v has, quasi-statically, the velocity v x/L
//   and the strain u/L, so kinetic/internal = (m v^2/6) / (E A u^2/(2L)) =
//   rho L^2 v^2 / (3 E u^2), rho the inertial density. Within 2 %, at 90 %
//   of the pull (the step that ends it clamps the face's speed): the lumped
//   mass sums v^2 by the trapezoidal rule, +0.5 % on 10 elements; the
//   first mode's ringing after the step in speed decays as exp(-c t / 2),
//   below 1 % (mass scaled 1 and 100 times); the damping's drag changes the
//   strain energy only to second order. Scaled 10^4 times the bar's first
//   period outlasts the pull, the ratio passes the 5 % threshold and the run
//   says so.
#include "fe_test_support.hpp"

#include <fdcosim/fe/pipe_simulation.hpp>
#include <fdcosim/fe/results_writer.hpp>
#include <fdcosim/fe/run_recorder.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace fdcosim::fe {
namespace {

constexpr double pi = 3.14159265358979323846;

std::unique_ptr<PipeSimulation> vibrating_pipe(double damping_ratio) {
  auto simulation = std::make_unique<PipeSimulation>(testing::settings_from(R"(
[fe.pipe]
length = 0.5
elements_around = 8
elements_along = 10
[fe.supports]
leading_end = "free"
trailing_end = "axial"
[fe.damping]
ratio = )" + std::to_string(damping_ratio) + "\n"));
  const PipeModel& model = simulation->model();
  std::vector<double> velocity(model.n_dofs(), 0.0);
  for (std::size_t n = 0; n < model.n_nodes; ++n)
    velocity[3 * n] = 0.1 * std::sin(pi * model.reference_positions[3 * n] / (2.0 * model.geometry.length));
  simulation->solver().set_initial_velocity(velocity);
  return simulation;
}

double mechanical_energy(const ExplicitSolver& solver) {
  return solver.energies().kinetic + solver.energies().internal;
}

TEST(Energy, UndampedEnergyIsConserved) {
  auto owner = vibrating_pipe(0.0);
  PipeSimulation& simulation = *owner;
  simulation.advance();
  const double initial = simulation.solver().energies().initial;
  ASSERT_GT(initial, 0.0);
  double worst = 0.0;
  for (int step = 0; step < 10000; ++step) {
    simulation.advance();
    worst = std::max(worst, std::abs(mechanical_energy(simulation.solver()) / initial - 1.0));
  }
  EXPECT_LT(worst, 1e-3);
  RecordProperty("worst_relative_energy_error", std::to_string(worst));
}

TEST(Energy, DampedEnergyDecaysAtTheDampingRate) {
  auto owner = vibrating_pipe(0.2);
  PipeSimulation& simulation = *owner;
  const double c = simulation.solver().damping_coefficient();
  ASSERT_GT(c, 0.0);
  const double period = 2.0 * pi / (c / (2.0 * 0.2));  // of the reference (first axial) mode
  simulation.advance();
  const double initial = simulation.solver().energies().initial;
  double energy_at_ct3 = 0.0, time_at_ct3 = 0.0;
  std::vector<double> window_energy, window_peak_kinetic;  // per period
  double peak_kinetic = 0.0;
  while (simulation.solver().time() < 5.0 * period) {
    simulation.advance();
    const double t = simulation.solver().time();
    peak_kinetic = std::max(peak_kinetic, simulation.solver().energies().kinetic);
    if (t >= period * double(window_energy.size() + 1)) {
      window_energy.push_back(mechanical_energy(simulation.solver()));
      window_peak_kinetic.push_back(peak_kinetic);
      peak_kinetic = 0.0;
    }
    if (time_at_ct3 == 0.0 && c * t >= 3.0) {
      time_at_ct3 = t;
      energy_at_ct3 = mechanical_energy(simulation.solver());
    }
  }
  ASSERT_GE(window_energy.size(), 4u);
  for (std::size_t w = 1; w < window_energy.size(); ++w) {
    EXPECT_LT(window_energy[w], window_energy[w - 1]);
    EXPECT_LT(window_peak_kinetic[w], window_peak_kinetic[w - 1]);  // kinetic energy decays
  }
  const double expected = initial * std::exp(-c * time_at_ct3);
  EXPECT_GT(energy_at_ct3, 0.5 * expected);
  EXPECT_LT(energy_at_ct3, 2.0 * expected);
  // The bookkeeping closes: what is gone went into damping (1 % of the start).
  EXPECT_NEAR(simulation.solver().energies().residual() / initial, 0.0, 0.01);
}

double pulled_load_work = 0.0;  // the pulled bar's EnergyBalance::load_work (no loads: all the work is the pull's)

double pulled_bar_energy_ratio(double mass_scaling, double& largest, double& pulled, std::string& printed) {
  PipeSimulation simulation(testing::settings_from("[fe]\nmass_scaling = " + std::to_string(mass_scaling) + R"(
[fe.pipe]
length = 1.0
elements_around = 8
elements_along = 10
[fe.supports]
leading_end = "pulled"
trailing_end = "axial"
[fe.pull]
speed = 0.075
target_displacement = 0.015
[fe.damping]
ratio = 0.2
)"));
  const auto folder = std::filesystem::temp_directory_path() / ("fdcosim-energy-ratio-" + std::to_string(::getpid()));
  double ratio = 0.0;
  {
    ResultsWriter writer(folder, simulation.model());
    RunRecorder recorder(simulation, writer, 1e-3);
    std::ostringstream captured;
    std::streambuf* const cout = std::cout.rdbuf(captured.rdbuf());
    // To 90 % of the pull: the step that ends it clamps the face's speed.
    while (simulation.solver().time() < 0.9 * simulation.settings().pull.end_time()) {
      simulation.advance();
      recorder.record();
    }
    recorder.finish("end");
    std::cout.rdbuf(cout);
    printed = captured.str();
    largest = recorder.largest_energy_ratio();
    ratio = simulation.solver().energies().kinetic / simulation.solver().energies().internal;
    pulled = simulation.leading_end_displacement();
    pulled_load_work = simulation.solver().energies().load_work;
  }
  std::filesystem::remove_all(folder);
  return ratio;
}

TEST(Energy, KineticToInternalRatioOfAPulledBarIsTheQuasiStaticOne) {
  for (const double scaling : {1.0, 100.0, 1e4}) {
    double largest = 0.0, u = 0.0;
    std::string printed;
    const double ratio = pulled_bar_energy_ratio(scaling, largest, u, printed);
    const double expected = 940.0 * scaling * 0.075 * 0.075 / (3.0 * 550e6 * u * u);
    if (scaling <= 100.0) {  // 10^4: the bar's first period (0.5 s) outlasts the pull: not quasi-static
      EXPECT_NEAR(ratio / expected, 1.0, 0.02) << "mass_scaling " << scaling;
      // The largest is at a tenth of the pull, 81 times that at 90 % (the ratio goes as 1/u^2).
      EXPECT_GT(largest, 40.0 * expected) << "mass_scaling " << scaling;
    }
    const bool warned = printed.find("warning: fe.mass_scaling") != std::string::npos;
    EXPECT_EQ(warned, largest > RunRecorder::quasi_static_energy_ratio && scaling > 1.0) << printed;
    if (scaling == 1e4) {
      EXPECT_TRUE(warned) << "a ratio of " << largest << " must be warned about";
    }
    if (scaling == 1.0) {
      EXPECT_LT(largest, 0.01);
    }
    EXPECT_EQ(pulled_load_work, 0.0) << "no load, yet load work";
  }
}

}  // namespace
}  // namespace fdcosim::fe

namespace fdcosim::fe {
namespace {

// The work ledger's split (explicit_solver.hpp, EnergyBalance::load_work): a
// bar held at one end (the prescribed dofs do not move) stretched by a load
// at the other. All the work is the load's, the actuator's is zero, and the
// ledger closes: load work = strain + kinetic energy + damping loss (to the
// scheme's error, 1e-3). The load rises over its ramp and then stays at F
// while the bar stretches monotonically (damping ratio 1), so its work lies
// between the strain energy F u / 2 and F u.
TEST(Energy, TheLoadsWorkIsTheLedgersWhenNothingIsPrescribedToMove) {
  PipeSimulation simulation(testing::settings_from(testing::end_loaded_bar("ratio = 1.0\n")));
  for (int step = 0; step < 20000; ++step) simulation.advance();
  const EnergyBalance& e = simulation.solver().energies();
  const double u = simulation.leading_end_displacement();
  ASSERT_GT(u, 0.0);
  EXPECT_NEAR(e.applied_work - e.load_work, 0.0, 1e-9 * e.load_work) << "the held end did work";
  EXPECT_NEAR((e.internal + e.kinetic + e.damping_loss) / e.load_work, 1.0, 1e-3);
  EXPECT_GT(e.load_work, 0.5 * 2000.0 * u);
  EXPECT_LT(e.load_work, 2000.0 * u);
}

}  // namespace
}  // namespace fdcosim::fe
