// Restart files (state_io.hpp). Physics/numerics checked: a run restarted
// from a saved state continues bitwise identically to the run that saved it
// (same thread count), through deposition under gravity with frictional and
// rolling contacts, a servo-controlled top wall and a moving triangulated
// pipe, i.e. with every kind of history the DEM carries, and with the top
// wall a flexible membrane (wall_membrane.hpp), whose nodes are state too. Tolerance: none
// (exact equality of every coordinate and velocity). Also: repeated runs are
// identical, the largest overlap seen carries across a restart, and a state
// does not load into a scene with other boundaries.
#include "fdcosim/dem/scenes/box_scene.hpp"
#include "fdcosim/dem/scenes/packing.hpp"
#include "fdcosim/dem/io/state_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <random>

namespace fdcosim::dem {
namespace {

struct SceneRun {
  std::unique_ptr<Simulation> simulation;
  std::unique_ptr<BoxScene> scene;
};

// A small scene: 300 spheres falling into a box whose top wall holds 5.6 kPa,
// around a pipe pulled along x at 5 cm/s.
SceneRun make_run(int threads, double top_node_spacing = 0.0) {
  MaterialTable materials;
  PairProperties soil_pair;  // Table 2, rolling on
  const std::uint16_t soil = materials.add({"soil", 150e6, 2720.0}, soil_pair);
  PairProperties wall_pair = soil_pair;
  wall_pair.friction_angle = 0.0;
  wall_pair.rolling = false;
  const std::uint16_t wall = materials.add({"wall", 150e6, 2720.0}, wall_pair);
  materials.set_pair(soil, wall, wall_pair);
  PairProperties interface_pair = soil_pair;
  interface_pair.friction_angle = 0.6981317007977318;  // 40°, Table 2
  interface_pair.rolling = false;
  const std::uint16_t interface = materials.add({"interface", 150e6, 2720.0}, interface_pair);
  materials.set_pair(soil, interface, interface_pair);

  CloudSettings cloud;
  cloud.box = Box{{0, 0, 0}, {0.08, 0.06, 0.08}};
  cloud.porosity = 0.5;
  cloud.radius_scale = 0.85;
  cloud.pipe = CylinderRegion{Vec3(0, 0.03, 0.03), Vec3::UnitX(), 0.08, 0.012};
  cloud.seed = 9;
  Packing packing = make_cloud(ParticleSizeDistribution({{7e-3, 0.0}, {10e-3, 100.0}}), cloud);
  for (double& r : packing.radii) r *= cloud.radius_scale;
  ParticleStore particles;
  add_packing(particles, packing, soil, materials);
  // Random initial velocities (fixed seed): collisions everywhere from the start.
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> speed(-0.8, 0.8);
  for (Vec3& v : particles.velocity) v = Vec3(speed(random), speed(random), speed(random));
  SimulationSettings settings;
  settings.threads = threads;
  settings.track_energy = true;
  SceneRun run;
  run.simulation = std::make_unique<Simulation>(std::move(particles), std::move(materials), settings);
  BoxSceneSettings box;
  box.box = cloud.box;
  box.wall_material = wall;
  StressServoSettings servo;
  servo.max_speed = 0.3;
  box.servo_top = servo;
  box.top_node_spacing = top_node_spacing;
  box.pipe = PipeSurfaceSettings{*cloud.pipe, 12, 4, interface, std::nullopt};
  run.scene = std::make_unique<BoxScene>(*run.simulation, box);
  TriangleSurface& pipe = *run.scene->pipe();
  pipe.set_vertices(pipe.positions(), std::vector<Vec3>(pipe.n_vertices(), Vec3(0.05, 0, 0)));
  pipe.set_advance_with_velocities(true);
  return run;
}

void expect_identical(const Simulation& a, const Simulation& b) {
  const ParticleStore& p = a.particles();
  const ParticleStore& q = b.particles();
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.id[i], q.id[i]) << "slot " << i;
    ASSERT_EQ(p.position[i], q.position[i]) << "particle " << p.id[i];
    ASSERT_EQ(p.velocity[i], q.velocity[i]) << "particle " << p.id[i];
    ASSERT_EQ(p.angular_velocity[i], q.angular_velocity[i]) << "particle " << p.id[i];
  }
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.step_index(), b.step_index());
  EXPECT_EQ(a.energy().balance_error(), b.energy().balance_error());
}

class IoState : public ::testing::TestWithParam<int> {};

void expect_restart_identical(int threads, double top_node_spacing, int steps_before_save) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("fdcosim_test_state_" + std::to_string(::getpid()) + ".h5");
  SceneRun original = make_run(threads, top_node_spacing);
  // Run until spheres touch each other and the pipe, so every kind of
  // history is in the saved state.
  original.simulation->run(steps_before_save);
  for (int k = 0; k < 5000 && (original.scene->pipe()->n_contacts() == 0 ||
                               original.simulation->n_pair_contacts() < 4);
       ++k) {
    original.simulation->step();
  }
  ASSERT_GE(original.simulation->n_pair_contacts(), 4u);
  ASSERT_GT(original.scene->pipe()->n_contacts(), 0u);
  save_state(*original.simulation, path);
  original.simulation->run(600);

  SceneRun restarted = make_run(threads, top_node_spacing);
  load_state(*restarted.simulation, path);
  restarted.simulation->run(600);
  expect_identical(*original.simulation, *restarted.simulation);
  EXPECT_EQ(original.scene->top().point(), restarted.scene->top().point());
  EXPECT_EQ(original.scene->pipe()->total_force(), restarted.scene->pipe()->total_force());
  if (top_node_spacing > 0.0) {
    ASSERT_NE(restarted.scene->top().membrane(), nullptr);
    EXPECT_EQ(original.scene->top().membrane()->offsets(), restarted.scene->top().membrane()->offsets());
    EXPECT_EQ(original.scene->top().membrane()->speeds(), restarted.scene->top().membrane()->speeds());
  }
  std::filesystem::remove(path);
}

// Saved at several instants: a pair that separates in the first step after
// the load must end its history and release its energy as in the run that
// saved (after 1300 steps one does; that once went unnoticed).
TEST_P(IoState, RestartContinuesBitwiseIdentically) {
  for (const int steps : {1000, 1300, 1700}) expect_restart_identical(GetParam(), 0.0, steps);
}

TEST_P(IoState, RestartWithAFlexibleTopContinuesBitwiseIdentically) {
  for (const int steps : {1000, 1300}) expect_restart_identical(GetParam(), 0.04, steps);
}

TEST_P(IoState, RepeatedRunsAreIdentical) {
  SceneRun first = make_run(GetParam());
  SceneRun second = make_run(GetParam());
  first.simulation->run(1000);
  second.simulation->run(1000);
  expect_identical(*first.simulation, *second.simulation);
}

INSTANTIATE_TEST_SUITE_P(Threads, IoState, ::testing::Values(1, 2));

// The guards' records are state too: a restarted run keeps the largest
// overlap seen so far, and measures it at its first step as the saving run
// does at the neighbour rebuild its save asked for. Two grains pressed into
// each other (no gravity, no damping), their overlap growing at every step:
// the record after the first step past the save is that step's, in both.
// Tolerance: none (the same numbers from the same arrays).
TEST(IoStateMonitors, TheLargestOverlapSeenContinuesAcrossARestart) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("fdcosim_test_state_overlap_" + std::to_string(::getpid()) + ".h5");
  const auto make = [] {
    MaterialTable materials;
    materials.add({"soil", 150e6, 2720.0});
    ParticleStore particles;
    particles.add_sphere(Vec3(0.0, 0.0, 0.0), 0.01, 0, materials);
    particles.add_sphere(Vec3(0.02 - 1e-9, 0.0, 0.0), 0.01, 0, materials);
    particles.velocity = {Vec3(0.5, 0, 0), Vec3(-0.5, 0, 0)};
    SimulationSettings settings;
    settings.threads = 1;
    settings.timestep = 1e-6;  // the overlap grows for some 60 steps
    settings.integrator.gravity = Vec3::Zero();
    settings.integrator.local_damping = 0.0;
    auto simulation = std::make_unique<Simulation>(std::move(particles), std::move(materials), settings);
    simulation->set_overlap_warning(1e-9, nullptr);
    return simulation;
  };
  auto original = make();
  original->run(5);
  save_state(*original, path);
  original->step();
  auto restarted = make();
  load_state(*restarted, path);
  restarted->step();
  const Simulation::OverlapRecord& a = original->largest_overlap_seen();
  const Simulation::OverlapRecord& b = restarted->largest_overlap_seen();
  EXPECT_EQ(a.step, 5);  // the save's rebuild measured it
  EXPECT_EQ(b.step, a.step);
  EXPECT_EQ(b.overlap.ratio, a.overlap.ratio);
  EXPECT_EQ(b.time, a.time);
  std::filesystem::remove(path);
}

TEST(IoStateErrors, RefusesASceneWithOtherBoundaries) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("fdcosim_test_state_bad_" + std::to_string(::getpid()) + ".h5");
  SceneRun run = make_run(1);
  run.simulation->run(10);
  save_state(*run.simulation, path);
  MaterialTable materials;
  materials.add({"soil", 150e6, 2720.0});
  ParticleStore particles;
  particles.add_sphere(Vec3::Zero(), 0.01, 0, materials);
  Simulation other(std::move(particles), std::move(materials), SimulationSettings{});
  EXPECT_THROW(load_state(other, path), StateFileError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace fdcosim::dem
