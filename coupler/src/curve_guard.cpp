#include "fdcosim/coupler/curve_guard.hpp"

#include <array>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <zmq_addon.hpp>

namespace fdcosim::coupler {
namespace {

const char* const zap_endpoint = "inproc://zeromq.zap.01";  // fixed by RFC 27

std::string monitor_endpoint(const void* guard) {
  return "inproc://fdcosim-coupler-monitor-" + std::to_string(reinterpret_cast<std::uintptr_t>(guard));
}

std::string hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%x", value);
  return text;
}

}  // namespace

CurveGuard::CurveGuard(zmq::context_t& context, zmq::socket_t& router, const protocol::ServerKeys& keys)
    : zap_(context, zmq::socket_type::rep),
      router_(router),
      monitor_(context, zmq::socket_type::pair),
      authorized_(keys.authorized.begin(), keys.authorized.end()) {
  try {
    zap_.bind(zap_endpoint);
  } catch (const zmq::error_t& error) {
    throw std::runtime_error(std::string("cannot start the CURVE authentication handler on ") + zap_endpoint + ": " +
                             error.what());
  }
  zap_.set(zmq::sockopt::linger, 0);
  router.set(zmq::sockopt::curve_server, 1);
  router.set(zmq::sockopt::curve_secretkey, keys.secret_key);
  const std::string monitor = monitor_endpoint(this);
  if (zmq_socket_monitor(router.handle(), monitor.c_str(),
                         ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) != 0)
    throw std::runtime_error(std::string("cannot monitor the coupler's socket: ") + zmq_strerror(zmq_errno()));
  monitor_.connect(monitor);
}

CurveGuard::~CurveGuard() { zmq_socket_monitor(router_.handle(), nullptr, 0); }

void CurveGuard::refuse(std::ostream& log, const std::string& what) {
  ++refused_;
  last_refusal_ = what;
  // A refused solver retries every 100 ms (ZeroMQ's reconnect): the first
  // refusal of each kind is logged, then every tenfold count.
  const std::size_t n = ++refusal_counts_[what];
  if (n == 1 || n == 10 || n == 100 || n == 1000 || n % 10000 == 0)
    log << "fdcosim-coupler: refused a connection " << what << (n > 1 ? " (" + std::to_string(n) + " times)" : "")
        << std::endl;
}

void CurveGuard::serve(std::ostream& log) {
  std::vector<zmq::message_t> request;
  while (zmq::recv_multipart(zap_, std::back_inserter(request), zmq::recv_flags::dontwait)) {
    // RFC 27: version, request id, domain, address, identity, mechanism, credentials.
    const bool well_formed = request.size() >= 6 && request[0].to_string() == "1.0";
    const std::string request_id = request.size() > 1 ? request[1].to_string() : "";
    const std::string address = request.size() > 3 ? request[3].to_string() : "?";
    const std::string mechanism = request.size() > 5 ? request[5].to_string() : "";
    std::string key;
    if (mechanism == "CURVE" && request.size() >= 7 && request[6].size() == 32) {
      std::array<char, 41> z85{};
      zmq_z85_encode(z85.data(), static_cast<const std::uint8_t*>(request[6].data()), 32);
      key = z85.data();
    }
    const bool accepted = well_formed && !key.empty() && authorized_.count(key);
    std::string reason;
    if (!accepted) {
      reason = key.empty() ? "no CURVE (mechanism " + (mechanism.empty() ? std::string("none") : mechanism) + ")"
                           : "unknown public key " + key + " (not in [coupling.security] authorized_keys)";
      refuse(log, "from " + address + ": " + reason);
    }
    const std::string reply[] = {"1.0", request_id, accepted ? "200" : "400", accepted ? "OK" : reason, key, ""};
    for (std::size_t i = 0; i < std::size(reply); ++i)
      zap_.send(zmq::buffer(reply[i]), i + 1 < std::size(reply) ? zmq::send_flags::sndmore : zmq::send_flags::none);
    request.clear();
  }
}

void CurveGuard::read_monitor(std::ostream& log) {
  std::vector<zmq::message_t> event;
  while (zmq::recv_multipart(monitor_, std::back_inserter(event), zmq::recv_flags::dontwait)) {
    if (event.size() < 2 || event[0].size() < 6) {
      event.clear();
      continue;
    }
    std::uint16_t id = 0;
    std::uint32_t value = 0;
    std::memcpy(&id, event[0].data(), sizeof id);
    std::memcpy(&value, static_cast<const char*>(event[0].data()) + 2, sizeof value);
    const std::string endpoint = event[1].to_string();
    if (id == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL && value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH)
      refuse(log, "on " + endpoint + ": no CURVE (the peer speaks the plain protocol; ZeroMQ does not report its "
                  "address before authentication)");
    else if (id == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL)
      refuse(log, "on " + endpoint + ": broken CURVE handshake (ZMTP protocol error " + hex(value) +
                      "; a peer with the wrong coupler_public_key?)");
    else
      // The peer hung up first: one without CURVE that saw the coupler's
      // mechanism (which side notices the mismatch first is a race), or a
      // port scanner.
      refuse(log, "on " + endpoint + ": the peer hung up during the handshake (" +
                      zmq_strerror(static_cast<int>(value)) + "): no CURVE, or not this coupler's public key");
    event.clear();
  }
}

}  // namespace fdcosim::coupler
