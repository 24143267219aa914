// Small parts of the launcher: the progress line (its round trip, the
// monitor names it refuses, what it shows and the rate / ETA), and the
// endpoint conventions, the environment a solver is started with.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>

#include <stdexcept>
#include <string>
#include <vector>

#include "fdcosim/coupler/endpoints.hpp"
#include "fdcosim/launcher/child_process.hpp"
#include "fdcosim/launcher/progress.hpp"
#include "fdcosim/launcher/supervisor.hpp"
#include "fdcosim/protocol/progress_line.hpp"

namespace fdcosim::launcher {
namespace {

// What an emitter prints is what the launcher reads, every monitor by its
// name and in its order (%.9g keeps 9 digits: the values below have fewer,
// so they come back exactly as doubles parsed from the same text).
TEST(ProgressLine, RoundTripWithSeveralMonitors) {
  const auto parsed = parse_progress_line(protocol::progress_line(
      1200, 41667, 0.0144, 0.5, {{"pull_mm", 1.2}, {"pull_force_n", 35.1}, {"contacts", 4312}, {"top_kpa", -25.5}}));
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->step, 1200u);
  EXPECT_EQ(parsed->n_steps, 41667u);
  EXPECT_DOUBLE_EQ(parsed->time, 0.0144);
  EXPECT_DOUBLE_EQ(parsed->end_time, 0.5);
  ASSERT_EQ(parsed->monitors.size(), 4u);
  const std::vector<std::string> names = {"pull_mm", "pull_force_n", "contacts", "top_kpa"};
  const std::vector<double> values = {1.2, 35.1, 4312, -25.5};
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(parsed->monitors[i].name, names[i]);
    EXPECT_DOUBLE_EQ(parsed->monitors[i].value, values[i]);
  }
  // A line of the fixed fields alone is a progress line too.
  const auto bare = parse_progress_line(protocol::progress_line(3, 10, 0.3, 1.0));
  ASSERT_TRUE(bare);
  EXPECT_TRUE(bare->monitors.empty());
}

// A name outside [a-z0-9_]+, a fixed field's name or a repeated name is the
// emitter's mistake: refused when the line is made, not misread later.
TEST(ProgressLine, BadMonitorNamesAreRefused) {
  for (const char* bad : {"", "Pull_mm", "pull-mm", "pull mm", "pull=mm", "step", "n_steps", "time", "end_time"})
    EXPECT_THROW(protocol::progress_line(1, 2, 0.0, 1.0, {{bad, 1.0}}), std::invalid_argument) << '"' << bad << '"';
  EXPECT_THROW(protocol::progress_line(1, 2, 0.0, 1.0, {{"pull_mm", 1.0}, {"pull_mm", 2.0}}), std::invalid_argument);
  EXPECT_NO_THROW(protocol::progress_line(1, 2, 0.0, 1.0, {{"layer_2_n", 1.0}}));
}

// What is not a well-formed progress line is not taken for one (the
// launcher then shows it as an ordinary line of the process).
TEST(ProgressLine, MalformedLinesAreNotProgress) {
  EXPECT_FALSE(parse_progress_line("[dem] step 3"));
  EXPECT_FALSE(parse_progress_line("@progress step=abc n_steps=3"));
  EXPECT_FALSE(parse_progress_line("@progress time=0.1 end_time=1"));          // no step, n_steps
  EXPECT_FALSE(parse_progress_line("@progress step=1 n_steps=3 Force=2"));     // not a monitor name
  EXPECT_FALSE(parse_progress_line("@progress step=1 n_steps=3 wall=12s"));    // not all a number
  EXPECT_FALSE(parse_progress_line("@progress step=1 n_steps=3 pull_mm"));     // no value
}

// The launcher shows names it has never heard of: by the unit their last
// word names, else as they are.
TEST(ProgressLine, UnknownNamesAreDisplayed) {
  const auto parsed =
      parse_progress_line("@progress step=5 n_steps=50 time=0.01 end_time=0.1 top_stress_kpa=25.04 contacts=812 "
                          "overlap_ratio=0.0125 wall_force_kn=1.5");
  ASSERT_TRUE(parsed);
  ProgressDisplay display;
  display.update(*parsed);
  const std::string line = display.render();
  EXPECT_NE(line.find("step 5/50  t = 0.01/0.1 s"), std::string::npos) << line;
  EXPECT_NE(line.find("top stress 25.04 kPa"), std::string::npos) << line;
  EXPECT_NE(line.find("contacts = 812"), std::string::npos) << line;
  EXPECT_NE(line.find("overlap_ratio = 0.0125"), std::string::npos) << line;
  EXPECT_NE(line.find("wall force 1.5 kN"), std::string::npos) << line;
}

// The pull-out's line, as the coupler and the solo solvers name it, shows
// the leading-end displacement in mm and the pull force in N, as before the
// names were generic. 1000 steps in 2 s is 500 steps/s; 9000 steps remain:
// ETA 18 s.
TEST(ProgressLine, PullOutRateAndEta) {
  ProgressDisplay display;
  const auto t0 = ProgressDisplay::Clock::now();
  display.update({0, 10000, 0.0, 0.1, {{"pull_mm", 0.0}, {"pull_force_n", 0.0}}}, t0);
  display.update({1000, 10000, 0.01, 0.1, {{"pull_mm", 2.0}, {"pull_force_n", 12.5}}}, t0 + std::chrono::seconds(2));
  const std::string line = display.render();
  EXPECT_NE(line.find("step 1000/10000"), std::string::npos) << line;
  EXPECT_NE(line.find("pull 2 mm  pull force 12.5 N"), std::string::npos) << line;
  EXPECT_NE(line.find("500 steps/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 18 s"), std::string::npos) << line;
}

TEST(Endpoints, WildcardBecomesLoopbackAndLongIpcPathsFallBack) {
  EXPECT_EQ(coupler::connect_endpoint("tcp://0.0.0.0:5555"), "tcp://127.0.0.1:5555");
  EXPECT_EQ(coupler::connect_endpoint("tcp://*:5555"), "tcp://127.0.0.1:5555");
  EXPECT_EQ(coupler::connect_endpoint("tcp://10.0.0.2:5555"), "tcp://10.0.0.2:5555");
  EXPECT_EQ(coupler::default_endpoint("/r"), "ipc:///r/coupler.ipc");
  // Linux caps socket paths at 107 bytes: a deep output folder must not break the run.
  const std::string deep = "/" + std::string(150, 'd');
  EXPECT_LE(coupler::default_endpoint(deep).size() - 6, 107u);
}

// The file the coupler removes after a run is the ipc endpoint's path, and
// nothing for the other transports.
TEST(Endpoints, IpcSocketFileIsThePathOfAnIpcEndpointOnly) {
  EXPECT_EQ(coupler::ipc_socket_file("ipc:///r/coupler.ipc"), "/r/coupler.ipc");
  EXPECT_EQ(coupler::ipc_socket_file("tcp://127.0.0.1:5555"), "");
  EXPECT_EQ(coupler::ipc_socket_file("inproc://coupler"), "");
}

// The environment the launcher adds to a solver: a child sees this
// process's environment with the additions; the DEM of a coupled run beside
// the FE gets passive OpenMP threads (supervisor.hpp says why), nothing
// else does, and a wait policy the user set is left alone.
TEST(SolverEnvironment, AChildSeesTheAddedVariables) {
  ::setenv("FDCOSIM_TEST_INHERITED", "kept", 1);
  ChildProcess child("env", {"/usr/bin/env"}, 0, {"FDCOSIM_TEST_ADDED=yes"});
  std::string output;
  char buffer[4096];
  for (ssize_t n; (n = ::read(child.stdout_fd(), buffer, sizeof buffer)) > 0;) output.append(buffer, n);
  while (!child.poll_exit()) ::usleep(1000);
  EXPECT_NE(output.find("FDCOSIM_TEST_ADDED=yes\n"), std::string::npos) << output;
  EXPECT_NE(output.find("FDCOSIM_TEST_INHERITED=kept\n"), std::string::npos) << output;
  ::unsetenv("FDCOSIM_TEST_INHERITED");
}

TEST(SolverEnvironment, PassiveOpenMpThreadsOnlyForTheCoupledDemBesideTheFe) {
  ::unsetenv("OMP_WAIT_POLICY");
  ::unsetenv("GOMP_SPINCOUNT");
  using protocol::Role;
  const std::vector<std::string> passive = {"OMP_WAIT_POLICY=passive"};
  EXPECT_EQ(solver_environment(Role::dem, false, true, true), passive);
  EXPECT_TRUE(solver_environment(Role::dem, true, true, true).empty());    // its packing stage: the DEM alone
  EXPECT_TRUE(solver_environment(Role::dem, false, false, true).empty());  // a solo DEM run
  EXPECT_TRUE(solver_environment(Role::dem, false, true, false).empty());  // the FE on another host
  EXPECT_TRUE(solver_environment(Role::fe, false, true, true).empty());
  EXPECT_TRUE(solver_environment(std::nullopt, false, true, true).empty());  // the coupler
  ::setenv("OMP_WAIT_POLICY", "active", 1);
  EXPECT_TRUE(solver_environment(Role::dem, false, true, true).empty());
  ::unsetenv("OMP_WAIT_POLICY");
  ::setenv("GOMP_SPINCOUNT", "1000", 1);
  EXPECT_TRUE(solver_environment(Role::dem, false, true, true).empty());
  ::unsetenv("GOMP_SPINCOUNT");
}

}  // namespace
}  // namespace fdcosim::launcher
