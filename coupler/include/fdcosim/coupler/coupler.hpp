// The coupler: binds one ROUTER endpoint, waits for the participants the
// case names, picks the coupling step, relays interface data between the FE
// and the DEM step by step (through the eq. 12 interface elements), checks
// every data message for step and time, watches for dead or hung peers, and
// records the trace.
//
// One coupling step n (t_n -> t_n + dt), all messages labelled (n, t_n):
//   serial:   FE positions(n) -> DEM positions(n) -> DEM forces(n) -> FE forces(n)
//   parallel: FE positions(n) -> DEM positions(n); FE forces(n) are the DEM forces of
//             step n-1 (zero for n = 0), sent as soon as the DEM returns them, so both
//             solvers compute step n at the same time (but each waits for the
//             other's end of step n-1 plus one relay).
//   pipelined: DEM positions(n) are the FE positions of step n-1 (the hello's
//             coordinates at rest for n = 0), FE forces(n) the DEM forces of step n-2
//             (zero for n < 2): what each solver needs was sent a whole step
//             earlier, so neither waits for the exchange.
// A solver's timestep update (its stable step shrank) lowers dt for both:
// the coupler sends each solver a timestep_update (new dt, the step m from
// which it applies, the new n_steps, the solver's subcycles) right before
// that solver's data message of step m, where m is the first step for which
// no data has been sent to anyone yet.
//
// Checkpoints (checkpoint_store.hpp, coupler_checkpoint.hpp): the coupler
// decides which steps m get one (by [checkpoint] every_steps or
// every_seconds), sends each solver a checkpoint request with its data of
// step m - 1, and completes the checkpoint when both solvers have reported
// their parts: it writes its own part (the time line and the messages that
// cross the cut) and the manifest. A resumed run starts from one: each
// solver gets its part in START, and the coupler sends again what crossed
// the cut.
//
// Security ([coupling.security] curve = true, curve_guard.hpp): the ROUTER
// is a CURVE server; only clients whose public key is authorized finish the
// handshake, so a stranger's frames never reach the run; every refused
// connection is logged and counted in the startup timeout's message.
//
// Failure: a participant that sends garbage or an out-of-order / mismatched
// message, reports an error, loses its connection (process gone: found by a
// ping every heartbeat) or stays silent longer than [coupling] timeout makes
// the coupler send stop to everyone and throw CouplerFailure, whose message
// names the participant, the step and the time.
#pragma once

#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "fdcosim/coupler/settings.hpp"

namespace fdcosim::coupler { class CurveGuard; }

namespace fdcosim::coupler {

class CouplerFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CouplerConfig {
  CouplingSettings coupling;
  std::vector<protocol::Role> participants{protocol::Role::fe, protocol::Role::dem};
  std::string output_dir;              ///< told to the solvers in START
  std::filesystem::path trace_path;    ///< where the trace goes when coupling.trace is on
  std::ostream* log = nullptr;         ///< human-readable log lines (default std::cerr)
  std::ostream* progress = nullptr;    ///< "@progress ..." lines for the launcher (none if null)
  double progress_interval = 0.5;      ///< s between progress lines
  const std::atomic<bool>* interrupted = nullptr;  ///< set by a signal handler: stop everyone
  /// Checkpoints ([checkpoint]; off by default): written under
  /// checkpoint_root, each with a copy of case_file (the case as run).
  CheckpointSettings checkpoint;
  std::filesystem::path checkpoint_root;
  std::filesystem::path case_file;
  /// A complete checkpoint folder to continue from (fdcosim run --resume;
  /// checked by the launcher: find_resume_point); empty: a fresh run.
  std::filesystem::path resume_from;
};

struct CouplerSummary {
  std::uint64_t n_steps = 0;
  double dt = 0.0;               ///< final coupling step
  double end_time = 0.0;
  std::uint32_t fe_subcycles = 1;
  double wall_seconds = 0.0;     ///< from START to the last done
  std::size_t ignored_messages = 0;  ///< malformed messages from unknown peers
};

class Coupler {
 public:
  Coupler(zmq::context_t& context, CouplerConfig config);
  ~Coupler();
  Coupler(const Coupler&) = delete;
  Coupler& operator=(const Coupler&) = delete;

  /// Binds the ROUTER; returns the endpoint actually bound (a tcp port "*"
  /// is resolved), which is what solvers connect to. An ipc socket file is
  /// removed again when the coupler is destroyed (libzmq 4.3 leaves it).
  std::string bind(const std::string& endpoint);

  /// The whole run, handshake to the last done. Throws CouplerFailure.
  CouplerSummary run();

 private:
  struct Run;
  zmq::context_t& context_;
  CouplerConfig config_;
  zmq::socket_t socket_;
  std::unique_ptr<CurveGuard> guard_;  ///< [coupling.security] curve = true: the ZAP handler
  std::string ipc_file_;  ///< the socket file bound, "" for tcp and inproc
};

}  // namespace fdcosim::coupler
