// Runs the real Coupler (in a thread of the test) between two scripted
// peers over one of the three transports.
#pragma once

#include <atomic>
#include <future>
#include <ostream>
#include <streambuf>
#include <memory>
#include <sstream>
#include <string>

#include "scripted_peers.hpp"
#include "fdcosim/coupler/coupler.hpp"

namespace fdcosim::testing {

enum class Transport { inproc, ipc, tcp };
std::string to_string(Transport transport);

/// A fresh endpoint to bind: inproc://..., ipc in the temp folder, or tcp://127.0.0.1:*.
std::string endpoint_for(Transport transport);

struct CoupledRun {
  coupler::CouplerSummary summary;
  std::string failure;  ///< CouplerFailure text, empty on success
  PeerResult fe, dem;
  double seconds = 0.0; ///< until the coupler returned
};

/// A default [coupling] for tests: 20 steps, 2 s timeout.
coupler::CouplingSettings test_coupling(coupler::Scheme scheme = coupler::Scheme::serial);

/// A stream that only notes that something was written to it (thread-safe).
class WrittenFlag : public std::streambuf {
 public:
  bool written() const { return written_; }

 protected:
  int overflow(int c) override {
    written_ = true;
    return c;
  }
  std::streamsize xsputn(const char*, std::streamsize n) override {
    written_ = true;
    return n;
  }

 private:
  std::atomic<bool> written_{false};
};

/// A Coupler bound and running in a thread of the test; `failure` yields
/// the CouplerFailure text ("" after a complete run).
class LiveCoupler {
 public:
  LiveCoupler(Transport transport, const coupler::CouplingSettings& coupling);
  ~LiveCoupler();
  /// True once the coupler has sent START (its first progress line), false
  /// if that takes longer than `seconds`.
  bool wait_until_started(double seconds) const;
  zmq::context_t& context() { return context_; }
  const std::string& endpoint() const { return endpoint_; }
  std::future<std::string>& failure() { return failure_; }
  const coupler::CouplerSummary& summary() const { return summary_; }
  /// The coupler's log; read it only once failure() is ready (the run is over).
  std::string log() const { return log_.str(); }

 private:
  zmq::context_t context_{1};
  std::ostringstream log_;
  WrittenFlag progress_flag_;
  std::ostream progress_{&progress_flag_};
  std::unique_ptr<coupler::Coupler> coupler_;
  std::string endpoint_;
  coupler::CouplerSummary summary_;
  std::future<std::string> failure_;
};

/// Checkpoints of a test run: when, where, and a checkpoint folder to resume from.
struct CheckpointPlan {
  coupler::CheckpointSettings settings;
  std::filesystem::path root;       ///< the checkpoints' folder
  std::filesystem::path case_file;  ///< copied into each checkpoint
  std::filesystem::path resume_from;
};

CoupledRun run_coupled(Transport transport, const coupler::CouplingSettings& coupling, PeerScript fe, PeerScript dem,
                       const std::string& trace_path = "", const CheckpointPlan& checkpoints = {});

}  // namespace fdcosim::testing
