// The coupled mode of fdcosim-fe through the real coupler: the FE pipe (held
// axially at the leading end) against a stand-in DEM participant that puts
// a constant axial force on every interface vertex, as a uniform soil
// friction would. The coupler maps the vertex forces back to the FE nodes
// conserving the total (eq. 12 transpose), so once the pipe has relaxed the
// reaction at the leading end must equal the total applied force: 1 %, the
// relaxation residual after c t ~ 50. The DEM side must receive the
// interface vertex positions of the pipe (nodes on the outer circle).
#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/coupler/coupler.hpp>
#include <fdcosim/fe/fe_runs.hpp>
#include <fdcosim/protocol/participant_link.hpp>

#include "h5_read.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace fdcosim::fe {
namespace {

constexpr double total_axial_force = -2000.0;  // N, against the pull (tension in the pipe)

struct StandInRun {
  bool subcycling = false;
  double safety = 0.8;
  std::string timestep;       // the [fe.timestep] section's lines
  std::string material;       // the [fe.material] section's lines
  double dem_stable_dt = 1.5e-5;
};

struct StandInOutcome {
  int status = -1;
  std::string fe_error, coupler_error, dem_error, fe_log, coupler_log;
  double largest_radius_error = 0.0;
  std::vector<double> pull_force;
};

// Runs the pipe against the stand-in; with `subcycling` the coupling step is
// the stand-in's 15 us and the FE takes several substeps per coupling step.
StandInOutcome run_against_stand_in(const StandInRun& run) {
  const auto folder = std::filesystem::temp_directory_path() /
                      ("fdcosim_fe_coupled_" + std::to_string(::getpid()) + (run.subcycling ? "_sub" : ""));
  std::filesystem::create_directories(folder);
  {
    std::ofstream toml(folder / "case.toml");
    toml << R"([case]
name = "fe_coupled_test"
[coupling]
end_time = 0.012
safety = )" << run.safety << R"(
timeout = 5
fe_subcycling = )" << (run.subcycling ? "true" : "false") << R"(
[fe.pipe]
length = 0.5
elements_around = 8
elements_along = 10
[fe.supports]
leading_end = "axial"
[fe.damping]
ratio = 1.0
)";
    if (!run.timestep.empty()) toml << "[fe.timestep]\n" << run.timestep << "\n";
    if (!run.material.empty()) toml << "[fe.material]\n" << run.material << "\n";
  }
  const casefile::CaseFile file = casefile::CaseFile::load(folder);
  coupler::CouplerConfig config;
  config.coupling = coupler::read_coupling_settings(file.root(), true);
  config.output_dir = folder.string();
  std::ostringstream coupler_log;
  config.log = &coupler_log;
  zmq::context_t context;
  coupler::Coupler coupler(context, config);
  const std::string endpoint = coupler.bind("tcp://127.0.0.1:*");
  StandInOutcome outcome;
  std::thread coupler_thread([&] {
    try {
      coupler.run();
    } catch (const std::exception& error) {
      outcome.coupler_error = error.what();
    }
  });

  std::thread dem_thread([&] {
    try {
      protocol::ParticipantLink link(protocol::Role::dem, endpoint, "stand-in-dem", "0");
      const protocol::StartInfo start = link.hello(run.dem_stable_dt, nullptr);
      std::vector<double> forces(3 * start.n_vertices, 0.0);
      for (std::size_t v = 0; v < start.n_vertices; ++v) forces[3 * v] = total_axial_force / double(start.n_vertices);
      double t = 0.0;
      for (std::uint64_t n = 0; n < link.n_steps(); ++n) {
        const protocol::PositionsData p = link.receive_positions(n, t);
        if (n == 0)  // vertices 0..87 are the FE nodes (8 around x 11 along), then the 80 quad centres
          for (std::size_t v = 0; v < 88; ++v) {
            const double r = std::hypot(p.positions[3 * v + 1], p.positions[3 * v + 2]);
            outcome.largest_radius_error = std::max(outcome.largest_radius_error, std::abs(r - 0.05715));
          }
        link.send_forces(n, t, forces);
        t += link.dt();
      }
      link.send_done(link.n_steps(), t);
    } catch (const std::exception& error) {
      outcome.dem_error = error.what();
    }
  });

  ::testing::internal::CaptureStdout();
  try {
    outcome.status = run_coupled(folder, endpoint, folder / "fe");
  } catch (const std::exception& error) {
    outcome.fe_error = error.what();
  }
  outcome.fe_log = ::testing::internal::GetCapturedStdout();
  dem_thread.join();
  coupler_thread.join();
  outcome.coupler_log = coupler_log.str();
  outcome.pull_force = testing::read_dataset(folder / "fe" / "fe.h5", "/series/pull_force");
  std::filesystem::remove_all(folder);
  return outcome;
}

void expect_reaction_balances(const StandInOutcome& outcome) {
  EXPECT_EQ(outcome.status, 0);
  EXPECT_EQ(outcome.fe_error, "");
  EXPECT_EQ(outcome.coupler_error, "") << outcome.coupler_log;
  EXPECT_EQ(outcome.dem_error, "");
  EXPECT_LT(outcome.largest_radius_error, 1e-12);
  ASSERT_FALSE(outcome.pull_force.empty());
  EXPECT_NEAR(outcome.pull_force.back() / -total_axial_force, 1.0, 0.01);
}

TEST(CoupledRun, ReactionBalancesTheForcesReceivedFromTheCoupler) { expect_reaction_balances(run_against_stand_in({})); }

TEST(CoupledRun, SubcyclesInsideTheDemStep) {
  StandInRun run;
  run.subcycling = true;
  const StandInOutcome outcome = run_against_stand_in(run);
  // dt = 0.8 x 15 us = 12 us over 0.8 x the FE's 5.3 us bound: ceil(2.8) = 3 substeps
  EXPECT_NE(outcome.fe_log.find("3 FE substeps"), std::string::npos) << outcome.fe_log;
  expect_reaction_balances(outcome);
}

// The FE's step at a fraction of its true critical step inside a coupled run
// ([fe.timestep] basis = "eigenvalue", the stand-in's step 1 ms so that the
// FE's sets the coupling step): central differences are stable up to exactly
// 2 / omega_max, so 0.9 x runs to the balanced reaction and 1.05 x must be
// stopped by the FE's energy detector (its highest mode grows ~1.9x a step),
// naming the step against the critical step, and neither the coupler nor the
// other participant may hang (the coupler's 5 s timeout bounds the test).
TEST(CoupledRun, StepBelowTheCriticalStepRunsAndAboveItIsStopped) {
  StandInRun run;
  run.timestep = "basis = \"eigenvalue\"";
  run.dem_stable_dt = 1e-3;
  run.safety = 0.9;
  const StandInOutcome below = run_against_stand_in(run);
  EXPECT_NE(below.fe_log.find("(0.9 x the stable step)"), std::string::npos) << below.fe_log;
  expect_reaction_balances(below);
  run.safety = 1.05;
  const StandInOutcome above = run_against_stand_in(run);
  EXPECT_NE(above.fe_error.find("unstable"), std::string::npos) << above.fe_error;
  EXPECT_NE(above.fe_error.find("1.05 x the critical step"), std::string::npos) << above.fe_error;
  EXPECT_NE(above.coupler_log.find("warning: [coupling] safety = 1.05"), std::string::npos) << above.coupler_log;
  EXPECT_NE(above.dem_error, "");  // told to stop, not left waiting
  ASSERT_FALSE(above.pull_force.empty());  // what was written before the stop is kept
}

// A pipe that stiffens as the stand-in's 2 kN stretches it (E_s = E_i (1 +
// 10^4 eps_eq), eps about 1e-3: the modulus up to 12x, the stable step down
// to a third of the first) must tell the coupler as its stable step falls,
// and the coupler must raise the FE's substeps (3 at the start, at least 6
// by the end), so that the run ends balanced; without the re-evaluation the
// same run is stopped by the FE's energy detector, naming the step at which
// its stable step was last evaluated.
TEST(CoupledRun, AStiffeningPipeRaisesItsSubstepsAndWithoutThatIsStopped) {
  StandInRun run;
  run.subcycling = true;
  run.material = "law = \"strain_stiffening\"\nkappa = 10000.0";
  run.timestep = "recompute_every = 50";
  const StandInOutcome reevaluated = run_against_stand_in(run);
  EXPECT_NE(reevaluated.coupler_log.find("fe stable dt now"), std::string::npos) << reevaluated.coupler_log;
  EXPECT_NE(reevaluated.coupler_log.find("FE subcycles 6"), std::string::npos) << reevaluated.coupler_log;
  expect_reaction_balances(reevaluated);
  run.timestep = "recompute_every = 100000000";
  const StandInOutcome stale = run_against_stand_in(run);
  EXPECT_NE(stale.fe_error.find("unstable"), std::string::npos) << stale.fe_error;
  EXPECT_NE(stale.fe_error.find("evaluated at step 0"), std::string::npos) << stale.fe_error;
}

// [fe.timestep] safety sets the standalone FE's step as a fraction of its
// stable-step bound; in a coupled run the coupler sets the step from that
// bound and [coupling] safety, so the key would be silently ignored: it is
// refused before anything connects, naming the key and what overrides it.
TEST(CoupledRun, RefusesTheStandaloneTimestepSafety) {
  const auto folder = std::filesystem::temp_directory_path() / ("fdcosim_fe_safety_" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  {
    std::ofstream toml(folder / "case.toml");
    toml << "[case]\nname = \"fe_safety\"\n[fe.timestep]\nsafety = 0.5\n";
  }
  std::string message;
  try {
    run_coupled(folder, "tcp://127.0.0.1:9", folder / "fe");
  } catch (const std::exception& error) {
    message = error.what();
  }
  EXPECT_NE(message.find("fe.timestep.safety"), std::string::npos) << message;
  EXPECT_NE(message.find("[coupling] safety"), std::string::npos) << message;
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace fdcosim::fe
