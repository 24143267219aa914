// Failures the coupler must catch and turn into a clean stop of everyone,
// with a message naming the participant, the step and the time.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <future>
#include <thread>

#include <zmq_addon.hpp>

#include "coupled_run.hpp"
#include "peer_process.hpp"
#include "fdcosim/coupler/endpoints.hpp"
#include "fdcosim/protocol/header.hpp"
#include "fdcosim/protocol/participant_link.hpp"

namespace fdcosim::testing {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A data message labelled with the wrong step is refused: the coupler names
// the sender and both steps, and the partner is told to stop.
TEST(CouplerRefuses, MessageOfTheWrongStep) {
  PeerScript dem;
  dem.fault = Fault::wrong_step;
  dem.fault_step = 4;
  const CoupledRun run = run_coupled(Transport::inproc, test_coupling(), PeerScript{}, dem);
  EXPECT_TRUE(contains(run.failure, "participant dem sent forces of step 5")) << run.failure;
  EXPECT_TRUE(contains(run.failure, "expected step 4")) << run.failure;
  EXPECT_TRUE(run.fe.stopped) << run.fe.error;
}

// A time half a step off is refused even when the step index is right
// (tolerance 1e-3 dt, see time_check.hpp).
TEST(CouplerRefuses, MessageOfTheWrongTime) {
  PeerScript fe;
  fe.fault = Fault::wrong_time;
  fe.fault_step = 3;
  const CoupledRun run = run_coupled(Transport::ipc, test_coupling(), fe, PeerScript{});
  EXPECT_TRUE(contains(run.failure, "participant fe sent positions of step 3")) << run.failure;
  EXPECT_TRUE(contains(run.failure, "at step 3 (t = ")) << run.failure;
  EXPECT_TRUE(run.dem.stopped) << run.dem.error;
}

// A peer of another protocol version is refused with a message naming both
// versions, and the run still completes with the right peers.
TEST(CouplerRefuses, PeerOfAnotherProtocolVersion) {
  LiveCoupler live(Transport::tcp, test_coupling());
  zmq::socket_t stale(live.context(), zmq::socket_type::dealer);
  stale.connect(live.endpoint());
  protocol::Header header;
  header.version = protocol::protocol_version + 1;
  header.type = protocol::MessageType::hello;
  header.sender = protocol::Role::fe;
  zmq::message_t frame(header.encoded_size());
  protocol::encode_header(header, static_cast<std::byte*>(frame.data()));
  stale.send(frame, zmq::send_flags::none);
  std::vector<zmq::message_t> reply;
  stale.set(zmq::sockopt::rcvtimeo, 5000);
  ASSERT_TRUE(zmq::recv_multipart(stale, std::back_inserter(reply)));
  const protocol::InMessage refusal = protocol::decode_message(std::move(reply));
  EXPECT_EQ(refusal.header.type, protocol::MessageType::error);
  const std::string text = protocol::parse_text(refusal);
  EXPECT_TRUE(contains(text, "version " + std::to_string(protocol::protocol_version + 1))) << text;
  EXPECT_TRUE(contains(text, "version " + std::to_string(protocol::protocol_version))) << text;

  PeerScript fe, dem;
  fe.role = protocol::Role::fe;
  dem.role = protocol::Role::dem;
  fe.endpoint = dem.endpoint = live.endpoint();
  auto fe_result = std::async(std::launch::async, run_scripted, fe);
  auto dem_result = std::async(std::launch::async, run_scripted, dem);
  EXPECT_EQ(live.failure().get(), "");
  EXPECT_EQ(live.summary().n_steps, 20u);
  EXPECT_EQ(fe_result.get().error, "");
  EXPECT_EQ(dem_result.get().error, "");
}

// A solver's own error report ends the run, and its text reaches the user.
TEST(CouplerRefuses, SolverErrorIsPassedOn) {
  LiveCoupler live(Transport::inproc, test_coupling());
  PeerScript fe;
  fe.role = protocol::Role::fe;
  fe.endpoint = live.endpoint();
  fe.context = &live.context();
  auto fe_result = std::async(std::launch::async, run_scripted, fe);
  protocol::ParticipantLink dem(protocol::Role::dem, live.endpoint(), "dem", "test", {}, &live.context());
  dem.hello(1e-5, nullptr);
  dem.send_error("contact list overflow in cell 17");
  const std::string failure = live.failure().get();
  EXPECT_TRUE(contains(failure, "participant dem reported an error: contact list overflow in cell 17")) << failure;
  EXPECT_TRUE(fe_result.get().stopped);
}

std::vector<std::string> peer_command(const std::string& role, const std::string& endpoint,
                                      std::vector<std::string> extra = {}) {
  std::vector<std::string> command = {FDCOSIM_TEST_PEER, "--role", role, "--endpoint", endpoint};
  command.insert(command.end(), extra.begin(), extra.end());
  return command;
}

/// The coupler in this process, both peers as processes (ipc and tcp).
class PeerProcesses : public ::testing::TestWithParam<Transport> {};

// Kill -9 the DEM mid-run: the coupler must notice (ping to a peer whose
// connection dropped) and stop everyone within 5 s (the default timeout),
// although its hang timeout is longer.
TEST_P(PeerProcesses, KilledPeerStopsEverythingWithin5s) {
  auto coupling = test_coupling();
  coupling.n_steps = 100000;
  coupling.timeout = 30.0;
  LiveCoupler live(GetParam(), coupling);
  auto& failure = live.failure();
  const std::string endpoint = coupler::connect_endpoint(live.endpoint());
  PeerProcess fe(peer_command("fe", endpoint, {"--step-seconds", "0.002"}));
  PeerProcess dem(peer_command("dem", endpoint));
  ASSERT_TRUE(live.wait_until_started(20.0)) << "the peers never joined";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a few dozen steps
  ASSERT_FALSE(fe.wait_for(0)) << "the FE ended before the kill";
  const auto killed = std::chrono::steady_clock::now();
  dem.kill_now();
  ASSERT_EQ(failure.wait_for(std::chrono::seconds(5)), std::future_status::ready) << "coupler still running 5 s after the kill";
  const std::string text = failure.get();
  EXPECT_TRUE(contains(text, "participant dem lost its connection")) << text;
  EXPECT_TRUE(contains(text, "at step ")) << text;
  const double remaining = 5.0 - std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  const auto fe_status = fe.wait_for(std::max(0.0, remaining));
  ASSERT_TRUE(fe_status) << "the FE was left running";
  EXPECT_EQ(*fe_status, 2) << "the FE should exit non-zero after the stop";
}

// A peer that stops answering (alive but stuck) is caught by the timeout.
TEST_P(PeerProcesses, HangingPeerIsStoppedAfterTheTimeout) {
  auto coupling = test_coupling();
  coupling.n_steps = 1000;
  coupling.timeout = 1.0;
  LiveCoupler live(GetParam(), coupling);
  auto& failure = live.failure();
  const std::string endpoint = coupler::connect_endpoint(live.endpoint());
  PeerProcess fe(peer_command("fe", endpoint));
  PeerProcess dem(peer_command("dem", endpoint, {"--fault", "hang", "--fault-step", "10"}));
  ASSERT_EQ(failure.wait_for(std::chrono::seconds(5)), std::future_status::ready) << "hung peer not detected within 5 s";
  const std::string text = failure.get();
  EXPECT_TRUE(contains(text, "participant dem sent nothing for")) << text;
  EXPECT_TRUE(contains(text, "at step 10 (t = ")) << text;
  ASSERT_TRUE(fe.wait_for(5.0)) << "the FE was left running";
}

INSTANTIATE_TEST_SUITE_P(Sockets, PeerProcesses, ::testing::Values(Transport::ipc, Transport::tcp),
                         [](const auto& info) { return to_string(info.param); });

}  // namespace
}  // namespace fdcosim::testing
