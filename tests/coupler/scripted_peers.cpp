#include "scripted_peers.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <thread>

#include "fdcosim/common/durable_file.hpp"
#include "fdcosim/protocol/participant_link.hpp"

namespace fdcosim::testing {
namespace {

constexpr double dem_stiffness = 2.0e3;
constexpr double dem_damping = 0.5;
constexpr double gravity_share = -1.0;
constexpr double fe_pull = 1.0e-5;
constexpr double velocity_scale = 10.0;

void dem_forces(const double* p, const double* v, const std::vector<double>& p0, double* f, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    f[i] = -dem_stiffness * (p[i] - p0[i]) - dem_damping * v[i] + (i % 3 == 2 ? gravity_share : 0.0);
}

void fe_update(std::vector<double>& u, const double* force, double gain) {
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = u[i] + gain * force[i] + (i % 3 == 0 ? fe_pull : 0.0);
}

void fe_state(const protocol::InterfaceMesh& mesh, const std::vector<double>& u, std::vector<double>& x,
              std::vector<double>& v) {
  for (std::size_t i = 0; i < u.size(); ++i) {
    x[i] = mesh.coordinates[i] + u[i];
    v[i] = u[i] * velocity_scale;
  }
}

/// Runs one scripted solver's body; a failure is reported to the coupler as
/// a real solver would (send_error) and kept in the result.
template <class Body>
PeerResult guarded(protocol::ParticipantLink& link, Body body) {
  PeerResult result;
  try {
    body(result);
  } catch (const protocol::PeerStopped& stopped) {
    result.stopped = true;
    result.error = stopped.what();
  } catch (const protocol::CouplingError& error) {
    result.error = error.what();
    link.send_error(error.what());
  }
  return result;
}

// A scripted peer's checkpoint: its state vector and t, raw doubles
// (bit for bit), written atomically like a solver's part.
std::filesystem::path write_peer_state(const std::filesystem::path& path, std::vector<double> values, double t) {
  values.push_back(t);
  const std::filesystem::path partial = common::partial_path(path);
  {
    std::ofstream out(partial, std::ios::binary);
    out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(double)));
  }
  common::commit_file(partial, path);
  return path;
}

std::vector<double> read_peer_state(const std::filesystem::path& path, double& t) {
  std::ifstream in(path, std::ios::binary);
  std::vector<double> values(std::filesystem::file_size(path) / sizeof(double));
  in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(double)));
  t = values.back();
  values.pop_back();
  return values;
}

void inject_fault(protocol::ParticipantLink& link, const PeerScript& script, std::uint64_t n, double t) {
  if (script.fault == Fault::none || n != script.fault_step) return;
  if (script.fault == Fault::hang) std::this_thread::sleep_for(std::chrono::hours(1));
  if (script.fault == Fault::die) std::_Exit(3);
  if (script.fault == Fault::shrink_dt) link.send_timestep_update(n, t, 0.5 * script.stable_dt);
}

}  // namespace

void spin_for(double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
  }
}

protocol::InterfaceMesh cylinder_mesh(int around, int along, double radius, double length) {
  protocol::InterfaceMesh mesh;
  const double pi = std::acos(-1.0);
  for (int ring = 0; ring <= along; ++ring)
    for (int k = 0; k < around; ++k) {
      const double angle = 2.0 * pi * k / around;
      mesh.node_ids.push_back(1000 + ring * around + k);
      mesh.coordinates.insert(mesh.coordinates.end(),
                              {length * ring / along, radius * std::cos(angle), radius * std::sin(angle)});
    }
  auto node = [&](int ring, int k) { return static_cast<std::int64_t>(ring * around + (k % around)); };
  for (int ring = 0; ring < along; ++ring)
    for (int k = 0; k < around; ++k)  // counter-clockwise seen from outside (normal points away from the axis)
      mesh.quads.insert(mesh.quads.end(), {node(ring, k), node(ring, k + 1), node(ring + 1, k + 1), node(ring + 1, k)});
  return mesh;
}

PeerResult run_scripted_fe(const PeerScript& script) {
  const protocol::InterfaceMesh mesh = cylinder_mesh(script.around, script.along);
  protocol::LinkOptions options;
  options.handshake_timeout = 10.0;
  options.curve = script.curve;
  protocol::ParticipantLink link(protocol::Role::fe, script.endpoint, "scripted-fe", "test", options, script.context);
  return guarded(link, [&](PeerResult& result) {
    const protocol::StartInfo start = link.hello(script.stable_dt, &mesh);
    std::vector<double> u(mesh.coordinates.size(), 0.0), x(u.size()), v(u.size());
    double t = 0.0;
    std::uint64_t n = 0;
    if (start.resumed()) {
      u = read_peer_state(start.resume_file, t);
      n = start.resume_step;
    }
    for (; n < link.n_steps(); ++n) {
      if (const auto request = link.checkpoint_due(n))
        link.report_checkpoint(n, t, {write_peer_state(std::filesystem::path(request->directory) / "fe_state.bin", u, t)});
      inject_fault(link, script, n, t);
      fe_state(mesh, u, x, v);
      const std::uint64_t label = script.fault == Fault::wrong_step && n == script.fault_step ? n + 1 : n;
      const double time = script.fault == Fault::wrong_time && n == script.fault_step ? t + 0.5 * link.dt() : t;
      // The FE sends through the zero-copy pool, the DEM through the copying overload.
      auto positions = link.buffer(x.size());
      auto velocities = link.buffer(v.size());
      *positions = x;
      *velocities = v;
      link.send_positions(label, time, positions, velocities, {u[0], 0.0});
      const protocol::ForcesData forces = link.receive_forces(n, t);
      spin_for(script.step_seconds);
      fe_update(u, forces.forces.data(), script.fe_gain);
      result.dts.push_back(link.dt());
      t += link.dt();
    }
    link.send_done(n, t);
    result.final_state = u;
    result.steps = n;
  });
}

PeerResult run_scripted_dem(const PeerScript& script) {
  protocol::LinkOptions options;
  options.handshake_timeout = 10.0;
  options.curve = script.curve;
  protocol::ParticipantLink link(protocol::Role::dem, script.endpoint, "scripted-dem", "test", options, script.context);
  return guarded(link, [&](PeerResult& result) {
    const protocol::StartInfo start = link.hello(script.stable_dt, nullptr);
    std::vector<double> forces(3 * start.n_vertices);
    double t = 0.0;
    std::uint64_t n = 0;
    if (start.resumed()) {
      read_peer_state(start.resume_file, t);
      n = start.resume_step;
    }
    for (; n < link.n_steps(); ++n) {
      if (const auto request = link.checkpoint_due(n))
        link.report_checkpoint(n, t, {write_peer_state(std::filesystem::path(request->directory) / "dem_state.bin", {}, t)});
      inject_fault(link, script, n, t);
      const protocol::PositionsData p = link.receive_positions(n, t);
      spin_for(script.step_seconds);
      dem_forces(p.positions.data(), p.velocities.data(), start.vertex_coordinates, forces.data(), forces.size());
      const std::uint64_t label = script.fault == Fault::wrong_step && n == script.fault_step ? n + 1 : n;
      link.send_forces(label, t, forces);
      result.dts.push_back(link.dt());
      t += link.dt();
    }
    link.send_done(n, t);
    result.final_state = forces;
    result.steps = n;
  });
}

PeerResult run_scripted(const PeerScript& script) {
  return script.role == protocol::Role::fe ? run_scripted_fe(script) : run_scripted_dem(script);
}

std::vector<double> reference_fe_state(const protocol::InterfaceMesh& mesh, coupler::Scheme scheme,
                                       std::uint64_t n_steps, double fe_gain) {
  const coupler::InterfaceMap map(mesh);
  const unsigned force_lag = coupler::force_lag(scheme), position_lag = coupler::position_lag(scheme);
  std::vector<double> p0(3 * map.n_vertices());
  map.nodes_to_vertices(mesh.coordinates.data(), p0.data());
  std::vector<double> u(mesh.coordinates.size(), 0.0);
  std::vector<double> vertex_x(p0.size()), vertex_v(p0.size()), vertex_f(p0.size());
  std::vector<std::vector<double>> x_of_step, v_of_step, node_f_of_step;  // by step
  const std::vector<double> zero_nodes(u.size(), 0.0);
  for (std::uint64_t n = 0; n < n_steps; ++n) {
    std::vector<double> x(u.size()), v(u.size());
    fe_state(mesh, u, x, v);
    x_of_step.push_back(x);
    v_of_step.push_back(v);
    // The DEM steps through n against the pipe `position_lag` steps back
    // (before the first step: where the hello put it, at rest).
    const bool at_rest = n < position_lag;
    map.nodes_to_vertices(at_rest ? mesh.coordinates.data() : x_of_step[n - position_lag].data(), vertex_x.data());
    map.nodes_to_vertices(at_rest ? zero_nodes.data() : v_of_step[n - position_lag].data(), vertex_v.data());
    dem_forces(vertex_x.data(), vertex_v.data(), p0, vertex_f.data(), vertex_f.size());
    std::vector<double> node_f(u.size());
    map.vertices_to_nodes(vertex_f.data(), node_f.data());
    node_f_of_step.push_back(node_f);
    // The FE steps through n with the DEM forces `force_lag` steps back (zero before the first).
    fe_update(u, n < force_lag ? zero_nodes.data() : node_f_of_step[n - force_lag].data(), fe_gain);
  }
  return u;
}

}  // namespace fdcosim::testing
