// The servo-controlled wall (servo_control.hpp, servo_wall.hpp).
// Physics checked:
// - the control law removes a fixed fraction of the force error per step
//   against a linear spring softer than the wall's contact stiffness, without
//   overshoot (the stability argument of servo_control.hpp);
// - on a small packing of the paper's particles (E = 150 MPa, Table 2)
//   deposited under gravity, the top wall holds the 5.6 kPa surcharge
//   within 2 % at equilibrium (a tenth of the surcharge's own uncertainty,
//   the 16 kN/m³ of Table 2 over 0.35 m, is ~1 %; the residual comes from
//   the packing's remaining vibration, averaged over 2000 steps);
// - stress-controlled side walls hold their stress (the test below).
#include "fdcosim/dem/scenes/box_scene.hpp"
#include "fdcosim/dem/scenes/packing.hpp"
#include "fdcosim/dem/engine/servo_control.hpp"
#include "fdcosim/dem/engine/servo_wall.hpp"
#include "fdcosim/dem/engine/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace fdcosim::dem {
namespace {

TEST(ServoWall, ControlLawConvergesWithoutOvershootOnASofterSpring) {
  // A wall pressing on a spring of stiffness k_sys = k_wall / 3 (the contact
  // springs in series with a softer packing): e_{n+1} = (1 − gain/3) e_n.
  StressServoSettings settings;
  settings.target_stress = 5.6e3;
  settings.gain = 0.3;
  settings.max_speed = 1e3;
  const double area = 0.25, k_wall = 3e7, k_sys = k_wall / 3.0, dt = 1e-5;
  double position = 0.0;  // compression of the spring
  const double target_force = settings.target_stress * area;
  double previous_error = target_force;
  for (int step = 0; step < 200; ++step) {
    const double force = k_sys * position;
    const double error = target_force - force;
    EXPECT_GE(error, 0.0) << "overshoot at step " << step;
    if (step > 0) {
      EXPECT_LE(error, previous_error * (1.0 - settings.gain / 3.0) + 1e-9) << "step " << step;
    }
    previous_error = error;
    position += dt * servo_wall_speed(settings, force, area, k_wall, dt);
  }
  EXPECT_LT(previous_error / target_force, 1e-8);
  // No contact yet: approach at the capped speed; too much force: back off.
  EXPECT_EQ(servo_wall_speed(settings, 0.0, area, 0.0, dt), settings.max_speed);
  EXPECT_EQ(servo_wall_speed(settings, 2 * target_force, area, 0.0, dt), -settings.max_speed);
}

/// A few hundred of the paper's particles (E = 150 MPa, Table 2) deposited
/// under gravity in a 6 x 6 x 10 cm box with a servo top wall at 5.6 kPa.
struct SmallServoBox {
  explicit SmallServoBox(bool stress_controlled_sides, bool stress_controlled_front = false) {
    MaterialTable materials;
    PairProperties soil_pair;  // paper Table 2: α 0.7, μ 45°, β_r 0.15, η_r 1
    const std::uint16_t soil = materials.add({"soil", 150e6, 2720.0}, soil_pair);
    PairProperties wall_pair = soil_pair;
    wall_pair.friction_angle = 0.0;  // frictionless walls (paper §3.3)
    wall_pair.rolling = false;
    const std::uint16_t wall = materials.add({"wall", 150e6, 2720.0}, wall_pair);
    materials.set_pair(soil, wall, wall_pair);

    CloudSettings cloud;
    cloud.box = Box{{0, 0, 0}, {0.06, 0.06, 0.10}};
    cloud.porosity = 0.55;  // loose: the servo compacts it
    cloud.radius_scale = 0.8;
    cloud.seed = 4;
    Packing scaled = make_cloud(ParticleSizeDistribution({{8e-3, 0.0}, {12e-3, 100.0}}), cloud);
    // The cloud is non-overlapping at the scaled radii: deposit those.
    for (double& r : scaled.radii) r *= cloud.radius_scale;
    ParticleStore particles;
    add_packing(particles, scaled, soil, materials);

    SimulationSettings settings;
    settings.threads = 1;  // a few hundred particles: one thread is fastest
    simulation = std::make_unique<Simulation>(std::move(particles), std::move(materials), settings);
    servo.target_stress = 5.6e3;
    servo.max_speed = 0.5;
    BoxSceneSettings box;
    box.box = cloud.box;
    box.wall_material = wall;
    box.servo_top = servo;
    box.stress_controlled_sides = stress_controlled_sides;
    box.stress_controlled_front = stress_controlled_front;
    box.side_servo = servo;
    scene = std::make_unique<BoxScene>(*simulation, box);
  }
  /// Mean of `measure()` over n steps.
  template <class Measure>
  double mean_over(int n, Measure measure) {
    double sum = 0.0;
    for (int k = 0; k < n; ++k) {
      simulation->step();
      sum += measure();
    }
    return sum / n;
  }
  void run_for(double seconds) { simulation->run(static_cast<std::int64_t>(seconds / simulation->timestep())); }

  StressServoSettings servo;
  std::unique_ptr<Simulation> simulation;
  std::unique_ptr<BoxScene> scene;
};

TEST(ServoWall, HoldsTheSurchargeOnASmallPackingWithinTwoPercent) {
  SmallServoBox box(false);
  box.run_for(0.16);  // deposition and compaction
  BoxScene& scene = *box.scene;
  const double mean = box.mean_over(2000, [&] { return scene.top_stress(); });
  EXPECT_NEAR(mean / box.servo.target_stress, 1.0, 0.02) << "mean top stress " << mean << " Pa";
  EXPECT_NEAR(scene.top_stress() / box.servo.target_stress, 1.0, 0.02);
  EXPECT_GE(scene.top().n_contacts(), 3u);
  // The bottom carries the surcharge plus the weight of the packing.
  const double weight_stress = solid_volume(box.simulation->particles()) * 2720.0 * 9.81 / (0.06 * 0.06);
  EXPECT_NEAR(scene.bottom_stress() / (box.servo.target_stress + weight_stress), 1.0, 0.05);
}

// [dem.pull] side_walls = "stress": once told, the side walls hold the stress
// they carry instead of their position, as the force it makes on their area
// at that moment (the top moving down by a few mm shrinks the contact area
// of this 6 cm box by some 6 %; in the pull-out cases by 0.2 %). Doubling the
// surcharge then leaves their force where it was (within 5 %: the servo
// follows a packing that is being recompressed; the top wall's 2 % is for a
// packing at rest) and moves them outwards, where fixed sides see their
// stress rise by K x 5.6 kPa (K of order 0.3-0.5 here: well beyond 5 %).
TEST(ServoWall, StressControlledSidesHoldTheirStressWhenTheSurchargeDoubles) {
  for (const bool stress_controlled : {true, false}) {
    SmallServoBox box(stress_controlled);
    box.run_for(0.16);
    BoxScene& scene = *box.scene;
    auto mean_sides = [&] { return 0.5 * (scene.wall(3).normal_force() + scene.wall(4).normal_force()); };
    const double before = box.mean_over(500, mean_sides);
    ASSERT_GT(before, 500.0 * 0.06 * 0.06) << "the side walls carry no stress to hold";
    if (stress_controlled) {
      const auto targets = scene.hold_side_stresses();
      EXPECT_GT(targets[0], 0.0);
    } else {
      EXPECT_THROW(scene.hold_side_stresses(), std::logic_error);
    }
    StressServoSettings doubled = box.servo;
    doubled.target_stress = 2.0 * box.servo.target_stress;
    scene.servo_top()->control_stress(doubled);
    box.run_for(0.1);
    const double after = box.mean_over(2000, mean_sides);
    if (stress_controlled) {
      EXPECT_NEAR(after / before, 1.0, 0.05) << before << " N -> " << after << " N";
      EXPECT_LT(scene.wall(3).point().y(), 0.0) << "the y- wall did not move out";
      EXPECT_GT(scene.wall(4).point().y(), 0.06) << "the y+ wall did not move out";
    } else {
      EXPECT_GT(after / before, 1.05) << before << " N -> " << after << " N with fixed sides";
    }
  }
}

}  // namespace
}  // namespace fdcosim::dem

namespace fdcosim::dem {
namespace {

// [dem.pull] front_wall = "stress": the front wall (x+) holds the stress it
// carries once told, as the sides do (the test above, its tolerance and its
// reason): doubling the surcharge leaves its force within 5 % of the one it
// holds and moves it out; fixed, it refuses to hold. The held stress is the
// one the wall carries at that step, which one wall's contacts make scatter
// by some 20 % about its mean (the sides above average two walls).
TEST(ServoWall, AStressControlledFrontWallHoldsItsStressWhenTheSurchargeDoubles) {
  SmallServoBox box(false, true);
  box.run_for(0.16);
  BoxScene& scene = *box.scene;
  EXPECT_THROW(scene.hold_side_stresses(), std::logic_error);
  const double before = box.mean_over(500, [&] { return scene.front_stress(); });
  ASSERT_GT(before, 500.0) << "the front wall carries no stress to hold";
  const double target = scene.hold_front_stress();
  const double held_force = target * scene.end_area();
  EXPECT_NEAR(target / before, 1.0, 0.25) << "the held stress is not the one the wall carried";
  StressServoSettings doubled = box.servo;
  doubled.target_stress = 2.0 * box.servo.target_stress;
  scene.servo_top()->control_stress(doubled);
  box.run_for(0.1);
  const double after = box.mean_over(2000, [&] { return scene.wall(2).normal_force(); });
  EXPECT_NEAR(after / held_force, 1.0, 0.05) << "held " << held_force << " N, carries " << after << " N";
  EXPECT_GT(scene.wall(2).point().x(), 0.06) << "the front wall did not move out";
  SmallServoBox fixed(false, false);
  EXPECT_THROW(fixed.scene->hold_front_stress(), std::logic_error);
}

}  // namespace
}  // namespace fdcosim::dem
