// Scripted stand-ins for the FE and DEM solvers (tests only). Their
// "physics" is a tiny deterministic recurrence, so a test can compute
// offline, with the same arithmetic, what a correctly ordered coupled run
// must produce and compare bit for bit:
//   DEM:  vertex force f = -k (p - p0) - c v + g          (p0: START's vertex coordinates)
//   FE:   u <- u + a F + pull,  positions X + u, velocities u / tau
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "fdcosim/coupler/interface_map.hpp"
#include "fdcosim/coupler/settings.hpp"
#include "fdcosim/protocol/link_security.hpp"
#include "fdcosim/protocol/messages.hpp"

namespace fdcosim::testing {

/// A cylinder of `around` x `along` quads (the paper's pipe surface is
/// 16 x 77 quads over 16 x 78 = 1248 nodes), quads counter-clockwise seen
/// from outside, axis along x.
protocol::InterfaceMesh cylinder_mesh(int around, int along, double radius = 0.05715, double length = 1.0);

enum class Fault { none, hang, die, wrong_step, wrong_time, shrink_dt };

struct PeerScript {
  protocol::Role role = protocol::Role::fe;
  std::string endpoint;
  zmq::context_t* context = nullptr;  ///< shared with the coupler for inproc
  double stable_dt = 1e-5;
  Fault fault = Fault::none;
  std::uint64_t fault_step = 0;
  double step_seconds = 0.0;  ///< busy time per step (spin), to imitate a solver's cost
  int around = 4, along = 3;  ///< FE interface mesh size
  std::optional<protocol::ClientKeys> curve;  ///< CurveZMQ keys of this peer's link (none: plain)
  double fe_gain = 1e-4;      ///< a in the FE recurrence (a k = 0.2: stable in both schemes) (tests change it to make a replay differ)
};

struct PeerResult {
  std::vector<double> final_state;  ///< FE: u; DEM: last forces
  std::uint64_t steps = 0;
  std::vector<double> dts;          ///< dt used at each step
  bool stopped = false;             ///< got PeerStopped
  std::string error;                ///< CouplingError or PeerStopped text
};

PeerResult run_scripted_fe(const PeerScript& script);
PeerResult run_scripted_dem(const PeerScript& script);
PeerResult run_scripted(const PeerScript& script);

/// The same recurrences without any messaging: the result a correct coupler
/// must reproduce exactly (final FE u).
std::vector<double> reference_fe_state(const protocol::InterfaceMesh& mesh, coupler::Scheme scheme,
                                       std::uint64_t n_steps, double fe_gain = 1e-4);

/// Busy-waits (a solver computing), so timings do not depend on the scheduler's sleep.
void spin_for(double seconds);

}  // namespace fdcosim::testing
