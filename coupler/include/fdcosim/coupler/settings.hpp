// The case sections the coupler and the launcher own: [case], [coupling],
// [checkpoint], [output]. Each key is declared once here with its default, range and doc.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/protocol/link_security.hpp"
#include "fdcosim/protocol/wire_types.hpp"

namespace fdcosim::coupler {

enum class Scheme {
  serial,     ///< Gauss-Seidel: FE positions -> DEM step -> DEM forces -> FE step
  parallel,   ///< Jacobi: both step at once, the FE with the DEM forces of the step before
  pipelined,  ///< Jacobi one step further apart, so the exchange hides behind the computation
};

/// Steps by which the DEM forces an FE step uses lag behind it (0, 1, 2),
/// and the DEM positions lag behind the DEM step (0, 0, 1).
unsigned force_lag(Scheme scheme);
unsigned position_lag(Scheme scheme);

/// [case] and [output].
struct CaseSettings {
  std::string name;
  std::vector<protocol::Role> participants;  ///< subset of {fe, dem}, in case order
  std::filesystem::path output_dir;          ///< [output] dir, default results/<name>

  bool has(protocol::Role role) const;
};

/// [coupling].
struct CouplingSettings {
  std::string endpoint;              ///< empty: ipc://<output dir>/coupler.ipc
  Scheme scheme = Scheme::serial;
  double safety = 0.8;               ///< coupling dt = safety x the smaller stable step
  bool fe_subcycling = false;        ///< dt = safety x DEM step; the FE subcycles inside it
  std::optional<std::uint64_t> n_steps;  ///< either a fixed step count ...
  std::optional<double> end_time;        ///< ... or the simulated end time, s
  double timeout = 5.0;              ///< s of silence after which a participant counts as hung
  double startup_timeout = 300.0;    ///< s to wait for every participant's hello (a solver may load a large state first)
  bool trace = false;                ///< record every exchanged array to <output>/trace.h5
  /// Lagged schemes: the FE gets the DEM forces extrapolated linearly over
  /// the lag, and (pipelined) the DEM the FE positions advanced by dt v.
  bool lag_compensation = false;
  /// Run a lagged scheme (parallel, pipelined) in a coupled case although its
  /// measured error passes the tolerance (coupler/README.md); refused otherwise.
  bool accept_lag_error = false;
  /// [coupling.security]: CurveZMQ keys (off by default), read with its
  /// paths resolved by protocol::read_security_settings(case file).
  protocol::SecuritySettings security;
};

/// [checkpoint]: when a coupled run writes a checkpoint of every process
/// (coupler/README.md, "Checkpoints and resume"). Off when neither interval
/// is given.
struct CheckpointSettings {
  std::uint64_t every_steps = 0;  ///< at every step that is a multiple of this (0: not by steps)
  double every_seconds = 0.0;     ///< at the first step begun this many wall seconds after the last (0: not by time)
  unsigned keep = 2;              ///< complete checkpoints kept (the older ones are removed)
  bool enabled() const { return every_steps > 0 || every_seconds > 0.0; }
};

/// Reads and finishes [checkpoint] (optional).
CheckpointSettings read_checkpoint_settings(const casefile::Section& root);

/// The tolerance a coupling scheme's answer must keep against serial's on the
/// pull-out (peak force and strain at the peak), and the errors measured for
/// the lagged schemes, which the refusal quotes (docs/speed-vs-error.md).
constexpr double scheme_tolerance = 0.02;
std::string lagged_scheme_refusal(Scheme scheme);

/// Reads [case] and [output] (finishing both: unknown keys are errors).
/// A relative output dir is relative to the current directory.
CaseSettings read_case_settings(const casefile::Section& root);

/// Reads and finishes [coupling] but for [coupling.security] (see above). All keys are optional except the run
/// length, which a coupled case (`coupled`: both fe and dem) must give as
/// n_steps or end_time; a solo case may leave [coupling] out.
CouplingSettings read_coupling_settings(const casefile::Section& root, bool coupled);

/// Top-level tables owned by other readers; anything else at the top level
/// is reported as an unknown key by validate_top_level.
void validate_top_level(const casefile::Section& root);

std::string to_string(Scheme scheme);

}  // namespace fdcosim::coupler
