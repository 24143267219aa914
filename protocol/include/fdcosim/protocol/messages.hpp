// Typed builders and parsers, one per message type: the schema of every
// payload lives here and nowhere else.
//
//  type             sender       step/time            payload frames
//  hello            fe | dem     0 / 0                text solver name, text solver version, float64[1] stable dt;
//                                                     FE only: int64[N] node ids, float64[3N] node coordinates,
//                                                     int64[4Q] outer-surface quads (0-based indices into the nodes)
//  start            coupler      0 / 0                float64[3] {dt, end time, timeout}, int64[3] {n_steps,
//                                                     subcycles, n interface vertices}, text output dir,
//                                                     int64[3T] triangles, float64[3V] vertex coordinates,
//                                                     float64[V or 0] vertex masses (these three: DEM only,
//                                                     else empty), int64[1] resume step, float64[1] resume
//                                                     time, text resume file (a resumed run: the step it
//                                                     continues from and this solver's part of the checkpoint;
//                                                     0, 0, "" for a fresh run)
//  positions        fe | coupler n / t_n              float64[3K] positions, float64[3K] velocities,
//                                                     optional float64[<=8] monitor (FE: pull displacement, pull force)
//  forces           dem | coupler n / t_n             float64[3K] forces
//  timestep_update  fe | dem     any                  float64[1] new stable dt
//                   coupler      effective step m     float64[1] new coupling dt, int64[3] {m, n_steps, subcycles}
//  checkpoint       coupler      m / t_m              text directory: write the state at the start of step m
//                                                     there (sent with the data of step m - 1, checkpoint_lead)
//  checkpoint_written fe | dem   m / t_m              text file names (inside that directory, one per line),
//                                                     int64[2F] {bytes, crc32} of each file
//  error, stop      any          where it happened    text
//  ping, pong, done any          -                    none
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/protocol/message.hpp"

namespace fdcosim::protocol {

/// Largest monitor frame a positions message may carry.
inline constexpr std::size_t max_monitor_values = 8;

/// The FE side of the interface, sent once in hello.
struct InterfaceMesh {
  std::vector<std::int64_t> node_ids;  ///< N: the FE solver's own node numbers (for messages and output)
  std::vector<double> coordinates;     ///< 3N: x, y, z of each node, m
  std::vector<std::int64_t> quads;     ///< 4Q: node indices 0..N-1, counter-clockwise seen from the soil side
  /// N or none: each node's lumped mass, kg (the coupler bounds the step at
  /// which the interface springs stay stable against it; optional frame).
  std::vector<double> node_masses;

  std::size_t n_nodes() const { return node_ids.size(); }
  std::size_t n_quads() const { return quads.size() / 4; }
  /// Throws DecodeError (bad_schema) unless sizes fit, coordinates are finite
  /// and every quad names four distinct nodes in range.
  void validate() const;
};

struct Hello {
  Role role = Role::fe;
  std::string solver_name;
  std::string solver_version;
  double stable_dt = 0.0;                  ///< s, > 0
  std::optional<InterfaceMesh> interface;  ///< FE only
};

struct StartInfo {
  double dt = 0.0;             ///< coupling step, s
  double end_time = 0.0;       ///< simulated time at the end of the run, s
  double timeout = 0.0;        ///< s: the coupler is considered gone after this much silence
  std::uint64_t n_steps = 0;   ///< coupling steps in the run
  std::uint32_t subcycles = 1; ///< solver substeps per coupling step (each dt / subcycles)
  std::uint64_t n_vertices = 0;          ///< interface vertices this participant exchanges
  std::string output_dir;                ///< where the participant writes its results
  std::vector<std::int64_t> triangles;   ///< DEM: 3T vertex indices of the interface triangles
  std::vector<double> vertex_coordinates;///< DEM: 3V initial vertex coordinates, m
  /// DEM: V or none: each vertex's effective mass, kg, such that the
  /// interface springs S_v (sum over its contacts of N_v k) keep the coupling
  /// stable for dt < 2 / sqrt(max_v S_v / m_v) (InterfaceMap::vertex_masses).
  std::vector<double> vertex_masses;
  /// A resumed run (fdcosim run --resume): the step it continues from (its
  /// time exactly as the checkpoint stored it) and the file of this solver's
  /// part of the checkpoint. dt and n_steps are then those of that step on.
  std::uint64_t resume_step = 0;
  double resume_time = 0.0;
  std::string resume_file;  ///< empty: a fresh run from step 0
  bool resumed() const { return !resume_file.empty(); }
};

/// The coupler asks for the state at the start of `step` (before any of its
/// work), written into `directory`.
struct CheckpointRequest {
  std::uint64_t step = 0;
  std::string directory;
};

/// One file of a solver's part of a checkpoint: a name inside the request's
/// directory, its size and its CRC-32, which the checkpoint's manifest
/// records and a resume checks.
struct CheckpointFile {
  std::string name;
  std::uint64_t bytes = 0;
  std::uint32_t crc32 = 0;
};
/// A solver's part of a checkpoint: its files (its state, and copies of its
/// outputs as they were at that step when it keeps them so).
struct CheckpointPart {
  std::vector<CheckpointFile> files;
};

/// Steps ahead that a checkpoint request reaches each solver: the one of
/// step m comes with the data of step m - 1, so that the DEM knows before it
/// prepares step m's grain forces and the FE before it sends positions(m).
inline constexpr std::uint64_t checkpoint_lead = 1;

/// The coupler's answer to a timestep update: from step `effective_step` on,
/// everyone advances by `dt`.
struct DtChange {
  double dt = 0.0;
  std::uint64_t effective_step = 0;
  std::uint64_t n_steps = 0;
  std::uint32_t subcycles = 1;
};

/// Steps ahead of its effective step that a timestep change must reach a
/// solver: the DEM prepares step m's grain forces as soon as it has sent the
/// forces of m - 1, so it is told with the positions of m - 1; the FE with
/// its forces of m. The coupler and the replay both send by this.
constexpr std::uint64_t dt_change_lead(Role role) { return role == Role::dem ? 1 : 0; }

struct PositionsView {
  ArrayView<double> positions;   ///< 3K, m
  ArrayView<double> velocities;  ///< 3K, m/s
  ArrayView<double> monitor;     ///< optional, <= max_monitor_values
};

// ---- builders -------------------------------------------------------------
OutMessage make_hello(const Hello& hello);
OutMessage make_start(const StartInfo& start);
OutMessage make_positions(Role sender, std::uint64_t step, double time, OutFrame positions, OutFrame velocities,
                          std::optional<OutFrame> monitor = std::nullopt);
OutMessage make_forces(Role sender, std::uint64_t step, double time, OutFrame forces);
OutMessage make_stable_dt_update(Role sender, std::uint64_t step, double time, double stable_dt);
OutMessage make_dt_change(const DtChange& change, double time);
OutMessage make_checkpoint_request(const CheckpointRequest& request, double time);
OutMessage make_checkpoint_written(Role sender, std::uint64_t step, double time, const CheckpointPart& part);
/// error or stop, with its text.
OutMessage make_text_message(MessageType type, Role sender, std::uint64_t step, double time, std::string text);
/// ping, pong or done.
OutMessage make_signal(MessageType type, Role sender, std::uint64_t step, double time);

// ---- parsers (throw DecodeError when the frames do not fit the schema) -----
Hello parse_hello(const InMessage& message);
StartInfo parse_start(const InMessage& message);
PositionsView parse_positions(const InMessage& message);
ArrayView<double> parse_forces(const InMessage& message);
double parse_stable_dt_update(const InMessage& message);
DtChange parse_dt_change(const InMessage& message);
CheckpointRequest parse_checkpoint_request(const InMessage& message);
CheckpointPart parse_checkpoint_written(const InMessage& message);
std::string parse_text(const InMessage& message);

/// Runs the parser of the message's type, so a message that passes is
/// well-formed for its type. Used on everything the coupler receives.
void validate_schema(const InMessage& message);

}  // namespace fdcosim::protocol
