// The flexible top wall (wall_membrane.hpp, [dem.box] top_wall = "flexible").
// Physics checked:
// - the bilinear node weights are a partition of unity that reproduces
//   linear fields, so a contact's force returned to the nodes keeps its sum
//   and its moment (as eq. 13 does for the interface), and the node areas
//   sum to the wall's: exact up to rounding (1e-12);
// - on two stacks of spheres of unequal height under one top wall, the
//   membrane comes down on both and each stack carries the surcharge over its
//   own half of the wall (within 2 %, the servo wall's criterion,
//   test_servo_wall.cpp),
//   while a rigid plate rests on the taller stack alone and puts all of the
//   surcharge on it. The bottom carries weight + surcharge in both (1 %: the
//   stacks are at rest; the residual is the damped vibration).
#include "fdcosim/dem/scenes/box_scene.hpp"
#include "fdcosim/dem/engine/servo_wall.hpp"
#include "fdcosim/dem/engine/simulation.hpp"
#include "fdcosim/dem/engine/wall_membrane.hpp"
#include "dem_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

namespace fdcosim::dem {
namespace {

TEST(WallMembrane, WeightsAreAPartitionOfUnityThatKeepsForceAndMoment) {
  const WallMembrane membrane({0.0, 0.0}, {3.8, 0.5}, 0.25);
  EXPECT_EQ(membrane.n_cells()[0], 15u);
  EXPECT_EQ(membrane.n_cells()[1], 2u);
  double area = 0.0;
  for (std::size_t k = 0; k < membrane.n_nodes(); ++k) area += membrane.area_fraction(k);
  EXPECT_NEAR(area, 1.0, 1e-12);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(0.0, 3.8), v(0.0, 0.5);
  for (int sample = 0; sample < 100; ++sample) {
    const double x = u(random), y = v(random);
    const WallMembrane::Weights w = membrane.weights(x, y);
    double sum = 0.0, moment_x = 0.0, moment_y = 0.0;
    for (int c = 0; c < 4; ++c) {
      EXPECT_GE(w.weight[c], 0.0);
      sum += w.weight[c];
      moment_x += w.weight[c] * membrane.node_position(w.node[c])[0];
      moment_y += w.weight[c] * membrane.node_position(w.node[c])[1];
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_NEAR(moment_x, x, 1e-12);
    EXPECT_NEAR(moment_y, y, 1e-12);
  }
  // Outside the grid: the nearest edge, still a partition of unity.
  const WallMembrane::Weights w = membrane.weights(4.0, -0.1);
  EXPECT_NEAR(w.weight[0] + w.weight[1] + w.weight[2] + w.weight[3], 1.0, 1e-12);
}

TEST(WallMembrane, AdvanceKeepsTheMeanInThePlane) {
  WallMembrane membrane({0.0, 0.0}, {1.0, 1.0}, 0.5);
  for (std::size_t k = 0; k < membrane.n_nodes(); ++k) membrane.set_speed(k, double(k));
  const double mean = membrane.advance(1e-3);
  double expected = 0.0, residual = 0.0;
  for (std::size_t k = 0; k < membrane.n_nodes(); ++k) {
    expected += membrane.area_fraction(k) * 1e-3 * double(k);
    residual += membrane.area_fraction(k) * membrane.offsets()[k];
  }
  EXPECT_NEAR(mean, expected, 1e-15);
  EXPECT_NEAR(residual, 0.0, 1e-15);
  // A node's motion is the plane's shift plus its offset change.
  EXPECT_NEAR(membrane.max_node_motion(mean), 1e-3 * double(membrane.n_nodes() - 1), 1e-15);
}

/// Two stacks of 10 mm spheres of the paper's material (E = 150 MPa,
/// Table 2) in a 12 x 2 x 6 cm box (a hair more): four layers on x ∈ [0, 4] cm, three on
/// x ∈ [8, 12] cm, columns apart by a hair so that every contact is
/// vertical; a servo top wall at 5.6 kPa, nodes 4 cm apart (one cell over
/// the gap between the stacks).
struct TwoStacks {
  static constexpr double radius = 0.005, target = 5.6e3;
  static constexpr double pitch = 2.0 * radius * 1.001;  // no sideways contact
  static constexpr double gap = 1e-4;                     // nor one with a side wall
  static constexpr double length = 0.08 + 4.0 * pitch + gap, width = 2.0 * pitch + gap;
  static constexpr double area = length * width;

  explicit TwoStacks(bool flexible) {
    PairProperties soil_pair, wall_pair;  // Table 2; frictionless walls (paper §3.3)
    wall_pair.friction_angle = 0.0;
    wall_pair.rolling = false;
    MaterialTable materials = testing::soil_and_wall(soil_pair, wall_pair);
    const std::uint16_t soil = 0, wall = 1;
    ParticleStore particles;
    for (int side = 0; side < 2; ++side)
      for (int column = 0; column < 4; ++column)
        for (int row = 0; row < 2; ++row)
          for (int layer = 0; layer < (side == 0 ? 4 : 3); ++layer) {
            const Vec3 centre(side * 0.08 + radius + pitch * column, radius + pitch * row,
                              radius + 2.0 * radius * layer);
            particles.add_sphere(centre, radius, soil, materials);
          }
    SimulationSettings settings;
    settings.threads = 1;
    simulation = std::make_unique<Simulation>(std::move(particles), std::move(materials), settings);
    BoxSceneSettings box;
    box.box = Box{{0, 0, 0}, {length, width, 0.06}};
    box.wall_material = wall;
    StressServoSettings servo;
    servo.target_stress = target;
    servo.max_speed = 0.5;
    box.servo_top = servo;
    box.top_node_spacing = flexible ? 0.04 : 0.0;
    scene = std::make_unique<BoxScene>(*simulation, box);
  }
  double weight() const {
    const double mass = 2720.0 * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
    return double(simulation->particles().size()) * mass * 9.81;
  }
  void run_for(double seconds) { simulation->run(static_cast<std::int64_t>(seconds / simulation->timestep())); }

  std::unique_ptr<Simulation> simulation;
  std::unique_ptr<BoxScene> scene;
};

TEST(FlexibleTopWall, EachStackCarriesTheSurchargeOverItsOwnHalf) {
  TwoStacks stacks(true);
  stacks.run_for(0.3);
  const WallMembrane& membrane = *stacks.scene->top().membrane();
  double left = 0.0, right = 0.0, bottom = 0.0;
  const int n = 500;
  for (int k = 0; k < n; ++k) {
    stacks.simulation->step();
    for (std::size_t node = 0; node < membrane.n_nodes(); ++node) {
      (membrane.node_position(node)[0] < 0.06 ? left : right) += membrane.node_force(node) / n;
    }
    bottom += stacks.scene->bottom().normal_force() / n;
  }
  const double half = 0.5 * TwoStacks::target * TwoStacks::area;
  EXPECT_NEAR(left / half, 1.0, 0.02) << left << " N on the tall stack";
  EXPECT_NEAR(right / half, 1.0, 0.02) << right << " N on the short stack";
  EXPECT_EQ(stacks.scene->top().n_contacts(), 16u) << "the membrane touches every column";
  EXPECT_NEAR(bottom / (stacks.weight() + 2.0 * half), 1.0, 0.01);
  // The surface sits on each stack: 4 and 3 layers of 10 mm spheres.
  const double plane = stacks.scene->top().point().z();
  const double over_left = plane - membrane.offset_at(membrane.weights(0.02, 0.01));
  const double over_right = plane - membrane.offset_at(membrane.weights(0.10, 0.01));
  EXPECT_NEAR(over_left, 0.040, 1e-4);
  EXPECT_NEAR(over_right, 0.030, 1e-4);
}

TEST(FlexibleTopWall, ARigidPlateRestsOnTheTallStackAlone) {
  TwoStacks stacks(false);
  stacks.run_for(0.3);
  EXPECT_EQ(stacks.scene->top().membrane(), nullptr);
  EXPECT_EQ(stacks.scene->top().n_contacts(), 8u) << "only the tall stack's columns";
  EXPECT_NEAR(stacks.scene->top().point().z(), 0.040, 1e-4);
  EXPECT_NEAR(stacks.scene->top_stress() / TwoStacks::target, 1.0, 0.02);
}

}  // namespace
}  // namespace fdcosim::dem
