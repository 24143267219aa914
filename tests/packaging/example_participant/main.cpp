// Uses the three installed libraries the way a new participant would: builds
// a coarse FE pipe (fdcosim::fe), announces its interface in a hello message
// sent over a ZeroMQ pair and parsed back (fdcosim::protocol), and steps a
// two-sphere DEM contact (fdcosim::dem). Exits non-zero when a result is not
// what the libraries promise.
#include <fdcosim/dem/engine/simulation.hpp>
#include <fdcosim/fe/pipe_model.hpp>
#include <fdcosim/protocol/messages.hpp>

#include <zmq_addon.hpp>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <vector>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
  if (!ok) ++failures;
}

// The pipe's outer surface as the protocol carries it (the FE process does
// the same in coupled_run.cpp).
fdcosim::protocol::InterfaceMesh interface_of(const fdcosim::fe::PipeModel& model) {
  fdcosim::protocol::InterfaceMesh mesh;
  for (const std::uint32_t node : model.interface.nodes) {
    mesh.node_ids.push_back(node);
    for (unsigned c = 0; c < 3; ++c) mesh.coordinates.push_back(model.reference_positions[3 * node + c]);
  }
  for (const auto& quad : model.interface.quads) mesh.quads.insert(mesh.quads.end(), quad.begin(), quad.end());
  return mesh;
}

}  // namespace

int main() {
  // FE: 8 x 4 hexahedra around and along a 0.4 m pipe; a structured outer
  // surface has 8 quads around and 4 along.
  fdcosim::fe::PipeGeometry geometry;
  geometry.length = 0.4;
  geometry.elements_around = 8;
  geometry.elements_along = 4;
  const fdcosim::fe::PipeModel pipe = fdcosim::fe::build_pipe_model(geometry, 950.0);
  check(pipe.interface.quads.size() == 8 * 4, "the FE pipe's outer surface has 8 x 4 quads");

  // Protocol: the FE's hello, through a ZeroMQ pair, parsed back.
  fdcosim::protocol::Hello hello;
  hello.role = fdcosim::protocol::Role::fe;
  hello.solver_name = "example-participant";
  hello.solver_version = "0.1.0";
  hello.stable_dt = 1e-6;
  hello.interface = interface_of(pipe);
  zmq::context_t context;
  zmq::socket_t sender(context, zmq::socket_type::pair), receiver(context, zmq::socket_type::pair);
  receiver.bind("inproc://example");
  sender.connect("inproc://example");
  fdcosim::protocol::send_message(sender, fdcosim::protocol::make_hello(hello));
  std::vector<zmq::message_t> parts;
  (void)zmq::recv_multipart(receiver, std::back_inserter(parts));
  const fdcosim::protocol::Hello parsed =
      fdcosim::protocol::parse_hello(fdcosim::protocol::decode_message(std::move(parts)));
  check(parsed.solver_name == hello.solver_name && parsed.interface &&
            parsed.interface->node_ids == hello.interface->node_ids &&
            parsed.interface->quads == hello.interface->quads,
        "the hello message parses back to the interface that was sent");

  // DEM: two spheres of radius 1 cm overlapping by 0.1 mm, no gravity: after
  // one step each carries F_N = K_N overlap with K_N = K1 K2 / (K1 + K2),
  // K_i = 2 E r (paper eq. 1-4); exact up to rounding, hence 1e-12 relative.
  fdcosim::dem::MaterialTable materials;
  const auto sand = materials.add({"sand", 150e6, 2720.0});
  const double radius = 0.01, overlap = 1e-4;
  fdcosim::dem::ParticleStore particles;
  particles.add_sphere(fdcosim::dem::Vec3(0, 0, 0), radius, sand, materials);
  particles.add_sphere(fdcosim::dem::Vec3(2 * radius - overlap, 0, 0), radius, sand, materials);
  fdcosim::dem::SimulationSettings settings;
  settings.integrator.gravity = fdcosim::dem::Vec3::Zero();
  settings.integrator.local_damping = 0.0;
  settings.timestep = 1e-9;
  settings.threads = 1;
  fdcosim::dem::Simulation simulation(std::move(particles), std::move(materials), settings);
  simulation.step();
  const double k = 2 * 150e6 * radius / 2;  // two equal springs in series
  const double force = std::abs(simulation.particles().force[0].x());
  check(std::abs(force - k * overlap) <= 1e-12 * k * overlap, "the DEM contact force is K_N x overlap");

  return failures == 0 ? 0 : 1;
}
