#include "fdcosim/coupler/replay.hpp"

#include <chrono>
#include <cmath>
#include <iostream>

#include <zmq_addon.hpp>

#include "fdcosim/coupler/coupler.hpp"
#include "fdcosim/coupler/interface_map.hpp"
#include "fdcosim/coupler/trace.hpp"
#include "fdcosim/protocol/decode_error.hpp"
#include "fdcosim/protocol/time_check.hpp"

namespace fdcosim::coupler {

using protocol::InMessage;
using protocol::MessageType;
using protocol::OutFrame;
using protocol::Role;

struct Replayer::Impl {
  zmq::socket_t socket;
  TraceReader trace;
  Role role;
  double timeout;
  std::ostream& log;
  std::string routing_id;
  ReplayReport report;

  Impl(zmq::context_t& context, const std::filesystem::path& path, Role r, double t, std::ostream* l)
      : socket(context, zmq::socket_type::router), trace(path), role(r), timeout(t), log(l ? *l : std::cerr) {
    socket.set(zmq::sockopt::router_mandatory, 1);
    socket.set(zmq::sockopt::linger, 1000);
  }

  [[noreturn]] void fail(const std::string& message) {
    if (!routing_id.empty()) {
      try {
        protocol::send_message(socket, protocol::make_text_message(MessageType::stop, Role::coupler, 0, 0.0, message),
                               &routing_id);
      } catch (const zmq::error_t&) {
      }
    }
    throw CouplerFailure(message);
  }

  void send(const protocol::OutMessage& message) {
    try {
      protocol::send_message(socket, message, &routing_id);
    } catch (const zmq::error_t& error) {
      fail(protocol::to_string(role) + " cannot be reached: " + error.what());
    }
  }

  /// The next message from the solver (pongs skipped); the first one fixes
  /// the solver's routing id.
  InMessage receive(const std::string& waiting_for) {
    while (true) {
      zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
      if (zmq::poll(&item, 1, std::chrono::milliseconds(static_cast<long>(timeout * 1000))) == 0)
        fail(protocol::to_string(role) + " sent nothing for " + std::to_string(timeout) + " s while the replay waited for " +
             waiting_for);
      std::vector<zmq::message_t> parts;
      if (!zmq::recv_multipart(socket, std::back_inserter(parts)) || parts.size() < 2) continue;
      const std::string from = parts[0].to_string();
      if (!routing_id.empty() && from != routing_id) continue;  // not the solver under replay
      std::vector<zmq::message_t> frames(std::make_move_iterator(parts.begin() + 1), std::make_move_iterator(parts.end()));
      InMessage message;
      try {
        message = protocol::decode_message(std::move(frames));
        protocol::validate_schema(message);
      } catch (const protocol::DecodeError& error) {
        fail(protocol::to_string(role) + " sent a malformed message: " + error.what());
      }
      routing_id = from;
      if (message.header.type == MessageType::pong) continue;
      if (message.header.type == MessageType::error)
        fail(protocol::to_string(role) + " reported an error: " + protocol::parse_text(message));
      return message;
    }
  }

  void expect(const InMessage& message, MessageType type, std::uint64_t step, double time, double dt) {
    if (message.header.type != type || message.header.step != step || !protocol::times_match(message.header.time, time, dt))
      fail(protocol::to_string(role) + " sent " + protocol::to_string(message.header.type) + " of step " +
           std::to_string(message.header.step) + " (t = " + std::to_string(message.header.time) + " s), the trace has " +
           protocol::to_string(type) + " of step " + std::to_string(step) + " (t = " + std::to_string(time) + " s)");
  }

  void compare(const std::string& stream, std::uint64_t step, const protocol::ArrayView<double>& sent,
               const std::vector<double>& recorded) {
    if (sent.size() != recorded.size())
      fail(stream + " of step " + std::to_string(step) + ": " + std::to_string(sent.size()) + " values, the trace has " +
           std::to_string(recorded.size()));
    double scale = 0.0;
    for (double r : recorded) scale = std::max(scale, std::abs(r));
    for (std::size_t i = 0; i < sent.size(); ++i) {
      const double difference = std::abs(sent[i] - recorded[i]);
      if (difference > report.max_abs_difference) {
        report.max_abs_difference = difference;
        report.worst = stream + " step " + std::to_string(step) + " value " + std::to_string(i);
      }
      if (scale > 0.0) report.max_relative_difference = std::max(report.max_relative_difference, difference / scale);
    }
  }

  ReplayReport run() {
    const TraceRunInfo run = trace.run();
    const protocol::InterfaceMesh mesh = trace.interface_mesh();
    const InterfaceMap map(mesh);
    const auto changes = trace.dt_changes();

    InMessage hello_message = receive("hello");
    if (hello_message.header.type != MessageType::hello || hello_message.header.sender != role)
      fail("expected the " + protocol::to_string(role) + " solver's hello, got " +
           protocol::to_string(hello_message.header.type) + " from " + protocol::to_string(hello_message.header.sender));
    const protocol::Hello hello = protocol::parse_hello(hello_message);
    if (role == Role::fe) {
      if (!hello.interface || hello.interface->coordinates.size() != mesh.coordinates.size() ||
          hello.interface->quads != mesh.quads)
        fail("the fe solver's interface differs from the recorded one");
    }
    protocol::StartInfo start;
    start.dt = run.dt;
    start.end_time = run.end_time;
    start.timeout = timeout;
    start.n_steps = run.n_steps;
    start.output_dir = "";
    if (role == Role::fe) {
      start.subcycles = run.fe_subcycles;
      start.n_vertices = map.n_nodes();
    } else {
      start.n_vertices = map.n_vertices();
      start.triangles = map.triangles();
      start.vertex_coordinates.resize(3 * map.n_vertices());
      map.nodes_to_vertices(mesh.coordinates.data(), start.vertex_coordinates.data());
    }
    send(protocol::make_start(start));

    std::uint64_t n_steps = run.n_steps;
    double dt = run.dt;
    std::size_t next_change = 0;
    const std::string prefix = role == Role::fe ? "fe/" : "dem/";
    const std::size_t n_records = trace.n_records(prefix + "positions");
    for (std::uint64_t n = 0; n < n_steps; ++n) {
      if (n >= n_records) fail("the trace ends at step " + std::to_string(n_records) + " of " + std::to_string(n_steps));
      // As the coupler does: the DEM is told a step early (it prepares a
      // step's grain forces before that step's positions arrive).
      if (next_change < changes.size() && changes[next_change].effective_step <= n + protocol::dt_change_lead(role)) {
        const TraceDtChange& c = changes[next_change++];
        send(protocol::make_dt_change({c.dt, c.effective_step, c.n_steps, role == Role::fe ? c.fe_subcycles : 1}, 0.0));
      }
      if (next_change > 0 && changes[next_change - 1].effective_step == n) {
        n_steps = changes[next_change - 1].n_steps;
        dt = changes[next_change - 1].dt;
      }
      std::uint64_t step = 0;
      double time = 0.0;
      if (role == Role::fe) {
        const auto positions = trace.values("fe/positions", n, &step, &time);
        const InMessage message = receive("positions of step " + std::to_string(n));
        expect(message, MessageType::positions, step, time, dt);
        const protocol::PositionsView view = protocol::parse_positions(message);
        compare("fe/positions", n, view.positions, positions);
        compare("fe/velocities", n, view.velocities, trace.values("fe/velocities", n));
        const auto forces = trace.values("fe/forces", n, &step, &time);
        send(protocol::make_forces(Role::coupler, step, time, OutFrame::float64_copy(forces)));
      } else {
        const auto positions = trace.values("dem/positions", n, &step, &time);
        const auto velocities = trace.values("dem/velocities", n);
        send(protocol::make_positions(Role::coupler, step, time, OutFrame::float64_copy(positions),
                                      OutFrame::float64_copy(velocities)));
        const InMessage message = receive("forces of step " + std::to_string(n));
        expect(message, MessageType::forces, step, time, dt);
        compare("dem/forces", n, protocol::parse_forces(message), trace.values("dem/forces", n));
      }
    }
    const InMessage done = receive("done");
    if (done.header.type != MessageType::done) fail("expected done, got " + protocol::to_string(done.header.type));
    report.n_steps = n_steps;
    return report;
  }
};

Replayer::Replayer(zmq::context_t& context, const std::filesystem::path& trace, Role role, double timeout,
                   std::ostream* log)
    : impl_(std::make_unique<Impl>(context, trace, role, timeout, log)) {}

Replayer::~Replayer() = default;

std::string Replayer::bind(const std::string& endpoint) {
  impl_->socket.bind(endpoint);
  return impl_->socket.get(zmq::sockopt::last_endpoint);
}

ReplayReport Replayer::run() { return impl_->run(); }

}  // namespace fdcosim::coupler
