#include "fdcosim/coupler/coupler.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <zmq_addon.hpp>

#include "fdcosim/common/durable_file.hpp"
#include "fdcosim/coupler/checkpoint_store.hpp"
#include "fdcosim/coupler/coupler_checkpoint.hpp"
#include "fdcosim/coupler/curve_guard.hpp"
#include "fdcosim/coupler/endpoints.hpp"
#include "fdcosim/coupler/interface_map.hpp"
#include "fdcosim/coupler/timeline.hpp"
#include "fdcosim/coupler/trace.hpp"
#include "fdcosim/protocol/buffer_pool.hpp"
#include "fdcosim/protocol/decode_error.hpp"
#include "fdcosim/protocol/progress_line.hpp"
#include "fdcosim/protocol/time_check.hpp"

namespace fdcosim::coupler {

using protocol::DecodeError;
using protocol::InMessage;
using protocol::MessageType;
using protocol::OutFrame;
using protocol::Role;
using Clock = std::chrono::steady_clock;

namespace {

const char* const lost_connection = "lost its connection (its process ended or its host is unreachable)";

/// The FE's monitor frame (messages.hpp: the leading-end displacement in m,
/// then the pull force in N) as the progress line names it: each name ends
/// in the unit of its value (progress_line.hpp), `scale` takes the SI value to it.
struct MonitorChannel {
  const char* name;
  double scale;
};
constexpr MonitorChannel fe_monitor_channels[] = {{"pull_mm", 1e3}, {"pull_force_n", 1.0}};

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string format_time(double t) {
  std::ostringstream out;
  out.precision(9);
  out << t;
  return out.str();
}

struct Peer {
  explicit Peer(Role r = Role::coupler) : role(r) {}
  Role role;
  bool joined = false;
  bool done = false;
  bool dt_change_pending = false;
  std::string routing_id;
  protocol::Hello hello;
  Clock::time_point last_heard;
};

/// A checkpoint asked for and not yet complete.
struct PendingCheckpoint {
  std::filesystem::path folder;  // the .partial folder
  std::map<Role, std::vector<protocol::CheckpointFile>> parts;
  std::map<Role, double> times;  // the time each solver holds at that step (its sum of dt)
  Clock::time_point asked;
};

/// A timestep change and the step of the solver message that caused it
/// (a checkpoint of step m keeps the changes caused before m).
struct DtChangeRecord {
  TraceDtChange change;
  std::uint64_t cause_step;
};
struct StableDtRecord {
  Role role;
  double stable_dt;
  std::uint64_t cause_step;
};

/// Steps of exchanged arrays kept for a pending checkpoint's crossing
/// messages: the lags are at most 2, and the coupler part is written at most
/// a few steps after its cut.
constexpr std::uint64_t kRecentSteps = 8;

template <class Map>
void keep_recent(Map& map, std::uint64_t newest) {
  while (!map.empty() && map.begin()->first + kRecentSteps < newest) map.erase(map.begin());
}

}  // namespace

/// Everything one run changes; lives only inside Coupler::run().
struct Coupler::Run {
  Coupler& coupler;
  const CouplerConfig& config;
  std::ostream& log;
  std::map<Role, Peer> peers;
  std::optional<InterfaceMap> map;
  std::optional<TimeLine> timeline;
  std::unique_ptr<TraceWriter> trace;
  protocol::BufferPool<double> pool;
  bool started = false;
  std::uint64_t n_steps = 0;
  double end_time = 0.0;
  std::uint32_t fe_subcycles = 1;
  protocol::DtChange pending_change;
  // Progress of the four streams of a coupling step.
  std::uint64_t fe_positions_received = 0;
  std::uint64_t dem_positions_sent = 0;
  std::uint64_t dem_forces_received = 0;
  std::uint64_t fe_forces_sent = 0;
  std::vector<double> fe_monitor;  // the FE's last monitor frame, for the progress line
  std::size_t ignored_messages = 0;
  std::vector<double> previous_dem_forces;  // f_{n-1}, for lag_compensation
  std::vector<double> extrapolated_forces;  // f_n + L (f_n - f_{n-1}), for lag_compensation
  std::vector<double> node_prediction;      // x_n + dt v_n, for lag_compensation (pipelined)
  std::vector<std::string> refusals;
  // Checkpoints: the store, the decisions by step, those in progress, and
  // what the coupler's part of each needs (coupler_checkpoint.hpp).
  std::optional<CheckpointStore> store;
  std::map<std::uint64_t, bool> checkpoint_decisions;
  std::map<std::uint64_t, PendingCheckpoint> pending_checkpoints;
  Clock::time_point last_checkpoint_decision = Clock::now();
  std::uint64_t resume_step = 0;
  std::size_t checkpoints_written = 0;
  double initial_dt = 0.0;
  std::uint64_t initial_n_steps = 0;
  std::uint32_t initial_subcycles = 1;
  std::vector<DtChangeRecord> dt_history;
  std::vector<StableDtRecord> stable_history;
  std::map<std::uint64_t, std::vector<double>> recent_fe_forces;  // node forces sent, by FE step
  std::map<std::uint64_t, std::array<std::vector<double>, 2>> recent_dem_positions;  // vertex x, v sent
  std::map<std::uint64_t, std::vector<double>> recent_dem_forces;  // vertex forces received, by DEM step
  Clock::time_point begin = Clock::now();
  Clock::time_point start_time;
  Clock::time_point last_ping;
  Clock::time_point last_progress;
  Clock::time_point last_flush = Clock::now();

  Run(Coupler& c)
      : coupler(c), config(c.config_), log(c.config_.log ? *c.config_.log : std::cerr) {
    for (Role role : config.participants) peers.emplace(role, Peer(role));
    if (config.checkpoint.enabled() || !config.resume_from.empty())
      store.emplace(config.checkpoint_root, config.checkpoint.keep);
  }

  double heartbeat() const { return std::min(0.25, config.coupling.timeout / 4.0); }
  unsigned force_lag() const { return coupler::force_lag(config.coupling.scheme); }
  unsigned position_lag() const { return coupler::position_lag(config.coupling.scheme); }

  // ---- failure -------------------------------------------------------------

  /// Where a participant is in the run, for messages: "step 12 (t = 0.00012 s)".
  std::string position_of(Role role) const {
    if (!started) return "during the handshake";
    const std::uint64_t step = role == Role::fe ? fe_positions_received : dem_forces_received;
    return "at step " + std::to_string(step) + " (t = " + format_time(timeline->time_of(step)) + " s)";
  }

  [[noreturn]] void fail(const std::string& message) {
    for (auto& [role, peer] : peers)
      if (peer.joined) try_send(peer, protocol::make_text_message(MessageType::stop, Role::coupler, 0, 0.0, message));
    throw CouplerFailure(message);
  }

  [[noreturn]] void fail_peer(Role role, const std::string& what) {
    fail("participant " + protocol::to_string(role) + " " + what + " " + position_of(role));
  }

  // ---- sending -------------------------------------------------------------

  /// Best effort (stop, ping): never blocks; false if the peer is gone.
  bool try_send(Peer& peer, const protocol::OutMessage& message) {
    try {
      protocol::send_message(coupler.socket_, message, &peer.routing_id);
      return true;
    } catch (const zmq::error_t&) {
      return false;
    }
  }

  void send(Peer& peer, const protocol::OutMessage& message) {
    try {
      protocol::send_message(coupler.socket_, message, &peer.routing_id);
    } catch (const zmq::error_t& error) {
      if (error.num() == EHOSTUNREACH) fail_peer(peer.role, lost_connection);
      fail_peer(peer.role, std::string("cannot be reached (") + error.what() + ")");
    }
  }

  /// A data message of `step`, preceded by the pending timestep change if it
  /// applies from this step on; for the DEM, from the next step on, since it
  /// prepares step n + 1's grain forces before positions(n + 1) arrive.
  void send_data(Peer& peer, std::uint64_t step, const protocol::OutMessage& message) {
    const std::uint64_t cut = step + protocol::checkpoint_lead;
    if (checkpoint_wanted(cut))
      send(peer, protocol::make_checkpoint_request({cut, pending_checkpoints.at(cut).folder.string()},
                                                   timeline->time_of(cut)));
    if (peer.dt_change_pending && step + protocol::dt_change_lead(peer.role) >= pending_change.effective_step) {
      protocol::DtChange change = pending_change;
      change.subcycles = peer.role == Role::fe ? fe_subcycles : 1;
      send(peer, protocol::make_dt_change(change, timeline->time_of(change.effective_step)));
      peer.dt_change_pending = false;
    }
    send(peer, message);
  }

  void reply_error(const std::string& routing_id, const std::string& text) {
    Peer stranger;
    stranger.routing_id = routing_id;
    try_send(stranger, protocol::make_text_message(MessageType::error, Role::coupler, 0, 0.0, text));
  }

  // ---- checkpoints ---------------------------------------------------------

  /// Whether step `m` gets a checkpoint; decided once, when the first
  /// solver's data of step m - 1 leaves, and then the same for the other.
  bool checkpoint_wanted(std::uint64_t m) {
    if (!config.checkpoint.enabled() || m <= resume_step || m >= n_steps) return false;
    if (const auto it = checkpoint_decisions.find(m); it != checkpoint_decisions.end()) return it->second;
    const bool wanted = (config.checkpoint.every_steps > 0 && m % config.checkpoint.every_steps == 0) ||
                        (config.checkpoint.every_seconds > 0.0 &&
                         seconds_since(last_checkpoint_decision) >= config.checkpoint.every_seconds);
    if (wanted) {
      last_checkpoint_decision = Clock::now();
      try {
        pending_checkpoints[m] = {store->begin(m), {}, {}, Clock::now()};
      } catch (const std::exception& error) {
        fail(std::string("checkpoint of step ") + std::to_string(m) + ": " + error.what());
      }
    }
    checkpoint_decisions[m] = wanted;
    keep_recent(checkpoint_decisions, m);
    return wanted;
  }

  void on_checkpoint_written(Peer& peer, const InMessage& message) {
    const std::uint64_t m = message.header.step;
    const auto it = pending_checkpoints.find(m);
    if (it == pending_checkpoints.end() || it->second.parts.count(peer.role))
      fail_peer(peer.role, "reported a checkpoint of step " + std::to_string(m) + " that the coupler did not ask for");
    protocol::CheckpointPart part = protocol::parse_checkpoint_written(message);
    if (part.files.empty()) fail_peer(peer.role, "reported a checkpoint of step " + std::to_string(m) + " without files");
    it->second.parts[peer.role] = std::move(part.files);
    it->second.times[peer.role] = message.header.time;
    if (it->second.parts.size() == 2) complete_checkpoint(m);
  }

  /// The last value a solver reported before step m (its hello's otherwise).
  double stable_dt_before(Role role, std::uint64_t m) const {
    double stable_dt = peers.at(role).hello.stable_dt;
    for (const StableDtRecord& record : stable_history)
      if (record.role == role && record.cause_step < m) stable_dt = record.stable_dt;
    return stable_dt;
  }

  /// Both solvers have written their parts of step m, so everything they
  /// sent before m has arrived (each peer's messages come in order): the
  /// coupler writes its part and the manifest.
  void complete_checkpoint(std::uint64_t m) {
    PendingCheckpoint pending = std::move(pending_checkpoints.at(m));
    pending_checkpoints.erase(m);
    // The solvers add up dt step by step, the time line multiplies: the
    // times agree to round-off, and a resumed solver continues from the sum
    // it stored, bit for bit.
    if (pending.times.at(Role::fe) != pending.times.at(Role::dem))
      fail("the solvers' checkpoints of step " + std::to_string(m) + " are at different times (fe " +
           format_time(pending.times.at(Role::fe)) + " s, dem " + format_time(pending.times.at(Role::dem)) + " s)");
    CouplerCheckpoint state;
    state.step = m;
    state.time = pending.times.at(Role::fe);
    state.initial_dt = initial_dt;
    state.initial_n_steps = initial_n_steps;
    state.initial_subcycles = initial_subcycles;
    for (const DtChangeRecord& record : dt_history)
      if (record.cause_step < m) state.dt_changes.push_back(record.change);
    state.fe_stable_dt = stable_dt_before(Role::fe, m);
    state.dem_stable_dt = stable_dt_before(Role::dem, m);
    state.scheme = to_string(config.coupling.scheme);
    for (std::uint64_t k = m; k < m + force_lag() && k < n_steps; ++k) state.fe_forces[k] = recent_fe_forces.at(k);
    for (std::uint64_t k = m; k < m + position_lag() && k < n_steps; ++k) {
      state.dem_positions[k] = recent_dem_positions.at(k)[0];
      state.dem_velocities[k] = recent_dem_positions.at(k)[1];
    }
    if (config.coupling.lag_compensation && force_lag() > 0 && m > 0) state.previous_dem_forces = recent_dem_forces.at(m - 1);
    try {
      write_coupler_checkpoint(pending.folder / "coupler_state.h5", state);
      common::copy_file_atomically(config.case_file, pending.folder / "case.toml");
      CheckpointManifest manifest;
      manifest.step = m;
      manifest.time = state.time;
      manifest.case_crc32 = common::file_crc32(pending.folder / "case.toml");
      manifest.code_version = FDCOSIM_VERSION;
      for (const char* name : {"coupler_state.h5", "case.toml"}) {
        const std::filesystem::path path = pending.folder / name;
        manifest.parts["coupler"].push_back({name, std::filesystem::file_size(path), common::file_crc32(path)});
      }
      manifest.parts["fe"] = pending.parts.at(Role::fe);
      manifest.parts["dem"] = pending.parts.at(Role::dem);
      std::uintmax_t bytes = 0;
      for (const auto& [name, files] : manifest.parts)
        for (const auto& file : files) bytes += file.bytes;
      const std::filesystem::path folder = store->complete(manifest);
      ++checkpoints_written;
      log << "fdcosim-coupler: checkpoint of step " << m << " (t = " << format_time(state.time) << " s) in "
          << folder.string() << ": " << bytes / 1e6 << " MB, " << seconds_since(pending.asked)
          << " s from the request to the manifest" << std::endl;
    } catch (const std::exception& error) {
      fail(std::string("the checkpoint of step ") + std::to_string(m) + " could not be written (" + error.what() +
           "); the previous checkpoints are intact");
    }
  }

  void remember_sent_fe_forces(std::uint64_t step, const std::vector<double>& node_forces) {
    if (!config.checkpoint.enabled() || force_lag() == 0) return;
    recent_fe_forces[step] = node_forces;
    keep_recent(recent_fe_forces, step);
  }

  /// A resumed run: the coupler's part read back, the counters at the cut,
  /// and the changes still to announce.
  /// Returns the run's length and FE subcycles in effect at the cut, for START.
  std::pair<std::uint64_t, std::uint32_t> restore_from_checkpoint(const CouplerCheckpoint& state) {
    resume_step = state.step;
    timeline.emplace(state.initial_dt);
    initial_dt = state.initial_dt;
    initial_n_steps = n_steps = state.initial_n_steps;
    initial_subcycles = fe_subcycles = state.initial_subcycles;
    std::pair<std::uint64_t, std::uint32_t> at_cut{n_steps, fe_subcycles};
    for (const TraceDtChange& change : state.dt_changes) {
      timeline->change_dt(change.effective_step, change.dt);
      dt_history.push_back({change, 0});
      n_steps = change.n_steps;
      fe_subcycles = change.fe_subcycles;
      if (change.effective_step <= state.step) {
        at_cut = {change.n_steps, change.fe_subcycles};
      } else {
        pending_change = {change.dt, change.effective_step, change.n_steps, 1};
        for (auto& [role, p] : peers) p.dt_change_pending = true;
      }
    }
    peers.at(Role::fe).hello.stable_dt = state.fe_stable_dt;
    peers.at(Role::dem).hello.stable_dt = state.dem_stable_dt;
    fe_positions_received = dem_positions_sent = dem_forces_received = fe_forces_sent = state.step;
    if (!state.previous_dem_forces.empty()) previous_dem_forces = state.previous_dem_forces;
    return at_cut;
  }

  // ---- handshake -----------------------------------------------------------

  void refuse(const std::string& routing_id, const std::string& reason) {
    log << "fdcosim-coupler: refused a peer: " << reason << std::endl;
    refusals.push_back(reason);
    reply_error(routing_id, "the coupler refuses this solver: " + reason);
  }

  void on_hello(const std::string& routing_id, const InMessage& message) {
    protocol::Hello hello = protocol::parse_hello(message);
    const std::string role_name = protocol::to_string(hello.role);
    auto it = peers.find(hello.role);
    if (it == peers.end()) return refuse(routing_id, "this case has no " + role_name + " participant");
    Peer& peer = it->second;
    if (peer.joined) return refuse(routing_id, "a " + role_name + " participant is already connected");
    if (hello.role == Role::fe && !hello.interface)
      return refuse(routing_id, "the fe hello carries no interface mesh (node ids, coordinates, quads)");
    peer.joined = true;
    peer.routing_id = routing_id;
    peer.last_heard = Clock::now();
    log << "fdcosim-coupler: " << role_name << " joined: " << hello.solver_name << " " << hello.solver_version
        << ", stable dt = " << hello.stable_dt << " s";
    if (hello.interface)
      log << ", interface: " << hello.interface->n_nodes() << " nodes, " << hello.interface->n_quads() << " quads";
    log << std::endl;
    peer.hello = std::move(hello);
    if (std::all_of(peers.begin(), peers.end(), [](const auto& p) { return p.second.joined; })) start_run();
  }

  void start_run() {
    Peer& fe = peers.at(Role::fe);
    Peer& dem = peers.at(Role::dem);
    map.emplace(*fe.hello.interface);
    const CouplingStep step = choose_coupling_step(fe.hello.stable_dt, dem.hello.stable_dt, config.coupling.safety,
                                                   config.coupling.fe_subcycling);
    timeline.emplace(step.dt);
    fe_subcycles = step.fe_subcycles;
    if (config.coupling.n_steps) {
      n_steps = *config.coupling.n_steps;
      end_time = static_cast<double>(n_steps) * step.dt;
    } else {
      end_time = *config.coupling.end_time;
      n_steps = steps_to_reach(end_time, 0.0, step.dt);
    }
    initial_dt = step.dt;
    initial_n_steps = n_steps;
    initial_subcycles = fe_subcycles;

    protocol::StartInfo start;
    start.dt = step.dt;
    start.n_steps = n_steps;
    start.subcycles = fe_subcycles;
    std::optional<CouplerCheckpoint> resumed;
    std::optional<CheckpointManifest> manifest;
    if (!config.resume_from.empty()) {
      try {
        manifest = read_checkpoint_manifest(config.resume_from);
        resumed = read_coupler_checkpoint(config.resume_from / "coupler_state.h5");
      } catch (const std::exception& error) {
        fail(std::string("cannot resume: ") + error.what());
      }
      if (config.coupling.n_steps) end_time = static_cast<double>(*config.coupling.n_steps) * resumed->initial_dt;
      const auto [n_at_cut, subcycles_at_cut] = restore_from_checkpoint(*resumed);
      start.dt = timeline->dt_of(resume_step);
      start.n_steps = n_at_cut;
      start.subcycles = subcycles_at_cut;
      start.resume_step = resume_step;
      start.resume_time = resumed->time;
    }
    start.end_time = end_time;
    start.timeout = config.coupling.timeout;
    start.output_dir = config.output_dir;
    start.n_vertices = map->n_nodes();
    if (manifest) start.resume_file = (config.resume_from / manifest->parts.at("fe").front().name).string();
    send(fe, protocol::make_start(start));
    start.subcycles = 1;
    if (manifest) start.resume_file = (config.resume_from / manifest->parts.at("dem").front().name).string();
    start.n_vertices = map->n_vertices();
    start.triangles = map->triangles();
    start.vertex_coordinates.resize(3 * map->n_vertices());
    map->nodes_to_vertices(fe.hello.interface->coordinates.data(), start.vertex_coordinates.data());
    // The DEM bounds the step by its interface springs against the pipe's
    // masses (InterfaceMap::vertex_masses) when the FE sent them.
    if (!fe.hello.interface->node_masses.empty())
      start.vertex_masses = map->vertex_masses(fe.hello.interface->node_masses);
    send(dem, protocol::make_start(start));

    if (config.coupling.trace) {
      trace = std::make_unique<TraceWriter>(config.trace_path);
      trace->write_interface(*fe.hello.interface, map->triangles());
      trace->write_run({step.dt, end_time, n_steps, fe_subcycles, to_string(config.coupling.scheme)});
    }
    started = true;
    start_time = Clock::now();
    if (resumed)
      log << "fdcosim-coupler: resumed from the checkpoint of step " << resume_step << " (t = "
          << format_time(resumed->time) << " s) in " << config.resume_from.string() << std::endl;
    log << "fdcosim-coupler: coupling dt = " << step.dt << " s (" << to_string(config.coupling.scheme)
        << " scheme, FE subcycles " << fe_subcycles << "), " << n_steps << " steps to t = " << end_time << " s, "
        << map->n_triangles() << " interface triangles over " << map->n_vertices() << " vertices" << std::endl;
    if (config.coupling.safety > 1.0)
      log << "fdcosim-coupler: warning: [coupling] safety = " << config.coupling.safety
          << " is above 1: the steps are past the stable steps the solvers reported (a stability study; each "
             "solver's detector stops a blow-up)"
          << std::endl;
    if (resumed) {
      // What crossed the cut, sent again as it was.
      for (const auto& [k, node_forces] : resumed->fe_forces) send_node_forces(k, node_forces);
      for (const auto& [k, positions] : resumed->dem_positions)
        send_vertex_positions(k, positions, resumed->dem_velocities.at(k));
      return;
    }
    // The lagged schemes start with what a solver would have had before the
    // run: zero forces, and the pipe at rest where its hello put it.
    for (std::uint64_t step = 0; step < std::min<std::uint64_t>(force_lag(), n_steps); ++step)
      send_fe_forces(step, nullptr);
    if (position_lag() > 0 && n_steps > 0) send_dem_positions(0, fe.hello.interface->coordinates.data(), nullptr);
  }

  // ---- one coupling step ---------------------------------------------------

  void check_data(Role role, const InMessage& message, std::uint64_t expected_step, bool in_order) {
    const auto& header = message.header;
    const double expected_time = timeline->time_of(expected_step);
    if (header.step != expected_step || !protocol::times_match(header.time, expected_time, timeline->dt_of(expected_step)) ||
        !in_order || expected_step >= n_steps)
      fail_peer(role, "sent " + protocol::to_string(header.type) + " of step " + std::to_string(header.step) + " (t = " +
                          format_time(header.time) + " s) where the coupler expected step " +
                          std::to_string(expected_step) + " (t = " + format_time(expected_time) + " s)" +
                          (expected_step >= n_steps ? ", past the end of the run" : "") + ";");
  }

  void record(const char* stream, std::uint64_t step, const double* values, std::size_t size) {
    if (trace) trace->record(stream, step, timeline->time_of(step), values, size);
  }

  void on_fe_positions(const InMessage& message) {
    const std::uint64_t n = fe_positions_received;
    check_data(Role::fe, message, n, fe_forces_sent >= n);
    const protocol::PositionsView view = protocol::parse_positions(message);
    if (view.positions.size() != 3 * map->n_nodes())
      fail_peer(Role::fe, "sent " + std::to_string(view.positions.size() / 3) + " positions for " +
                              std::to_string(map->n_nodes()) + " interface nodes");
    if (!view.monitor.empty()) fe_monitor.assign(view.monitor.begin(), view.monitor.end());
    record("fe/positions", n, view.positions.data(), view.positions.size());
    record("fe/velocities", n, view.velocities.data(), view.velocities.size());
    if (!view.monitor.empty()) record("fe/monitor", n, view.monitor.data(), view.monitor.size());

    fe_positions_received = n + 1;
    // Serial, parallel: the DEM steps through n against the pipe at t_n.
    // Pipelined: the DEM is one step behind, so these drive its step n + 1.
    const std::uint64_t dem_step = n + position_lag();
    if (dem_step >= n_steps) return;
    if (config.coupling.lag_compensation && position_lag() > 0) {
      // The DEM steps through n + 1 against the pipe predicted at t_{n+1}.
      node_prediction.resize(view.positions.size());
      const double dt = timeline->dt_of(n);
      for (std::size_t k = 0; k < node_prediction.size(); ++k)
        node_prediction[k] = view.positions[k] + dt * view.velocities[k];
      return send_dem_positions(dem_step, node_prediction.data(), view.velocities.data());
    }
    send_dem_positions(dem_step, view.positions.data(), view.velocities.data());
  }

  /// DEM positions of `step` from FE node positions and velocities
  /// (velocities nullptr: at rest).
  void send_dem_positions(std::uint64_t step, const double* node_positions, const double* node_velocities) {
    auto positions = pool.acquire(3 * map->n_vertices());
    auto velocities = pool.acquire(3 * map->n_vertices());
    map->nodes_to_vertices(node_positions, positions->data());
    if (node_velocities)
      map->nodes_to_vertices(node_velocities, velocities->data());
    else
      std::fill(velocities->begin(), velocities->end(), 0.0);
    send_vertex_positions(step, std::move(positions), std::move(velocities));
  }

  void send_vertex_positions(std::uint64_t step, const std::vector<double>& positions,
                             const std::vector<double>& velocities) {
    auto p = pool.acquire(positions.size());
    auto v = pool.acquire(velocities.size());
    std::copy(positions.begin(), positions.end(), p->begin());
    std::copy(velocities.begin(), velocities.end(), v->begin());
    send_vertex_positions(step, std::move(p), std::move(v));
  }

  void send_vertex_positions(std::uint64_t step, std::shared_ptr<std::vector<double>> positions,
                             std::shared_ptr<std::vector<double>> velocities) {
    if (config.checkpoint.enabled() && position_lag() > 0) {
      recent_dem_positions[step] = {*positions, *velocities};
      keep_recent(recent_dem_positions, step);
    }
    record("dem/positions", step, positions->data(), positions->size());
    record("dem/velocities", step, velocities->data(), velocities->size());
    dem_positions_sent = step + 1;
    send_data(peers.at(Role::dem), step,
              protocol::make_positions(Role::coupler, step, timeline->time_of(step), OutFrame::float64(positions),
                                       OutFrame::float64(velocities)));
  }

  void on_dem_forces(const InMessage& message) {
    const std::uint64_t n = dem_forces_received;
    check_data(Role::dem, message, n, dem_positions_sent > n);
    const auto forces = protocol::parse_forces(message);
    if (forces.size() != 3 * map->n_vertices())
      fail_peer(Role::dem, "sent " + std::to_string(forces.size() / 3) + " forces for " +
                               std::to_string(map->n_vertices()) + " interface vertices");
    record("dem/forces", n, forces.data(), forces.size());
    dem_forces_received = n + 1;
    if (config.checkpoint.enabled() && config.coupling.lag_compensation) {
      recent_dem_forces[n].assign(forces.begin(), forces.end());
      keep_recent(recent_dem_forces, n);
    }
    // Serial: these forces drive the FE through step n. Parallel: the FE is
    // already computing step n, so they drive step n + 1; pipelined: n + 2.
    const std::uint64_t fe_step = n + force_lag();
    if (fe_step >= n_steps) return;
    if (config.coupling.lag_compensation && force_lag() > 0) {
      // f(t_{n+L}) ~ f_n + L (f_n - f_{n-1}): linear extrapolation over the lag.
      const double lag = force_lag();
      const bool first = previous_dem_forces.size() != forces.size();
      extrapolated_forces.resize(forces.size());
      for (std::size_t k = 0; k < forces.size(); ++k)
        extrapolated_forces[k] = first ? forces[k] : forces[k] + lag * (forces[k] - previous_dem_forces[k]);
      previous_dem_forces.assign(forces.data(), forces.data() + forces.size());
      return send_fe_forces(fe_step, extrapolated_forces.data());
    }
    send_fe_forces(fe_step, forces.data());
  }

  /// FE forces of `step` from DEM vertex forces (nullptr: zero forces).
  void send_fe_forces(std::uint64_t step, const double* vertex_forces) {
    auto node_forces = pool.acquire(3 * map->n_nodes());
    if (vertex_forces)
      map->vertices_to_nodes(vertex_forces, node_forces->data());
    else
      std::fill(node_forces->begin(), node_forces->end(), 0.0);
    send_node_forces(step, std::move(node_forces));
  }

  void send_node_forces(std::uint64_t step, const std::vector<double>& forces) {
    auto node_forces = pool.acquire(forces.size());
    std::copy(forces.begin(), forces.end(), node_forces->begin());
    send_node_forces(step, std::move(node_forces));
  }

  void send_node_forces(std::uint64_t step, std::shared_ptr<std::vector<double>> node_forces) {
    remember_sent_fe_forces(step, *node_forces);
    record("fe/forces", step, node_forces->data(), node_forces->size());
    fe_forces_sent = step + 1;
    send_data(peers.at(Role::fe), step,
              protocol::make_forces(Role::coupler, step, timeline->time_of(step), OutFrame::float64(node_forces)));
  }

  void on_stable_dt(Peer& peer, double stable_dt, std::uint64_t cause_step) {
    peer.hello.stable_dt = stable_dt;
    stable_history.push_back({peer.role, stable_dt, cause_step});
    const CouplingStep step = choose_coupling_step(peers.at(Role::fe).hello.stable_dt, peers.at(Role::dem).hello.stable_dt,
                                                   config.coupling.safety, config.coupling.fe_subcycling);
    const bool lowers = step.dt < timeline->current_dt() * (1.0 - 1e-12);
    if (!lowers && step.fe_subcycles <= fe_subcycles) {
      log << "fdcosim-coupler: " << protocol::to_string(peer.role) << " stable dt now " << stable_dt
          << " s: coupling dt stays " << timeline->current_dt() << " s" << std::endl;
      return;
    }
    // The first step nobody has begun: the FE has not been sent its forces,
    // the DEM not the positions of the step before (it prepares a step's
    // grain forces as soon as it has sent the forces of the previous one).
    const std::uint64_t m = std::max(dem_positions_sent + protocol::dt_change_lead(Role::dem),
                                     fe_forces_sent + protocol::dt_change_lead(Role::fe));
    if (m >= n_steps) return;
    const double new_dt = lowers ? step.dt : timeline->current_dt();
    timeline->change_dt(m, new_dt);
    fe_subcycles = std::max(fe_subcycles, step.fe_subcycles);
    if (!config.coupling.n_steps) n_steps = m + steps_to_reach(end_time, timeline->time_of(m), new_dt);
    pending_change = {new_dt, m, n_steps, 1};
    for (auto& [role, p] : peers) p.dt_change_pending = true;
    dt_history.push_back({{m, new_dt, n_steps, fe_subcycles}, cause_step});
    if (trace) trace->record_dt_change({m, new_dt, n_steps, fe_subcycles});
    log << "fdcosim-coupler: " << protocol::to_string(peer.role) << " stable dt now " << stable_dt
        << " s: coupling dt " << new_dt << " s from step " << m << " (FE subcycles " << fe_subcycles << ", "
        << n_steps << " steps)" << std::endl;
  }

  void on_done(Peer& peer, const InMessage& message) {
    const bool finished = peer.role == Role::fe ? fe_positions_received == n_steps && fe_forces_sent == n_steps
                                                : dem_forces_received == n_steps;
    if (!started || !finished || message.header.step != n_steps)
      fail_peer(peer.role, "sent done of step " + std::to_string(message.header.step) + " before the end of the run (" +
                               std::to_string(n_steps) + " steps)");
    peer.done = true;
  }

  // ---- dispatch ------------------------------------------------------------

  Peer* peer_of(const std::string& routing_id) {
    for (auto& [role, peer] : peers)
      if (peer.joined && peer.routing_id == routing_id) return &peer;
    return nullptr;
  }

  void on_undecodable(const std::string& routing_id, const zmq::message_t& header_frame, const DecodeError& error) {
    if (error.kind() == DecodeError::Kind::version_mismatch) {
      std::uint16_t version = 0;
      std::memcpy(&version, static_cast<const char*>(header_frame.data()) + 4, sizeof version);
      return refuse(routing_id, "it speaks fdcosim protocol version " + std::to_string(version) +
                                    ", the coupler speaks version " + std::to_string(protocol::protocol_version));
    }
    // A stranger's garbage (a port scanner, a stale process) must not stop a
    // run: it is dropped, and the first few are logged.
    if (++ignored_messages <= 5)
      log << "fdcosim-coupler: ignored a malformed message from an unknown peer: " << error.what() << std::endl;
  }

  void on_message(std::vector<zmq::message_t>&& parts) {
    if (parts.size() < 2) return;  // a routing id alone: nothing to read
    const std::string routing_id = parts[0].to_string();
    Peer* peer = peer_of(routing_id);
    const zmq::message_t header_copy(parts[1].data(), std::min<std::size_t>(parts[1].size(), 8));
    std::vector<zmq::message_t> frames(std::make_move_iterator(parts.begin() + 1), std::make_move_iterator(parts.end()));
    InMessage message;
    try {
      message = protocol::decode_message(std::move(frames));
      protocol::validate_schema(message);
    } catch (const DecodeError& error) {
      if (peer) fail_peer(peer->role, std::string("sent a malformed message (") + error.what() + ")");
      return on_undecodable(routing_id, header_copy, error);
    }
    if (!peer) {
      if (message.header.type == MessageType::hello && !started) return on_hello(routing_id, message);
      if (message.header.type == MessageType::hello) return refuse(routing_id, "the run has already started");
      if (++ignored_messages <= 5)
        log << "fdcosim-coupler: ignored " << protocol::to_string(message.header.type) << " from an unknown peer"
            << std::endl;
      return;
    }
    peer->last_heard = Clock::now();
    const MessageType type = message.header.type;
    if (message.header.sender != peer->role)
      fail_peer(peer->role, "sent a message signed as " + protocol::to_string(message.header.sender));
    if (type == MessageType::pong) return;
    if (type == MessageType::error) fail_peer(peer->role, "reported an error: " + protocol::parse_text(message) + ";");
    if (!started) fail_peer(peer->role, "sent " + protocol::to_string(type) + " before START");
    switch (type) {
      case MessageType::positions:
        if (peer->role != Role::fe) break;
        return on_fe_positions(message);
      case MessageType::forces:
        if (peer->role != Role::dem) break;
        return on_dem_forces(message);
      case MessageType::timestep_update:
        return on_stable_dt(*peer, protocol::parse_stable_dt_update(message), message.header.step);
      case MessageType::checkpoint_written: return on_checkpoint_written(*peer, message);
      case MessageType::done: return on_done(*peer, message);
      default: break;
    }
    fail_peer(peer->role, "sent an unexpected " + protocol::to_string(type) + " message");
  }

  // ---- watching ------------------------------------------------------------

  void watch_peers() {
    const auto now = Clock::now();
    if (!started && seconds_since(begin) > config.coupling.startup_timeout) {
      std::string missing;
      for (const auto& [role, peer] : peers)
        if (!peer.joined) missing += (missing.empty() ? "" : ", ") + protocol::to_string(role);
      std::string message = "participant(s) " + missing + " did not connect within " +
                            format_time(config.coupling.startup_timeout) + " s";
      if (!refusals.empty()) message += " (refused " + std::to_string(refusals.size()) + ": " + refusals.back() + ")";
      if (coupler.guard_ && coupler.guard_->refused() > 0)
        message += " (refused " + std::to_string(coupler.guard_->refused()) + " connection(s) at authentication, last " +
                   coupler.guard_->last_refusal() + ")";
      fail(message);
    }
    for (auto& [role, peer] : peers) {
      if (!peer.joined || peer.done) continue;
      const double silent = std::chrono::duration<double>(now - peer.last_heard).count();
      if (silent > config.coupling.timeout)
        fail_peer(role, "sent nothing for " + format_time(silent) + " s (hung? [coupling] timeout = " +
                            format_time(config.coupling.timeout) + " s)");
    }
    if (seconds_since(last_ping) < heartbeat()) return;
    last_ping = now;
    for (auto& [role, peer] : peers) {
      if (!peer.joined || peer.done) continue;
      // ROUTER_MANDATORY: a peer whose connection dropped is no longer
      // routable, so the ping fails at once with EHOSTUNREACH.
      try {
        protocol::send_message(coupler.socket_, protocol::make_signal(MessageType::ping, Role::coupler, 0, 0.0),
                               &peer.routing_id);
      } catch (const zmq::error_t& error) {
        if (error.num() == EHOSTUNREACH)
          fail_peer(role, lost_connection);
      }
    }
  }

  /// The trace reaches the disk every few seconds, so a run that is killed
  /// keeps what it recorded up to then.
  void flush_trace_now_and_then() {
    if (!trace || seconds_since(last_flush) < 2.0) return;
    last_flush = Clock::now();
    trace->flush();
  }

  void report_progress(bool force) {
    if (!config.progress || !started) return;
    if (!force && seconds_since(last_progress) < config.progress_interval) return;
    last_progress = Clock::now();
    const std::uint64_t completed = std::min(fe_forces_sent, dem_forces_received);
    std::vector<protocol::MonitorValue> monitors;
    for (std::size_t i = 0; i < std::min(fe_monitor.size(), std::size(fe_monitor_channels)); ++i)
      monitors.push_back({fe_monitor_channels[i].name, fe_monitor_channels[i].scale * fe_monitor[i]});
    // A resumed run says so, and from which step, on every line.
    if (resume_step > 0) monitors.push_back({"resumed_at_step", static_cast<double>(resume_step)});
    *config.progress << protocol::progress_line(completed, n_steps, timeline->time_of(completed), end_time, monitors)
                     << std::endl;
  }

  bool all_done() const {
    return started && std::all_of(peers.begin(), peers.end(), [](const auto& p) { return p.second.done; });
  }

  CouplerSummary execute() {
    if (!config.resume_from.empty() && config.coupling.trace)
      throw CouplerFailure("[coupling] trace = true: a resumed run cannot continue its trace (a killed run's trace.h5 "
                           "may be torn); resume with --set coupling.trace=false");
    if (peers.size() != 2 || !peers.count(Role::fe) || !peers.count(Role::dem))
      throw CouplerFailure("the coupler couples one fe and one dem participant; a case with one participant runs "
                           "that solver alone, without the coupler");
    last_ping = Clock::now();
    while (!all_done()) {
      if (config.interrupted && config.interrupted->load()) fail("interrupted by a signal");
      // The run's socket, and with CURVE the authentication requests and
      // the refused handshakes (curve_guard.hpp).
      zmq::pollitem_t items[3] = {{coupler.socket_.handle(), 0, ZMQ_POLLIN, 0}};
      if (coupler.guard_) {
        items[1] = coupler.guard_->zap_item();
        items[2] = coupler.guard_->monitor_item();
      }
      zmq::pollitem_t& item = items[0];
      try {
        zmq::poll(items, coupler.guard_ ? 3 : 1,
                  std::chrono::milliseconds(static_cast<long>(heartbeat() * 1000.0 / 2.0) + 1));
      } catch (const zmq::error_t& error) {
        if (error.num() != EINTR) throw;
        continue;  // a signal: the interrupted flag is looked at above
      }
      if (coupler.guard_ && (items[1].revents & ZMQ_POLLIN)) coupler.guard_->serve(log);
      if (coupler.guard_ && (items[2].revents & ZMQ_POLLIN)) coupler.guard_->read_monitor(log);
      // Drain what has arrived before looking at the clock again.
      for (int i = 0; i < 64 && (item.revents & ZMQ_POLLIN); ++i) {
        std::vector<zmq::message_t> parts;
        if (!zmq::recv_multipart(coupler.socket_, std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
        on_message(std::move(parts));
        if (all_done()) break;
      }
      watch_peers();
      report_progress(false);
      flush_trace_now_and_then();
    }
    report_progress(true);
    if (trace) trace->flush();
    CouplerSummary summary;
    summary.n_steps = n_steps;
    summary.dt = timeline->current_dt();
    summary.end_time = end_time;
    summary.fe_subcycles = fe_subcycles;
    summary.wall_seconds = seconds_since(start_time);
    summary.ignored_messages = ignored_messages;
    log << "fdcosim-coupler: run complete: " << n_steps << " steps in " << summary.wall_seconds << " s ("
        << (summary.wall_seconds > 0 ? n_steps / summary.wall_seconds : 0.0) << " steps/s)" << std::endl;
    return summary;
  }
};

Coupler::Coupler(zmq::context_t& context, CouplerConfig config)
    : context_(context), config_(std::move(config)), socket_(context_, zmq::socket_type::router) {
  socket_.set(zmq::sockopt::router_mandatory, 1);
  socket_.set(zmq::sockopt::linger, 1000);  // let the stop messages out after a failure
  socket_.set(zmq::sockopt::heartbeat_ivl, 500);
  socket_.set(zmq::sockopt::heartbeat_timeout, 3000);
  try {
    if (const auto keys = protocol::load_server_keys(config_.coupling.security)) {
      guard_ = std::make_unique<CurveGuard>(context_, socket_, *keys);
      (config_.log ? *config_.log : std::cerr) << "fdcosim-coupler: CurveZMQ on: " << keys->authorized.size()
                                              << " authorized client key(s)" << std::endl;
    }
  } catch (const std::runtime_error& error) {
    throw CouplerFailure(error.what());
  }
}

Coupler::~Coupler() {
  // The run is over (or failed): nobody connects any more, and a result
  // folder should hold results, not a dead socket.
  if (!ipc_file_.empty()) {
    std::error_code ignored;
    std::filesystem::remove(ipc_file_, ignored);
  }
}

std::string Coupler::bind(const std::string& endpoint) {
  try {
    socket_.bind(endpoint);
  } catch (const zmq::error_t& error) {
    throw CouplerFailure("cannot bind " + endpoint + ": " + error.what());
  }
  const std::string bound = socket_.get(zmq::sockopt::last_endpoint);
  ipc_file_ = ipc_socket_file(bound);
  return bound;
}

CouplerSummary Coupler::run() {
  Run run(*this);
  return run.execute();
}

}  // namespace fdcosim::coupler
