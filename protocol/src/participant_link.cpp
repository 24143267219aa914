#include "fdcosim/protocol/participant_link.hpp"

#include <cstdio>
#include <cstring>

#include <zmq_addon.hpp>

#include "fdcosim/common/durable_file.hpp"
#include "fdcosim/protocol/decode_error.hpp"
#include "fdcosim/protocol/time_check.hpp"

namespace fdcosim::protocol {
namespace {

std::string describe_wait(MessageType expected, std::uint64_t step, double time) {
  if (expected == MessageType::start) return "START";
  return to_string(expected) + " of step " + std::to_string(step) + " (t = " + std::to_string(time) + " s)";
}

std::string hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%x", value);
  return text;
}

/// A monitor endpoint of its own for each link (several links share a
/// context in the tests).
std::string monitor_endpoint(const void* link) {
  return "inproc://fdcosim-link-monitor-" + std::to_string(reinterpret_cast<std::uintptr_t>(link));
}

}  // namespace

LinkOptions link_options_of_case(const casefile::CaseFile& file, Role role) {
  LinkOptions options;
  options.curve = load_client_keys(read_security_settings(file), role);
  return options;
}

ParticipantLink::ParticipantLink(Role role, const std::string& endpoint, std::string solver_name,
                                 std::string solver_version, LinkOptions options, zmq::context_t* context)
    : role_(role),
      solver_name_(std::move(solver_name)),
      solver_version_(std::move(solver_version)),
      options_(options),
      own_context_(context ? nullptr : std::make_unique<zmq::context_t>(1)),
      socket_(context ? *context : *own_context_, zmq::socket_type::dealer),
      monitor_(context ? *context : *own_context_, zmq::socket_type::pair),
      endpoint_(endpoint),
      silence_timeout_(options.handshake_timeout) {
  if (role == Role::coupler) throw std::invalid_argument("ParticipantLink is for the FE or DEM solver, not the coupler");
  // Let the last message (done, error) reach the coupler after we close.
  socket_.set(zmq::sockopt::linger, 2000);
  // ZMTP heartbeats: the link drops if the coupler's host stops answering,
  // even while this solver computes (libzmq's I/O thread answers them).
  socket_.set(zmq::sockopt::heartbeat_ivl, 500);
  socket_.set(zmq::sockopt::heartbeat_timeout, 3000);
  if (options.curve) {
    socket_.set(zmq::sockopt::curve_serverkey, options.curve->coupler_public_key);
    socket_.set(zmq::sockopt::curve_publickey, options.curve->public_key);
    socket_.set(zmq::sockopt::curve_secretkey, options.curve->secret_key);
  }
  const std::string monitor = monitor_endpoint(this);
  if (zmq_socket_monitor(socket_.handle(), monitor.c_str(),
                         ZMQ_EVENT_HANDSHAKE_FAILED_AUTH | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                             ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) != 0)
    throw zmq::error_t();
  monitor_.connect(monitor);
  socket_.connect(endpoint);
}

ParticipantLink::~ParticipantLink() {
  // Stop the monitor before the socket closes (a link refused during the
  // handshake still has it running), so no event is sent to a monitor
  // socket that is going away.
  zmq_socket_monitor(socket_.handle(), nullptr, 0);
}

void ParticipantLink::send(const OutMessage& message) { send_message(socket_, message); }

StartInfo ParticipantLink::hello(double stable_dt, const InterfaceMesh* interface_mesh) {
  Hello hello;
  hello.role = role_;
  hello.solver_name = solver_name_;
  hello.solver_version = solver_version_;
  hello.stable_dt = stable_dt;
  if (interface_mesh) hello.interface = *interface_mesh;
  send(make_hello(hello));
  InMessage message = receive_expected(MessageType::start, 0, 0.0, nullptr);
  zmq_socket_monitor(socket_.handle(), nullptr, 0);  // joined: later reconnections are the heartbeat's business
  start_ = parse_start(message);
  silence_timeout_ = start_.timeout;
  last_step_ = start_.resume_step;
  last_time_ = start_.resume_time;
  return start_;
}

ParticipantLink::SharedArray ParticipantLink::copy_to_buffer(const std::vector<double>& values) {
  auto buffer = pool_.acquire(values.size());
  std::copy(values.begin(), values.end(), buffer->begin());
  return buffer;
}

void ParticipantLink::send_positions(std::uint64_t step, double time, SharedArray positions, SharedArray velocities,
                                     const std::vector<double>& monitor) {
  std::optional<OutFrame> monitor_frame;
  if (!monitor.empty()) monitor_frame = OutFrame::float64_copy(monitor);
  send(make_positions(role_, step, time, OutFrame::float64(std::move(positions)),
                      OutFrame::float64(std::move(velocities)), std::move(monitor_frame)));
}

void ParticipantLink::send_positions(std::uint64_t step, double time, const std::vector<double>& positions,
                                     const std::vector<double>& velocities, const std::vector<double>& monitor) {
  send_positions(step, time, copy_to_buffer(positions), copy_to_buffer(velocities), monitor);
}

ForcesData ParticipantLink::receive_forces(std::uint64_t step, double time) {
  ForcesData data;
  data.message = receive_expected(MessageType::forces, step, time, &data.dt_changed);
  data.forces = parse_forces(data.message);
  check_size("forces", data.forces.size());
  return data;
}

PositionsData ParticipantLink::receive_positions(std::uint64_t step, double time) {
  PositionsData data;
  data.message = receive_expected(MessageType::positions, step, time, &data.dt_changed);
  const PositionsView view = parse_positions(data.message);
  data.positions = view.positions;
  data.velocities = view.velocities;
  check_size("positions", data.positions.size());
  return data;
}

void ParticipantLink::check_size(const char* what, std::size_t n_values) const {
  if (n_values != 3 * start_.n_vertices)
    throw CouplingError(to_string(role_) + ": the coupler sent " + what + " for " + std::to_string(n_values / 3) +
                        " vertices, START announced " + std::to_string(start_.n_vertices));
}

void ParticipantLink::send_forces(std::uint64_t step, double time, SharedArray forces) {
  send(make_forces(role_, step, time, OutFrame::float64(std::move(forces))));
}

void ParticipantLink::send_forces(std::uint64_t step, double time, const std::vector<double>& forces) {
  send_forces(step, time, copy_to_buffer(forces));
}

void ParticipantLink::send_timestep_update(std::uint64_t step, double time, double new_stable_dt) {
  send(make_stable_dt_update(role_, step, time, new_stable_dt));
}

void ParticipantLink::send_done(std::uint64_t step, double time) { send(make_signal(MessageType::done, role_, step, time)); }

std::optional<CheckpointRequest> ParticipantLink::checkpoint_due(std::uint64_t step) {
  // Requests of steps this solver has passed cannot be honoured any more; the
  // coupler sends each in time (checkpoint_lead), so none is expected here.
  while (!checkpoint_requests_.empty() && checkpoint_requests_.front().step < step)
    checkpoint_requests_.erase(checkpoint_requests_.begin());
  if (checkpoint_requests_.empty() || checkpoint_requests_.front().step != step) return std::nullopt;
  CheckpointRequest request = std::move(checkpoint_requests_.front());
  checkpoint_requests_.erase(checkpoint_requests_.begin());
  return request;
}

void ParticipantLink::report_checkpoint(std::uint64_t step, double time,
                                        const std::vector<std::filesystem::path>& files) {
  CheckpointPart part;
  for (const std::filesystem::path& file : files)
    part.files.push_back({file.filename().string(), std::filesystem::file_size(file), common::file_crc32(file)});
  send(make_checkpoint_written(role_, step, time, part));
}

void ParticipantLink::send_error(const std::string& text) noexcept {
  // A link the coupler refused at the handshake has nobody to tell (and a
  // DEALER without a connection would block on send).
  if (refused_) return;
  try {
    socket_.set(zmq::sockopt::sndtimeo, 1000);
    send(make_text_message(MessageType::error, role_, last_step_, last_time_, text));
  } catch (...) {
    // The coupler may be gone already; the solver exits non-zero anyway.
  }
}

void ParticipantLink::refused(const std::string& text) {
  refused_ = true;
  throw CouplingError(text);
}

void ParticipantLink::check_handshake_events() {
  std::vector<zmq::message_t> parts;
  while (zmq::recv_multipart(monitor_, std::back_inserter(parts), zmq::recv_flags::dontwait)) {
    const std::vector<zmq::message_t> event_parts = std::move(parts);
    parts.clear();
    if (event_parts.empty() || event_parts[0].size() < 6) continue;
    std::uint16_t event = 0;
    std::uint32_t value = 0;
    std::memcpy(&event, event_parts[0].data(), sizeof event);
    std::memcpy(&value, static_cast<const char*>(event_parts[0].data()) + 2, sizeof value);
    const std::string who = to_string(role_) + ": the coupler at " + endpoint_;
    if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH)
      refused(who + " refused this solver's CURVE key (ZAP status " + std::to_string(value) +
              "): its [coupling.security] " + to_string(role_) +
              "_public_key is not among the coupler's authorized_keys");
    if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
      if (value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH)
        refused(who + (options_.curve ? " does not use CURVE, and this solver's case has "
                                        "[coupling.security] curve = true"
                                      : " requires CURVE authentication: set [coupling.security] curve = "
                                        "true and this solver's keys in the case"));
      refused(who + " broke off the secure handshake (ZMTP protocol error " + hex(value) +
              "): is [coupling.security] coupler_public_key that coupler's public key?");
    }
    // A CURVE server that cannot read this client's handshake (it was
    // encrypted for another server key) just closes the connection; once
    // could be a coupler going away, a few times in a row is the key.
    if (event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL && options_.curve && ++handshakes_closed_ >= 3)
      refused(who + " closed the connection during the CURVE handshake " + std::to_string(handshakes_closed_) +
              " times: is [coupling.security] coupler_public_key that coupler's public key?");
  }
}

InMessage ParticipantLink::receive_expected(MessageType expected, std::uint64_t step, double time, bool* dt_changed) {
  last_step_ = step;
  last_time_ = time;
  const std::string waiting_for = describe_wait(expected, step, time);
  const bool handshake = expected == MessageType::start;
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(silence_timeout_);
  while (true) {
    // Until START, the monitor's handshake failures end the wait at once.
    zmq::pollitem_t items[2] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}, {monitor_.handle(), 0, ZMQ_POLLIN, 0}};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    int ready = 0;
    try {
      ready = left.count() > 0 ? zmq::poll(items, handshake ? 2 : 1, left) : 0;
    } catch (const zmq::error_t& error) {
      if (error.num() != EINTR) throw;
      continue;  // a signal the solver handles itself
    }
    if (handshake && (items[1].revents & ZMQ_POLLIN)) {
      check_handshake_events();
      if (!(items[0].revents & ZMQ_POLLIN)) continue;
    }
    if (ready == 0)
      throw CouplingError(to_string(role_) + ": no message from the coupler for " + std::to_string(silence_timeout_) +
                          " s while waiting for " + waiting_for + " (the coupler is gone or hung)");
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(socket_, std::back_inserter(parts))) continue;
    deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(silence_timeout_);  // silence, not total
    InMessage message;
    try {
      message = decode_message(std::move(parts));
      validate_schema(message);
    } catch (const DecodeError& error) {
      throw CouplingError(to_string(role_) + ": bad message from the coupler while waiting for " + waiting_for + ": " +
                          error.what());
    }
    const MessageType type = message.header.type;
    if (message.header.sender != Role::coupler)
      throw CouplingError(to_string(role_) + ": message from " + to_string(message.header.sender) +
                          " where only the coupler talks to solvers");
    if (type == MessageType::ping) {
      send(make_signal(MessageType::pong, role_, step, time));
      continue;
    }
    if (type == MessageType::stop) throw PeerStopped(parse_text(message));
    if (type == MessageType::error)
      throw CouplingError(to_string(role_) + ": the coupler reports: " + parse_text(message));
    if (type == MessageType::timestep_update && expected != MessageType::start) {
      held_change_ = parse_dt_change(message);
      continue;
    }
    if (type == MessageType::checkpoint && expected != MessageType::start) {
      checkpoint_requests_.push_back(parse_checkpoint_request(message));
      continue;
    }
    if (held_change_ && expected != MessageType::start && step >= held_change_->effective_step) {
      start_.dt = held_change_->dt;
      start_.n_steps = held_change_->n_steps;
      start_.subcycles = held_change_->subcycles;
      held_change_.reset();
      if (dt_changed) *dt_changed = true;
    }
    if (type != expected)
      throw CouplingError(to_string(role_) + ": unexpected " + to_string(type) + " from the coupler while waiting for " +
                          waiting_for);
    if (expected != MessageType::start &&
        (message.header.step != step || !times_match(message.header.time, time, start_.dt)))
      throw CouplingError(to_string(role_) + ": the coupler sent " + to_string(type) + " of step " +
                          std::to_string(message.header.step) + " (t = " + std::to_string(message.header.time) +
                          " s) while this solver is at " + waiting_for);
    return message;
  }
}

}  // namespace fdcosim::protocol
