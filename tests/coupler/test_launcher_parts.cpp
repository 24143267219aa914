// Small parts of the launcher: the progress line round trip and the rate /
// ETA it shows, and the endpoint conventions.
#include <gtest/gtest.h>

#include "fdcosim/coupler/endpoints.hpp"
#include "fdcosim/launcher/progress.hpp"
#include "fdcosim/protocol/progress_line.hpp"

namespace fdcosim::launcher {
namespace {

// What the coupler prints is what the launcher reads (%.9g keeps 9 digits).
TEST(ProgressLine, RoundTrip) {
  const auto parsed = parse_progress_line(protocol::progress_line(1200, 41667, 0.0144, 0.5, 0.0012, 35.1));
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->step, 1200u);
  EXPECT_EQ(parsed->n_steps, 41667u);
  EXPECT_DOUBLE_EQ(parsed->time, 0.0144);
  EXPECT_DOUBLE_EQ(parsed->pull_displacement, 0.0012);
  EXPECT_DOUBLE_EQ(parsed->pull_force, 35.1);
  EXPECT_FALSE(parse_progress_line("[dem] step 3"));
  EXPECT_FALSE(parse_progress_line("@progress step=abc n_steps=3"));
}

// 1000 steps in 2 s is 500 steps/s; 9000 steps remain: ETA 18 s.
TEST(ProgressLine, RateAndEta) {
  ProgressDisplay display;
  const auto t0 = ProgressDisplay::Clock::now();
  display.update({0, 10000, 0.0, 0.1, 0.0, 0.0}, t0);
  display.update({1000, 10000, 0.01, 0.1, 0.002, 12.5}, t0 + std::chrono::seconds(2));
  const std::string line = display.render();
  EXPECT_NE(line.find("step 1000/10000"), std::string::npos) << line;
  EXPECT_NE(line.find("pull 2.000 mm"), std::string::npos) << line;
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

}  // namespace
}  // namespace fdcosim::launcher
