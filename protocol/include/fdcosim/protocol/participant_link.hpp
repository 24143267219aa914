// ParticipantLink: what a solver (FE or DEM) uses to take part in a coupled
// run. It hides the sockets, the handshake, heartbeats and timestep updates.
//
// Call order (both solvers; t starts at 0):
//
//   ParticipantLink link(Role::fe, endpoint, "fdcosim-fe", FDCOSIM_VERSION);
//   StartInfo start = link.hello(stable_dt, &interface_mesh);  // DEM passes nullptr;
//                                                              // blocks until the coupler sends START
//   double t = 0.0;
//   for (std::uint64_t n = 0; n < link.n_steps(); ++n) {       // n_steps() may grow after a dt change
//     FE:  link.send_positions(n, t, x, v, {pull_displacement, pull_force});
//          ForcesData f = link.receive_forces(n, t);           // nodal forces 3N (node order of the hello)
//          advance link.subcycles() substeps of link.dt() / link.subcycles() with f held over the step
//     DEM: PositionsData p = link.receive_positions(n, t);     // triangle vertices 3V (see start.triangles)
//          advance one step of link.dt() against the triangles at p
//          link.send_forces(n, t, vertex_forces);              // 3V, eq. 13 shape-function shares
//     t += link.dt();                                          // read dt() AFTER the receive: a timestep
//                                                              // change takes effect at the step it arrives in
//     if (my stable step shrank) link.send_timestep_update(n, t, new_stable_dt);
//   }
//   link.send_done(link.n_steps(), t);
//
// Checkpoints (coupler/README.md, "Checkpoints and resume"): at the top of
// step n, before any of its work, a solver asks checkpoint_due(n); when the
// coupler asked for one, it writes its state of the start of step n into the
// request's directory (files of its own, each written atomically) and calls
// report_checkpoint(). A resumed run's START says so (start.resumed()): the
// solver loads start.resume_file and its loop begins at start.resume_step
// with t = start.resume_time.
//
// Security: with LinkOptions::curve the link is a CurveZMQ client
// (link_security.hpp); a coupler that refuses its key, or that does not
// speak CURVE when this link does (or the reverse), makes hello() throw
// CouplingError at once, naming the case keys to check.
//
// Failure: receive_* and hello() throw PeerStopped when the coupler stops the
// run (the partner failed, the user pressed Ctrl-C, ...) and CouplingError
// when the coupler refuses this solver, reports an error, sends garbage or
// stays silent longer than the timeout (so a solver never hangs on a dead
// coupler). A solver that fails itself calls send_error(text) and exits
// non-zero. Pings from the coupler are answered inside every receive.
//
// Buffers: send_* taking shared arrays send them without copying; the solver
// must not write to an array after sending it. buffer(size) hands out a
// reusable array that is free again once ZeroMQ has sent it, so a solver can
// gather into it, send it, and allocate nothing in steady state. The
// std::vector overloads copy once.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "fdcosim/protocol/buffer_pool.hpp"
#include "fdcosim/protocol/link_security.hpp"
#include "fdcosim/protocol/messages.hpp"

namespace fdcosim::protocol {

/// The coupler ended the run (not this solver's fault); reason() says why.
class PeerStopped : public std::runtime_error {
 public:
  explicit PeerStopped(const std::string& reason)
      : std::runtime_error("the coupler stopped the run: " + reason), reason_(reason) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

/// The coupling failed: refusal, error report, garbage, silence or mismatch.
class CouplingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LinkOptions {
  /// Seconds of silence from the coupler before giving up, until START
  /// arrives; after that the coupler's own [coupling] timeout is used.
  double handshake_timeout = 30.0;
  /// CurveZMQ keys ([coupling.security] curve = true: load_client_keys);
  /// none: a plain link, which a coupler that requires CURVE refuses.
  std::optional<ClientKeys> curve;
};

/// The link options a case asks of `role`'s solver: its CURVE keys when
/// [coupling.security] curve = true.
LinkOptions link_options_of_case(const casefile::CaseFile& file, Role role);

struct ForcesData {
  InMessage message;         ///< owns the bytes the view points into
  ArrayView<double> forces;  ///< 3 x n_vertices, N
  bool dt_changed = false;   ///< a timestep change arrived with this step
};

struct PositionsData {
  InMessage message;
  ArrayView<double> positions;   ///< 3 x n_vertices, m
  ArrayView<double> velocities;  ///< 3 x n_vertices, m/s
  bool dt_changed = false;
};

class ParticipantLink {
 public:
  using SharedArray = std::shared_ptr<const std::vector<double>>;

  /// Connects a DEALER to the coupler's endpoint (ipc://..., tcp://host:port,
  /// inproc://... with `context` shared with the coupler). Nothing is sent yet.
  ParticipantLink(Role role, const std::string& endpoint, std::string solver_name, std::string solver_version,
                  LinkOptions options = {}, zmq::context_t* context = nullptr);
  ~ParticipantLink();
  ParticipantLink(const ParticipantLink&) = delete;
  ParticipantLink& operator=(const ParticipantLink&) = delete;

  /// Sends HELLO (the FE passes its interface mesh, the DEM nullptr) and
  /// waits for START. Throws CouplingError if refused (e.g. another protocol
  /// version: the message names both) or if the coupler stays silent.
  StartInfo hello(double stable_dt, const InterfaceMesh* interface_mesh);

  // FE side of a coupling step.
  void send_positions(std::uint64_t step, double time, SharedArray positions, SharedArray velocities,
                      const std::vector<double>& monitor = {});
  void send_positions(std::uint64_t step, double time, const std::vector<double>& positions,
                      const std::vector<double>& velocities, const std::vector<double>& monitor = {});
  ForcesData receive_forces(std::uint64_t step, double time);

  // DEM side of a coupling step.
  PositionsData receive_positions(std::uint64_t step, double time);
  void send_forces(std::uint64_t step, double time, SharedArray forces);
  void send_forces(std::uint64_t step, double time, const std::vector<double>& forces);

  /// This solver's stable step changed; the coupler answers with a new
  /// coupling dt for both solvers, which arrives in a later receive.
  void send_timestep_update(std::uint64_t step, double time, double new_stable_dt);
  /// The last step is done; call once after the loop.
  void send_done(std::uint64_t step, double time);
  /// The checkpoint the coupler asked for at the start of `step`, if any (it
  /// arrives with the data of step - 1, checkpoint_lead). Ask once per step,
  /// in order; a request is handed out once.
  std::optional<CheckpointRequest> checkpoint_due(std::uint64_t step);
  /// This solver's part of the checkpoint of `step` is written: `files`,
  /// complete files inside the request's directory. Sends their names, sizes
  /// and CRC-32s to the coupler, which completes the checkpoint when every
  /// part is in.
  void report_checkpoint(std::uint64_t step, double time, const std::vector<std::filesystem::path>& files);
  /// This solver failed; the coupler stops the run. Never throws.
  void send_error(const std::string& text) noexcept;

  /// A reusable send buffer of `size` elements (see "Buffers" above).
  std::shared_ptr<std::vector<double>> buffer(std::size_t size) { return pool_.acquire(size); }

  double dt() const { return start_.dt; }
  /// The coupling dt of `step`: dt(), or a timestep change that has arrived
  /// and takes effect at or before `step`. A change is applied (dt(),
  /// n_steps()) by the receive of its first step, but the coupler sends it to
  /// the DEM one step early, so that the DEM can prepare that step's grain
  /// forces before its positions arrive (coupler/README.md).
  double dt_at(std::uint64_t step) const {
    return held_change_ && step >= held_change_->effective_step ? held_change_->dt : start_.dt;
  }
  std::uint64_t n_steps() const { return start_.n_steps; }
  std::uint32_t subcycles() const { return start_.subcycles; }
  const StartInfo& start_info() const { return start_; }
  Role role() const { return role_; }

 private:
  InMessage receive_expected(MessageType expected, std::uint64_t step, double time, bool* dt_changed);
  /// A failed handshake reported by the socket's monitor while waiting for
  /// START: the coupler refused this solver's key, or one side lacks CURVE.
  void check_handshake_events();
  [[noreturn]] void refused(const std::string& text);
  void send(const OutMessage& message);
  void check_size(const char* what, std::size_t n_values) const;
  SharedArray copy_to_buffer(const std::vector<double>& values);

  Role role_;
  std::string solver_name_;
  std::string solver_version_;
  LinkOptions options_;
  std::unique_ptr<zmq::context_t> own_context_;
  zmq::socket_t socket_;
  zmq::socket_t monitor_;  ///< handshake events of socket_, read until START
  std::string endpoint_;
  unsigned handshakes_closed_ = 0;  ///< CURVE handshakes the coupler closed before START
  bool refused_ = false;            ///< the coupler refused this link at the handshake
  StartInfo start_;
  std::optional<DtChange> held_change_;  // arrived, effective from a later step
  std::vector<CheckpointRequest> checkpoint_requests_;  // arrived, in step order
  double silence_timeout_;
  BufferPool<double> pool_;
  std::uint64_t last_step_ = 0;
  double last_time_ = 0.0;
};

}  // namespace fdcosim::protocol
