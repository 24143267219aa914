// Typed messages: every builder's output parses back to the same content, the
// frame-level checks (count, sizes, NaN/Inf) catch corrupted payloads, and the
// schema checks catch well-formed frames that do not fit the message type.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fdcosim/protocol/buffer_pool.hpp"
#include "fdcosim/protocol/decode_error.hpp"
#include "fdcosim/protocol/messages.hpp"

namespace fdcosim::protocol {
namespace {

// Encodes like send_message does, but into message parts instead of a socket.
std::vector<zmq::message_t> to_parts(const OutMessage& message) {
  Header header = message.header;
  header.payload.clear();
  for (const auto& frame : message.frames) header.payload.push_back({frame.dtype(), frame.count()});
  std::vector<zmq::message_t> parts;
  parts.emplace_back(header.encoded_size());
  encode_header(header, static_cast<std::byte*>(parts[0].data()));
  for (const auto& frame : message.frames) parts.push_back(frame.to_zmq());
  return parts;
}

InMessage round_trip(const OutMessage& message) { return decode_message(to_parts(message)); }

DecodeError::Kind kind_of_failure(std::vector<zmq::message_t>&& parts) {
  try {
    validate_schema(decode_message(std::move(parts)));
  } catch (const DecodeError& error) {
    return error.kind();
  }
  ADD_FAILURE() << "a bad message was accepted";
  return DecodeError::Kind::bad_header;
}

InterfaceMesh two_quads() {
  InterfaceMesh mesh;
  mesh.node_ids = {10, 11, 12, 13, 14, 15};
  mesh.coordinates = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0, 2, 1, 0};
  mesh.quads = {0, 1, 2, 3, 1, 4, 5, 2};
  return mesh;
}

TEST(Messages, HelloRoundTripCarriesTheInterface) {
  Hello hello;
  hello.role = Role::fe;
  hello.solver_name = "fdcosim-fe";
  hello.solver_version = "0.1.0";
  hello.stable_dt = 6.1e-6;
  hello.interface = two_quads();
  const Hello parsed = parse_hello(round_trip(make_hello(hello)));
  EXPECT_EQ(parsed.role, Role::fe);
  EXPECT_EQ(parsed.solver_name, "fdcosim-fe");
  EXPECT_EQ(parsed.stable_dt, 6.1e-6);
  ASSERT_TRUE(parsed.interface);
  EXPECT_EQ(parsed.interface->node_ids, hello.interface->node_ids);
  EXPECT_EQ(parsed.interface->coordinates, hello.interface->coordinates);
  EXPECT_EQ(parsed.interface->quads, hello.interface->quads);
  EXPECT_TRUE(parsed.interface->node_masses.empty());
  // The optional node masses travel in a seventh frame; a non-positive one is refused.
  hello.interface->node_masses = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  EXPECT_EQ(parse_hello(round_trip(make_hello(hello))).interface->node_masses, hello.interface->node_masses);
  hello.interface->node_masses[2] = 0.0;
  EXPECT_THROW(parse_hello(round_trip(make_hello(hello))), DecodeError);
}

TEST(Messages, StartRoundTrip) {
  StartInfo start;
  start.dt = 1.2e-5;
  start.end_time = 0.5;
  start.timeout = 5;
  start.n_steps = 41667;
  start.subcycles = 3;
  start.n_vertices = 4;
  start.output_dir = "results/x";
  start.triangles = {0, 1, 3, 1, 2, 3};
  start.vertex_coordinates = std::vector<double>(12, 0.5);
  const StartInfo parsed = parse_start(round_trip(make_start(start)));
  EXPECT_EQ(parsed.dt, start.dt);
  EXPECT_EQ(parsed.n_steps, start.n_steps);
  EXPECT_EQ(parsed.subcycles, 3u);
  EXPECT_EQ(parsed.output_dir, "results/x");
  EXPECT_EQ(parsed.triangles, start.triangles);
  EXPECT_EQ(parsed.vertex_coordinates, start.vertex_coordinates);
  EXPECT_TRUE(parsed.vertex_masses.empty());
  start.vertex_masses = {1.0, 2.0, 3.0, 4.0};  // optional sixth frame, one per vertex
  EXPECT_EQ(parse_start(round_trip(make_start(start))).vertex_masses, start.vertex_masses);
  start.vertex_masses.pop_back();
  EXPECT_THROW(parse_start(round_trip(make_start(start))), DecodeError);
}

// Zero copy: the frame must reference the sender's array, not a copy, and
// the pool must not hand the array out again while a frame still holds it.
TEST(Messages, SharedArraysAreSentWithoutCopyAndPoolWaitsForRelease) {
  BufferPool<double> pool;
  auto positions = pool.acquire(6);
  for (int i = 0; i < 6; ++i) (*positions)[i] = i;
  zmq::message_t frame = OutFrame::float64(positions).to_zmq();
  EXPECT_EQ(frame.data(), positions->data());
  auto other = pool.acquire(6);
  EXPECT_NE(other.get(), positions.get()) << "pool reused a buffer ZeroMQ still holds";
  other.reset();
  frame = zmq::message_t();  // ZeroMQ releases its reference
  positions.reset();
  EXPECT_EQ(pool.n_buffers(), 2u);
  auto reused = pool.acquire(6);
  EXPECT_EQ(pool.n_buffers(), 2u) << "a released buffer should be reused";
}

TEST(Messages, PositionsWithMonitorRoundTrip) {
  std::vector<double> x = {1, 2, 3, 4, 5, 6}, v = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const InMessage in = round_trip(make_positions(Role::fe, 7, 7e-5, OutFrame::float64_copy(x), OutFrame::float64_copy(v),
                                                 OutFrame::float64_copy(std::vector<double>{0.001, 250.0})));
  const PositionsView view = parse_positions(in);
  EXPECT_EQ(in.header.step, 7u);
  EXPECT_EQ(view.positions.to_vector(), x);
  EXPECT_EQ(view.velocities.to_vector(), v);
  EXPECT_EQ(view.monitor.to_vector(), (std::vector<double>{0.001, 250.0}));
}

TEST(Messages, NaNAndInfInPayloadsAreRefused) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    std::vector<double> f = {1, 2, bad};
    EXPECT_EQ(kind_of_failure(to_parts(make_forces(Role::dem, 0, 0.0, OutFrame::float64_copy(f))))
              , DecodeError::Kind::bad_value);
  }
}

TEST(Messages, MissingAndExtraFramesAreRefused) {
  std::vector<double> x(6, 1.0);
  auto parts = to_parts(make_positions(Role::fe, 0, 0.0, OutFrame::float64_copy(x), OutFrame::float64_copy(x)));
  parts.pop_back();
  EXPECT_EQ(kind_of_failure(std::move(parts)), DecodeError::Kind::frame_count);
  auto extra = to_parts(make_forces(Role::dem, 0, 0.0, OutFrame::float64_copy(x)));
  extra.emplace_back(8);
  EXPECT_EQ(kind_of_failure(std::move(extra)), DecodeError::Kind::frame_count);
}

TEST(Messages, FrameSizeDifferentFromDescriptorIsRefused) {
  std::vector<double> x(6, 1.0);
  auto parts = to_parts(make_forces(Role::dem, 0, 0.0, OutFrame::float64_copy(x)));
  parts[1] = zmq::message_t(5 * sizeof(double) + 3);
  EXPECT_EQ(kind_of_failure(std::move(parts)), DecodeError::Kind::frame_size);
}

TEST(Messages, SchemaViolationsAreRefused) {
  std::vector<double> x(6, 1.0), v(3, 1.0), not_xyz(4, 1.0);
  // velocities must match positions
  EXPECT_EQ(kind_of_failure(to_parts(make_positions(Role::fe, 0, 0.0, OutFrame::float64_copy(x),
                                                    OutFrame::float64_copy(v)))),
            DecodeError::Kind::bad_schema);
  // forces come in x, y, z triples
  EXPECT_EQ(kind_of_failure(to_parts(make_forces(Role::dem, 0, 0.0, OutFrame::float64_copy(not_xyz)))),
            DecodeError::Kind::bad_schema);
  // only the coupler sends start
  StartInfo start;
  start.dt = 1;
  start.timeout = 1;
  OutMessage forged = make_start(start);
  forged.header.sender = Role::dem;
  EXPECT_EQ(kind_of_failure(to_parts(forged)), DecodeError::Kind::bad_schema);
  // a quad that names a node that does not exist
  Hello hello;
  hello.stable_dt = 1e-6;
  hello.interface = two_quads();
  hello.interface->quads[7] = 6;
  EXPECT_EQ(kind_of_failure(to_parts(make_hello(hello))), DecodeError::Kind::bad_schema);
  // a non-positive stable step
  hello.interface.reset();
  hello.stable_dt = 0.0;
  EXPECT_EQ(kind_of_failure(to_parts(make_hello(hello))), DecodeError::Kind::bad_schema);
}

// A frame is read correctly wherever ZeroMQ stores its bytes (small frames
// live inside the message object, at an address that need not be 8-aligned).
TEST(Messages, MisalignedFrameIsReadCorrectly) {
  std::vector<double> f = {1.5, -2.5, 3.25};
  auto parts = to_parts(make_forces(Role::dem, 0, 0.0, OutFrame::float64_copy(f)));
  std::vector<char> storage(3 * sizeof(double) + 1);
  std::memcpy(storage.data() + 1, f.data(), 3 * sizeof(double));
  parts[1] = zmq::message_t(storage.data() + 1, 3 * sizeof(double));
  const InMessage in = decode_message(std::move(parts));
  EXPECT_EQ(parse_forces(in).to_vector(), f);
}

}  // namespace
}  // namespace fdcosim::protocol
