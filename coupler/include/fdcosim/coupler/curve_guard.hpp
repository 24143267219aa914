// The coupler's side of CurveZMQ ([coupling.security] curve = true): makes
// its ROUTER a CURVE server, answers ZeroMQ's authentication requests (ZAP,
// RFC 27, on inproc://zeromq.zap.01 of the coupler's context) accepting only
// the authorized client public keys, and logs every refused connection with
// the reason: "unknown public key" (ZAP gives the peer's address and key) or
// "no CURVE" (the socket monitor's handshake failure: a peer speaking the
// plain protocol is turned away before authentication, so ZeroMQ reports
// only the coupler's endpoint it came in on). The coupler's loop polls both
// sockets (pollitems), so no thread is needed.
#pragma once

#include <cstddef>
#include <map>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "fdcosim/protocol/link_security.hpp"

namespace fdcosim::coupler {

class CurveGuard {
 public:
  /// Sets `router`'s CURVE server options (before it binds) and binds the
  /// ZAP handler in `context`; one per context.
  CurveGuard(zmq::context_t& context, zmq::socket_t& router, const protocol::ServerKeys& keys);
  ~CurveGuard();
  CurveGuard(const CurveGuard&) = delete;
  CurveGuard& operator=(const CurveGuard&) = delete;

  /// The ZAP socket and the monitor, for the coupler's poll.
  zmq::pollitem_t zap_item() { return {zap_.handle(), 0, ZMQ_POLLIN, 0}; }
  zmq::pollitem_t monitor_item() { return {monitor_.handle(), 0, ZMQ_POLLIN, 0}; }

  /// Answers the waiting authentication requests; logs refusals.
  void serve(std::ostream& log);
  /// Reads the monitor's handshake failures; logs them.
  void read_monitor(std::ostream& log);

  /// Connections refused so far, and the last reason (for the startup timeout's message).
  std::size_t refused() const { return refused_; }
  const std::string& last_refusal() const { return last_refusal_; }

 private:
  void refuse(std::ostream& log, const std::string& what);

  zmq::socket_t zap_;
  zmq::socket_t& router_;
  zmq::socket_t monitor_;
  std::set<std::string> authorized_;  // Z85 public keys
  std::map<std::string, std::size_t> refusal_counts_;
  std::size_t refused_ = 0;
  std::string last_refusal_;
};

}  // namespace fdcosim::coupler
