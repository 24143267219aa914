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
#include <thread>

#include <unistd.h>

namespace fdcosim::fe {
namespace {

constexpr double total_axial_force = -2000.0;  // N, against the pull (tension in the pipe)

// Runs the pipe against the stand-in; with `subcycling` the coupling step is
// the stand-in's 15 us and the FE takes several substeps per coupling step.
void run_against_stand_in(bool subcycling) {
  const auto folder = std::filesystem::temp_directory_path() /
                      ("fdcosim_fe_coupled_" + std::to_string(::getpid()) + (subcycling ? "_sub" : ""));
  std::filesystem::create_directories(folder);
  {
    std::ofstream toml(folder / "case.toml");
    toml << R"([case]
name = "fe_coupled_test"
[coupling]
end_time = 0.012
safety = 0.8
fe_subcycling = )" << (subcycling ? "true" : "false") << R"(
[fe.pipe]
length = 0.5
elements_around = 8
elements_along = 10
[fe.supports]
leading_end = "axial"
[fe.damping]
ratio = 1.0
)";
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
  std::string coupler_error;
  std::thread coupler_thread([&] {
    try {
      coupler.run();
    } catch (const std::exception& error) {
      coupler_error = error.what();
    }
  });

  double largest_radius_error = 0.0;
  std::string dem_error;
  std::thread dem_thread([&] {
    try {
      protocol::ParticipantLink link(protocol::Role::dem, endpoint, "stand-in-dem", "0");
      const protocol::StartInfo start = link.hello(1.5e-5, nullptr);
      std::vector<double> forces(3 * start.n_vertices, 0.0);
      for (std::size_t v = 0; v < start.n_vertices; ++v) forces[3 * v] = total_axial_force / double(start.n_vertices);
      double t = 0.0;
      for (std::uint64_t n = 0; n < link.n_steps(); ++n) {
        const protocol::PositionsData p = link.receive_positions(n, t);
        if (n == 0)  // vertices 0..87 are the FE nodes (8 around x 11 along), then the 80 quad centres
          for (std::size_t v = 0; v < 88; ++v) {
            const double r = std::hypot(p.positions[3 * v + 1], p.positions[3 * v + 2]);
            largest_radius_error = std::max(largest_radius_error, std::abs(r - 0.05715));
          }
        link.send_forces(n, t, forces);
        t += link.dt();
      }
      link.send_done(link.n_steps(), t);
    } catch (const std::exception& error) {
      dem_error = error.what();
    }
  });

  int status = -1;
  ::testing::internal::CaptureStdout();
  try {
    status = run_coupled(folder, endpoint, folder / "fe");
  } catch (const std::exception& error) {
    ADD_FAILURE() << "fe: " << error.what();
  }
  const std::string fe_log = ::testing::internal::GetCapturedStdout();
  dem_thread.join();
  coupler_thread.join();
  if (subcycling) {  // dt = 0.8 x 15 us = 12 us over 0.8 x the FE's 5.3 us bound: ceil(2.8) = 3 substeps
    EXPECT_NE(fe_log.find("3 FE substeps"), std::string::npos) << fe_log;
  }
  EXPECT_EQ(status, 0);
  EXPECT_EQ(coupler_error, "") << coupler_log.str();
  EXPECT_EQ(dem_error, "");
  EXPECT_LT(largest_radius_error, 1e-12);

  const auto force = testing::read_dataset(folder / "fe" / "fe.h5", "/series/pull_force");
  ASSERT_FALSE(force.empty());
  EXPECT_NEAR(force.back() / -total_axial_force, 1.0, 0.01);
  std::filesystem::remove_all(folder);
}

TEST(CoupledRun, ReactionBalancesTheForcesReceivedFromTheCoupler) { run_against_stand_in(false); }

TEST(CoupledRun, SubcyclesInsideTheDemStep) { run_against_stand_in(true); }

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
