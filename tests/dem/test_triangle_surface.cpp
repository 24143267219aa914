// Sphere–triangle-surface contacts (triangle_surface.hpp). Physics checked:
// - a face contact gives the sphere–plane force K_N Δ (eq. 2–4 with the
//   rigid-boundary convention K_N = 2 E r, or YADE's facet 4/3 E r);
// - an edge or vertex contact gives the force of a rigid point at the
//   closest feature, K_N Δ along the line from it to the centre (the
//   sphere–sphere law with a rigid partner of zero radius);
// - a sphere sliding across a shared edge, or pressed onto a vertex shared by
//   six triangles, has exactly one contact and feels no jump;
// - vertex forces (eq. 13) add up to the contact force and have its moment,
//   and the vertices' springs are N_i K_N;
// - a moving surface drags a sphere through the tangential spring with the
//   surface velocity at the contact point;
// - a sphere centre passing through a triangle is reported;
// - a surface free to move vertically falls as one body and comes to rest
//   where its contacts carry its weight.
// Forces are linear in the overlap, so the tolerances are round-off (1e-9
// relative) unless stated otherwise.
#include "fdcosim/dem/engine/material.hpp"
#include "fdcosim/dem/engine/particles.hpp"
#include "fdcosim/dem/engine/simulation.hpp"
#include "fdcosim/dem/engine/triangle_surface.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fdcosim::dem {
namespace {

constexpr double kModulus = 150e6;  // Pa, paper Table 2
constexpr double kRadius = 0.005;   // m
constexpr double kDt = 1e-6;        // s

struct Scene {
  MaterialTable materials;
  ParticleStore particles;
  std::uint16_t soil = 0, interface = 0;

  explicit Scene(double friction_angle = 0.6981317007977318 /* 40°, Table 2 */,
                 WallStiffness stiffness = WallStiffness::rigid) {
    PairProperties pair;
    pair.rolling = false;
    pair.friction_angle = friction_angle;
    pair.wall_stiffness = stiffness;
    soil = materials.add({"soil", kModulus, 2720.0}, pair);
    interface = materials.add({"interface", kModulus, 2720.0}, pair);
  }
  std::size_t add(const Vec3& centre, double radius = kRadius) {
    return particles.add_sphere(centre, radius, soil, materials);
  }
  void interact(TriangleSurface& surface, std::int64_t step = 0) {
    for (auto& f : particles.force) f.setZero();
    for (auto& t : particles.torque) t.setZero();
    surface.refresh_candidates(particles, 0.001);
    surface.interact(particles, materials, kDt, step);
  }
};

// A flat square [-L, L]² at z = 0 split along its diagonal into two triangles.
TriangleSurface flat_square(std::uint16_t material, double half = 0.05) {
  TriangleSurface surface("square", 4, {{0, 1, 2}, {0, 2, 3}}, material);
  surface.set_vertices({Vec3(-half, -half, 0), Vec3(half, -half, 0), Vec3(half, half, 0),
                        Vec3(-half, half, 0)},
                       std::vector<Vec3>(4, Vec3::Zero()));
  return surface;
}

TEST(TriangleSurface, FaceContactIsTheSpherePlaneForce) {
  const double overlap = 1e-5;
  for (WallStiffness form : {WallStiffness::rigid, WallStiffness::yade_facet}) {
    Scene scene(0.7, form);
    scene.add({0.01, -0.02, kRadius - overlap});
    TriangleSurface surface = flat_square(scene.interface);
    scene.interact(surface);
    ASSERT_EQ(surface.n_contacts(), 1u);
    // eq. 4 with a rigid boundary: K_N = 2 E r; YADE's facet (a sphere of
    // radius 2r, eq. 3): K_N = 2Er·4Er/(6Er) = 4/3 E r.
    const double k_n = form == WallStiffness::rigid ? 2.0 * kModulus * kRadius
                                                    : 4.0 / 3.0 * kModulus * kRadius;
    EXPECT_NEAR(scene.particles.force[0].z(), k_n * overlap, 1e-9 * k_n * overlap);
    EXPECT_NEAR(scene.particles.force[0].head<2>().norm(), 0.0, 1e-12);
    // Action and reaction.
    EXPECT_NEAR((surface.total_force() + scene.particles.force[0]).norm(), 0.0, 1e-12);
  }
}

TEST(TriangleSurface, EdgeAndVertexContactsAreRigidPointContacts) {
  // A single triangle; the sphere beyond its hypotenuse (edge) and beyond a
  // corner (vertex), in the plane z = 0.002 above it.
  Scene scene;
  TriangleSurface surface("one", 3, {{0, 1, 2}}, scene.interface);
  surface.set_vertices({Vec3(0, 0, 0), Vec3(0.02, 0, 0), Vec3(0, 0.02, 0)},
                       std::vector<Vec3>(3, Vec3::Zero()));
  const Vec3 edge_point(0.01, 0.01, 0.0);
  const Vec3 edge_centre = edge_point + 0.004 * Vec3(1, 1, 0).normalized() + Vec3(0, 0, 0.002);
  const Vec3 corner_centre = Vec3(-0.003, -0.002, 0.002);
  scene.add(edge_centre);
  scene.add(corner_centre + Vec3(0.1, 0, 0));  // far away first
  scene.interact(surface);
  ASSERT_EQ(surface.n_contacts(), 1u);
  const double k_n = 2.0 * kModulus * kRadius;
  const Vec3 offset = edge_centre - edge_point;
  const Vec3 expected = k_n * (kRadius - offset.norm()) * offset.normalized();
  EXPECT_NEAR((scene.particles.force[0] - expected).norm(), 0.0, 1e-9 * expected.norm());

  scene.particles.position[1] = corner_centre;
  scene.interact(surface);
  ASSERT_EQ(surface.n_contacts(), 2u);
  const Vec3 expected_vertex = k_n * (kRadius - corner_centre.norm()) * corner_centre.normalized();
  EXPECT_NEAR((scene.particles.force[1] - expected_vertex).norm(), 0.0,
              1e-9 * expected_vertex.norm());
  // The vertex contact loads vertex 0 only (N = (1, 0, 0)).
  EXPECT_EQ(surface.contacts()[1].shape[0], 1.0);
}

TEST(TriangleSurface, SixTrianglesAroundAVertexGiveOnePlaneContact) {
  Scene scene;
  const double pi = 3.14159265358979323846;
  std::vector<Vec3> vertices{Vec3::Zero()};
  std::vector<TriangleSurface::Triangle> fan;
  for (int k = 0; k < 6; ++k) {
    vertices.push_back(0.02 * Vec3(std::cos(k * pi / 3), std::sin(k * pi / 3), 0));
    fan.push_back({0u, std::uint32_t(1 + k), std::uint32_t(1 + (k + 1) % 6)});
  }
  TriangleSurface surface("fan", vertices.size(), fan, scene.interface);
  surface.set_vertices(vertices, std::vector<Vec3>(vertices.size(), Vec3::Zero()));
  const double overlap = 2e-5;
  scene.add({0, 0, kRadius - overlap});
  scene.interact(surface);
  ASSERT_EQ(surface.n_contacts(), 1u);
  const double k_n = 2.0 * kModulus * kRadius;
  EXPECT_NEAR(scene.particles.force[0].z(), k_n * overlap, 1e-9 * k_n * overlap);
  // All of it on the shared vertex.
  EXPECT_NEAR(surface.vertex_forces()[0].z(), -k_n * overlap, 1e-9 * k_n * overlap);
}

// A sphere held at constant overlap and rotation, driven at constant speed
// across the diagonal shared by the two triangles of a flat square. Before
// the Coulomb limit the tangential force grows by K_T v dt each step (eq. 2);
// the crossing must not change that increment (history kept per particle,
// not per triangle) nor the normal force, and there must be one contact.
TEST(TriangleSurface, SlidingAcrossASharedEdgeFeelsNoJump) {
  Scene scene(/*friction_angle=*/1.5);  // high: stay below the Coulomb limit
  TriangleSurface surface = flat_square(scene.interface);
  const double overlap = 1e-5;
  const Vec3 velocity(-0.5, 0.5, 0.0);  // crosses the diagonal x = y
  scene.add({0.00001, -0.00001, kRadius - overlap});
  scene.particles.inverse_inertia[0] = 0.0;
  scene.particles.velocity[0] = velocity;
  const double k_n = 2.0 * kModulus * kRadius;
  const double k_t = 0.7 * k_n;
  std::vector<int> triangles_seen;
  Vec3 previous_force = Vec3::Zero();
  for (int step = 0; step < 40; ++step) {
    scene.particles.position[0] += kDt * velocity;
    scene.interact(surface, step);
    ASSERT_EQ(surface.n_contacts(), 1u) << "step " << step;
    triangles_seen.push_back(int(surface.contacts()[0].triangle));
    const Vec3 force = scene.particles.force[0];
    EXPECT_NEAR(force.z(), k_n * overlap, 1e-9 * k_n * overlap);
    // The spring opposes the sliding: −K_T v dt per step on the sphere.
    const Vec3 increment = force - previous_force;
    if (step > 0) {
      EXPECT_NEAR((increment.head<2>() + k_t * kDt * velocity.head<2>()).norm(), 0.0,
                  1e-9 * k_t * kDt * velocity.norm())
          << "step " << step;
    }
    previous_force = force;
  }
  // It did cross from one triangle to the other.
  EXPECT_EQ(triangles_seen.front(), 0);
  EXPECT_EQ(triangles_seen.back(), 1);
}

// Around a triangulated cylinder (24 facets) a sphere kept at a fixed
// distance from the axis touches faces and edges in turn: the normal force
// varies smoothly (no spike at the edges) and stays within the facetting
// error of the exact cylinder's K_N Δ.
TEST(TriangleSurface, AroundACylinderTheNormalForceIsContinuous) {
  Scene scene;
  const double pipe_radius = 0.057;
  TriangleSurface pipe = make_cylinder_surface("pipe", Vec3(0, 0, 0), Vec3::UnitX(), 0.2,
                                               pipe_radius, 24, 4, scene.interface);
  scene.add(Vec3::Zero());
  const double distance = pipe_radius + kRadius - 0.0008;
  double previous = -1.0;
  const double pi = 3.14159265358979323846;
  const double k_n = 2.0 * kModulus * kRadius;
  const double sagitta = pipe_radius * (1 - std::cos(pi / 24));  // facet flattening
  for (int k = 0; k <= 200; ++k) {
    const double angle = 2 * pi / 24 * k / 50.0;
    scene.particles.position[0] = Vec3(0.1, distance * std::cos(angle), distance * std::sin(angle));
    scene.interact(pipe);
    ASSERT_EQ(pipe.n_contacts(), 1u);
    const double fn = pipe.contacts()[0].normal_force;
    EXPECT_LE(fn, k_n * 0.0008 * (1 + 1e-9));
    EXPECT_GE(fn, k_n * (0.0008 - sagitta) * (1 - 1e-9));
    if (previous > 0) {
      // Over 1/50 of a facet the overlap changes by at most the arc step
      // times the facet's tilt: a small fraction of the force.
      EXPECT_LT(std::abs(fn - previous), 0.05 * k_n * 0.0008);
    }
    previous = fn;
  }
}

// Eq. 13: the three vertex forces are N_i F. Their sum is F and their moment
// about any point is that of F at the contact point, because Σ N_i x_i = x_c.
TEST(TriangleSurface, VertexForcesSumToTheContactForceAndHaveItsMoment) {
  Scene scene(0.7);
  TriangleSurface surface("tilted", 3, {{0, 1, 2}}, scene.interface);
  surface.set_vertices({Vec3(0.01, 0.0, 0.002), Vec3(0.05, 0.01, -0.004), Vec3(0.02, 0.04, 0.01)},
                       {Vec3(0.3, -0.1, 0.0), Vec3(0.3, -0.1, 0.0), Vec3(0.3, -0.1, 0.0)});
  const Vec3 a = surface.positions()[0], b = surface.positions()[1], c = surface.positions()[2];
  const Vec3 normal = (b - a).cross(c - a).normalized();
  const Vec3 foot = 0.2 * a + 0.5 * b + 0.3 * c;
  scene.add(foot + (kRadius - 3e-5) * normal);
  scene.particles.velocity[0] = Vec3(-0.2, 0.4, 0.1);
  scene.interact(surface);
  scene.interact(surface, 1);  // second step: a tangential force exists
  ASSERT_EQ(surface.n_contacts(), 1u);
  const SurfaceContact& contact = surface.contacts()[0];
  ASSERT_GT((contact.force_on_surface - contact.force_on_surface.dot(normal) * normal).norm(), 0.0);
  Vec3 sum = Vec3::Zero(), moment = Vec3::Zero();
  const Vec3 origin(0.3, -0.7, 0.2);
  for (int k = 0; k < 3; ++k) {
    sum += surface.vertex_forces()[k];
    moment += (surface.positions()[k] - origin).cross(surface.vertex_forces()[k]);
  }
  const double scale = contact.force_on_surface.norm();
  EXPECT_NEAR((sum - contact.force_on_surface).norm(), 0.0, 1e-12 * scale);
  EXPECT_NEAR((moment - surface.total_moment(origin)).norm(), 0.0, 1e-12 * scale);
  EXPECT_NEAR(contact.shape[1], 0.5, 1e-12);
  // The springs the vertices feel (the coupled step's bound): N_i K_N each
  // (K_N = 2 E r > K_T = 0.7 K_N), summing to the contact's K_N.
  const double k_n = 2.0 * kModulus * kRadius;
  const double shares[3] = {0.2, 0.5, 0.3};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(surface.vertex_stiffness()[k], shares[k] * k_n, 1e-9 * k_n);
  // A step without the contact leaves no spring behind.
  scene.particles.position[0] += 2.0 * kRadius * normal;
  scene.interact(surface, 2);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(surface.vertex_stiffness()[k], 0.0);
}

// A surface sliding under a sphere at rest drags it: after one step the
// tangential force on the sphere is K_T u dt along the surface velocity u
// (the surface velocity at the contact point is Σ N_i v_i).
TEST(TriangleSurface, MovingSurfaceDragsTheSphere) {
  Scene scene(1.5);
  TriangleSurface surface = flat_square(scene.interface);
  const Vec3 u(0.2, 0.1, 0.0);
  surface.set_vertices(surface.positions(), std::vector<Vec3>(4, u));
  scene.add({0.001, 0.003, kRadius - 1e-5});
  scene.interact(surface);
  const double k_t = 0.7 * 2.0 * kModulus * kRadius;
  const Vec3 tangential = scene.particles.force[0] - scene.particles.force[0].z() * Vec3::UnitZ();
  EXPECT_NEAR((tangential - k_t * kDt * u).norm(), 0.0, 1e-9 * k_t * kDt * u.norm());
  // The surface advances with its velocities when told to.
  surface.set_advance_with_velocities(true);
  StepContext context;
  context.dt = kDt;
  surface.advance(scene.particles, context);
  EXPECT_NEAR((surface.positions()[0] - Vec3(-0.05, -0.05, 0) - kDt * u).norm(), 0.0, 1e-15);
}

TEST(TriangleSurface, ACentrePassingThroughATriangleIsReported) {
  Scene scene;
  TriangleSurface surface = flat_square(scene.interface);
  // Centre now 1 mm below the plane, having moved 3 mm down in the step.
  scene.add({0.01, 0.01, -0.001});
  scene.particles.velocity[0] = Vec3(0, 0, -0.003 / kDt);
  scene.interact(surface, 17);
  ASSERT_EQ(surface.n_tunnelled(), 1u);
  EXPECT_EQ(surface.tunnel_events()[0].particle_id, 0u);
  EXPECT_EQ(surface.tunnel_events()[0].step, 17);
  // A sphere resting on the surface is not.
  scene.particles.position[0] = Vec3(0.01, 0.01, kRadius - 1e-5);
  scene.particles.velocity[0] = Vec3(0, 0, -0.01);
  scene.interact(surface, 18);
  EXPECT_EQ(surface.n_tunnelled(), 1u);
}

// A surface free to move vertically (VerticalFreedom) and touching nothing
// falls as one body: leapfrog from rest under constant g gives exactly
// v_n = −g n dt and z_n = −g dt² n (n + 1) / 2 (round-off tolerance).
TEST(TriangleSurface, AFreeSurfaceFallsAsOneBody) {
  Scene scene;
  TriangleSurface surface = flat_square(scene.interface);
  surface.set_vertical_freedom(VerticalFreedom{2.0, -9.81, 0.0});
  StepContext context;
  context.dt = kDt;
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    scene.interact(surface, k);
    surface.advance(scene.particles, context);
  }
  const double z = -9.81 * kDt * kDt * n * (n + 1) / 2.0;
  EXPECT_NEAR(surface.vertical_velocity(), -9.81 * n * kDt, 1e-12);
  EXPECT_NEAR(surface.vertical_offset(), z, 1e-12 * std::abs(z) + 1e-18);
  for (const Vec3& x : surface.positions()) EXPECT_NEAR(x.z(), z, 1e-15);
  for (const Vec3& v : surface.velocities()) EXPECT_EQ(v, Vec3(0, 0, surface.vertical_velocity()));
  EXPECT_THROW(surface.set_advance_with_velocities(true), std::logic_error);
  EXPECT_THROW(surface.set_vertical_freedom(VerticalFreedom{0.0, -9.81, 0.0}), std::invalid_argument);
}

// Let down onto a sphere held in place, a damped free surface of mass m comes
// to rest where the contact carries its weight: overlap m g / K_N with
// K_N = 2 E r (eq. 2–4, rigid-boundary convention). Cundall's damping 0.3
// leaves an oscillation of e^-40 of the first after the 0.1 s run
// (60 periods of 2π sqrt(m / K_N)), so the tolerance is 1e-6 relative.
TEST(TriangleSurface, AFreeSurfaceRestsWhereTheContactCarriesItsWeight) {
  Scene scene;
  TriangleSurface surface = flat_square(scene.interface);
  const std::size_t i = scene.add({0.01, -0.02, -kRadius});  // touching the square from below
  scene.particles.inverse_mass[i] = 0.0;
  const double mass = 0.1;
  surface.set_vertical_freedom(VerticalFreedom{mass, -9.81, 0.3});
  StepContext context;
  context.dt = kDt;
  for (int k = 0; k < 100000; ++k) {
    scene.interact(surface, k);
    surface.advance(scene.particles, context);
  }
  const double k_n = 2.0 * kModulus * kRadius;
  ASSERT_EQ(surface.n_contacts(), 1u);
  EXPECT_NEAR(-surface.vertical_offset(), mass * 9.81 / k_n, 1e-6 * mass * 9.81 / k_n);
  EXPECT_NEAR(surface.total_force().z(), mass * 9.81, 1e-6 * mass * 9.81);
  EXPECT_NEAR(surface.net_vertical_force(), 0.0, 1e-6 * mass * 9.81);
}

TEST(TriangleSurface, CylinderBuilderFacesOutwards) {
  Scene scene;
  const TriangleSurface pipe =
      make_cylinder_surface("pipe", Vec3(1, 2, 3), Vec3(0, 0, 2), 0.5, 0.1, 8, 3, scene.interface);
  EXPECT_EQ(pipe.n_vertices(), 8u * 4u);
  EXPECT_EQ(pipe.n_triangles(), 2u * 8u * 3u);
  for (const auto& t : pipe.triangles()) {
    const Vec3 a = pipe.positions()[t[0]], b = pipe.positions()[t[1]], c = pipe.positions()[t[2]];
    const Vec3 centroid = (a + b + c) / 3.0;
    Vec3 radial = centroid - Vec3(1, 2, 3);
    radial.z() = 0.0;
    EXPECT_GT((b - a).cross(c - a).dot(radial), 0.0);
  }
}

}  // namespace
}  // namespace fdcosim::dem

namespace fdcosim::dem {
namespace {

// Energy bookkeeping with a triangle surface (energy.hpp): spheres dropped
// with random spins onto a frictional triangulated floor bounce, slide and
// come to rest. kinetic + elastic + dissipated = initial + work of gravity
// and of the surface, within 1 % of the gravity work (the coupled balance's
// tolerance, docs/stability.md;
// what remains is the O(dt²) error of the elastic term, see energy.hpp).
TEST(TriangleSurface, EnergyBalanceClosesWithAFrictionalFloor) {
  Scene scene(0.5);
  for (int k = 0; k < 40; ++k) {
    const std::size_t i = scene.add({-0.03 + 0.012 * (k % 6), -0.03 + 0.012 * ((k / 6) % 6), 0.006 + 0.011 * (k / 36) + 0.002 * (k % 3)});
    scene.particles.angular_velocity[i] = Vec3(30.0 * ((k % 5) - 2), 20.0 * ((k % 3) - 1), 0.0);
    scene.particles.velocity[i] = Vec3(0.05 * ((k % 4) - 1.5), 0.0, -0.2);
  }
  SimulationSettings settings;
  settings.threads = 1;
  settings.track_energy = true;
  Simulation simulation(std::move(scene.particles), std::move(scene.materials), settings);
  auto floor = std::make_unique<TriangleSurface>(flat_square(scene.interface, 0.06));
  TriangleSurface& surface = static_cast<TriangleSurface&>(simulation.add_boundary(std::move(floor)));
  simulation.reset_energy();
  simulation.run(static_cast<std::int64_t>(0.05 / simulation.timestep()));
  const EnergyLedger& e = simulation.energy();
  ASSERT_GT(e.gravity_work, 0.0);
  EXPECT_GT(e.friction_dissipated, 0.0);  // the spheres slid on the floor
  EXPECT_EQ(surface.n_tunnelled(), 0u);
  EXPECT_LT(std::abs(e.balance_error()), 0.01 * e.gravity_work)
      << "balance error " << e.balance_error() << " J of gravity work " << e.gravity_work << " J";
}

}  // namespace
}  // namespace fdcosim::dem
