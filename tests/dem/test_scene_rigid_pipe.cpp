// The box scenes (box_scenes.hpp, coupled.hpp) on a small box.
// Physics checked:
// - case keys are read with their ranges, unknown keys are refused;
// - a rigid pipe pulled axially through a packing under surcharge is resisted
//   by interface friction: once the contacts slide, the pull force is at most
//   tan(δ) Σ F_N (Coulomb, eq. 5, δ = 40° the interface friction of Table 2)
//   and, since most contacts slide axially, above half of it;
// - the coupled soil (pull-out participant) returns vertex forces whose sum is
//   the total force of the particles on the interface (eq. 13, round-off) and
//   the opposite of what the particles received from it (action = reaction);
// - a stand-in that settles with the bed rests on the soil under it, and the
//   saved packing is in the frame of the case's pipe axis.
#include "fdcosim/dem/scenes/coupled.hpp"
#include "fdcosim/dem/scenes/box_scenes.hpp"
#include "dem_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

namespace fdcosim::dem {
namespace {

const char* kSmallCase = R"(
[case]
name = "small"
participants = ["dem"]
[dem]
scene = "rigid_pipe"
threads = 1
[dem.soil]
psd = [[0.006, 0.0], [0.008, 100.0]]
[dem.box]
size = [0.10, 0.08, 0.08]
surcharge = 5.6e3
[dem.pipe]
radius = 0.015
centre = [0.04, 0.04]
n_around = 16
n_along = 6
[dem.packing]
porosity = 0.43              # 0.41 takes this small box 25 compaction rounds (it stops at 0.417)
deposition_friction_angle = 6.0
friction_reduction = 0.4
stage_unbalanced_threshold = 0.05
min_settle_time = 0.003
max_settle_time = 0.03
growth_time = 0.01
[dem.pull]
speed = 0.05
displacement = 0.002
)";

TEST(SceneRigidPipe, CaseKeysAreCheckedWhereRead) {
  const auto bad = casefile::CaseFile::parse("[dem]\nscene = \"rigid_pipe\"\n[dem.box]\nsurcharge = -1\n", "bad.toml");
  EXPECT_THROW(read_scene_settings(bad), casefile::CaseError);
  const auto unknown = casefile::CaseFile::parse("[dem]\nscene = \"deposition\"\nsurcharj = 1\n", "u.toml");
  EXPECT_THROW(read_scene_settings(unknown), casefile::CaseError);
  const auto outside =
      casefile::CaseFile::parse("[dem]\n[dem.box]\nsize = [1, 0.2, 0.2]\n[dem.pipe]\ncentre = [0.05, 0.1]\nradius = 0.06\n", "o.toml");
  EXPECT_THROW(read_scene_settings(outside), casefile::CaseError);
  const SceneSettings s = read_scene_settings(casefile::CaseFile::parse(kSmallCase, "small.toml"));
  EXPECT_EQ(s.scene, "rigid_pipe");
  EXPECT_DOUBLE_EQ(s.interface_friction_deg, 40.0);  // Table 2 default
  EXPECT_DOUBLE_EQ(s.servo.target_stress, 5.6e3);
}

// A key that another option makes meaningless is refused, naming that option:
// under stiffness = "rigid" the interface contact takes the grain's own
// K_N = 2 E r (material.hpp), so a particle_modulus there would be ignored;
// likewise the flexible top wall's node spacing with a rigid plate, and the
// settling stand-in's mass with a stand-in held in place. Each is accepted
// where its option gives it a meaning.
TEST(SceneRigidPipe, KeysMadeMeaninglessByAnotherOptionAreRefused) {
  const auto message_of = [](const std::string& text) {
    return testing::scene_settings_error("[dem]\nscene = \"pullout\"\n" + text);
  };
  const std::string rigid = message_of("[dem.interface]\nstiffness = \"rigid\"\nparticle_modulus = 1.5e9\n");
  EXPECT_NE(rigid.find("dem.interface.particle_modulus = 1.5e+09"), std::string::npos) << rigid;
  EXPECT_NE(rigid.find("meaningless with dem.interface.stiffness = \"rigid\""), std::string::npos) << rigid;
  EXPECT_EQ(message_of("[dem.interface]\nstiffness = \"yade_facet\"\nparticle_modulus = 1.5e9\n"), "");
  const std::string plate = message_of("[dem.box]\ntop_wall = \"rigid\"\ntop_node_spacing = 0.2\n");
  EXPECT_NE(plate.find("meaningless with dem.box.top_wall = \"rigid\""), std::string::npos) << plate;
  EXPECT_EQ(message_of("[dem.box]\ntop_wall = \"flexible\"\ntop_node_spacing = 0.2\n"), "");
  const std::string held = message_of("[dem.pipe]\npacking_motion = \"fixed\"\nmass_per_length = 3.16\n");
  EXPECT_NE(held.find("meaningless with dem.pipe.packing_motion = \"fixed\""), std::string::npos) << held;
  EXPECT_EQ(message_of("[dem.pipe]\npacking_motion = \"settles\"\nmass_per_length = 3.16\n"), "");
}

TEST(SceneRigidPipe, PullIsBoundedByInterfaceFriction) {
  const SceneSettings s = read_scene_settings(casefile::CaseFile::parse(kSmallCase, "small.toml"));
  const auto out = std::filesystem::temp_directory_path() / ("fdcosim_test_scene_" + std::to_string(::getpid()));
  SceneModel model = generate_scene_packing(s, out, [](const std::string&) {});
  EXPECT_TRUE(std::filesystem::exists(out / "packing.h5"));
  // A dense packing (test_packing_generation checks the 0.41 target itself;
  // here the settles are cut short to keep the test fast).
  EXPECT_LT(model.box->porosity(*model.simulation), 0.45);
  TriangleSurface& pipe = *model.box->pipe();
  pipe.set_vertices(pipe.positions(), std::vector<Vec3>(pipe.n_vertices(), Vec3(s.pull_speed, 0, 0)));
  pipe.set_advance_with_velocities(true);
  const auto n_steps = std::int64_t(s.pull_displacement / s.pull_speed / model.simulation->timestep());
  double pull_sum = 0.0, normal_sum = 0.0;
  for (std::int64_t n = 0; n < n_steps; ++n) {
    model.simulation->step();
    if (n < n_steps / 2) continue;  // let the contacts reach sliding
    pull_sum += -pipe.total_force().x();
    for (const SurfaceContact& c : pipe.contacts()) normal_sum += c.normal_force;
  }
  ASSERT_GT(normal_sum, 0.0);
  const double ratio = pull_sum / normal_sum;
  EXPECT_LE(ratio, std::tan(40.0 * M_PI / 180.0) * (1.0 + 1e-9));
  EXPECT_GT(ratio, 0.5 * std::tan(40.0 * M_PI / 180.0));
  EXPECT_EQ(pipe.n_tunnelled(), 0u);
  std::filesystem::remove_all(out);
}

// A stand-in for the pipe that settles with the bed (packing_motion =
// "settles") ends resting on the soil below it: the grains under its axis
// carry it, its net vertical force (soil + weight) is within 5 % of the
// soil's vertical force on it (the bed's own settle stops at an unbalanced
// ratio of 1 %; the pipe, 300 times a grain's mass, is slower to settle), and
// the saved packing is in the frame of the case's pipe axis: the grains touch
// the case's cylinder (gap within 5 % of the smallest grain's radius, beyond
// the facets' sag) and none cuts into it deeper than that.
TEST(SceneRigidPipe, ASettlingStandInRestsOnTheSoilAndIsSavedAtTheCaseAxis) {
  std::string settling = kSmallCase;
  settling.replace(settling.find("n_along = 6\n"), 12, "n_along = 6\npacking_motion = \"settles\"\nmass_per_length = 1.0\n");
  const SceneSettings s = read_scene_settings(casefile::CaseFile::parse(settling, "settling.toml"));
  ASSERT_TRUE(s.pipe_settles);
  const auto out = std::filesystem::temp_directory_path() / ("fdcosim_test_settle_" + std::to_string(::getpid()));
  SceneModel model = generate_scene_packing(s, out, [](const std::string&) {});
  const TriangleSurface& pipe = *model.box->pipe();
  EXPECT_LT(pipe.vertical_offset(), 0.0);  // it went down with the bed
  double carried_from_below = 0.0;
  for (const SurfaceContact& c : pipe.contacts())
    if (c.normal.z() < -0.5) carried_from_below += c.normal_force;
  EXPECT_GT(carried_from_below, 0.0);
  const double soil_load = std::abs(pipe.total_force().z());
  ASSERT_GT(soil_load, 0.0);
  EXPECT_LT(std::abs(pipe.net_vertical_force()), 0.05 * soil_load)
      << "net " << pipe.net_vertical_force() << " N of " << soil_load << " N";

  const Packing saved = read_packing(out / "packing.h5");
  double smallest_gap = INFINITY, smallest_radius = INFINITY;
  for (std::size_t i = 0; i < saved.size(); ++i) {
    const auto& x = saved.positions[i];
    const double across = std::hypot(x[1] - s.pipe_centre[0], x[2] - s.pipe_centre[1]);
    smallest_gap = std::min(smallest_gap, across - s.pipe_radius - saved.radii[i]);
    smallest_radius = std::min(smallest_radius, saved.radii[i]);
  }
  // The facets are chords: a grain touching the middle of one is inside the
  // true cylinder by the sag R (1 − cos(π / n_around)).
  const double sag = s.pipe_radius * (1.0 - std::cos(M_PI / double(s.pipe_n_around)));
  EXPECT_GT(smallest_gap, -sag - 0.05 * smallest_radius);
  EXPECT_LT(smallest_gap, 0.05 * smallest_radius);
  std::filesystem::remove_all(out);
}

/// A surface as the START message carries it: 3T vertex indices, 3V coordinates.
std::pair<std::vector<std::int64_t>, std::vector<double>> flattened(const TriangleSurface& surface) {
  std::vector<std::int64_t> triangles;
  for (const auto& t : surface.triangles()) triangles.insert(triangles.end(), t.begin(), t.end());
  std::vector<double> xyz;
  for (const Vec3& x : surface.positions()) xyz.insert(xyz.end(), {x.x(), x.y(), x.z()});
  return {triangles, xyz};
}

// A grain whose centre starts inside the pipe would be pushed out through the
// surface at once, or trapped inside: the coupled soil refuses it when the
// interface arrives, naming the grain and where it is (degenerate geometry).
TEST(SceneRigidPipe, AGrainInsideThePipeIsRefusedNamingIt) {
  SceneSettings s = read_scene_settings(casefile::CaseFile::parse(kSmallCase, "small.toml"));
  Packing packing;
  const double y = s.pipe_centre[0], z = s.pipe_centre[1];
  const double x = 0.5 * (s.box.lower[0] + s.box.upper[0]);
  packing.add({x, y + 0.5 * s.pipe_radius, z}, 0.002);   // centre inside the pipe
  packing.add({x, y, z + s.pipe_radius + 0.01}, 0.002);  // outside, touching nothing
  CoupledSoil soil(s, packing);
  const TriangleSurface cylinder = make_cylinder_surface("c", s.pipe_region().start, Vec3::UnitX(),
                                                         s.pipe_region().length, s.pipe_radius, 16, 6, 0);
  const auto [triangles, xyz] = flattened(cylinder);
  try {
    soil.attach_interface(triangles, xyz);
    FAIL() << "a grain inside the pipe was accepted";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("centre inside the pipe"), std::string::npos) << message;
    EXPECT_NE(message.find("grain 0 at ("), std::string::npos) << message;
  }
}

TEST(SceneRigidPipe, CoupledSoilReturnsTheInterfaceForcesByVertex) {
  SceneSettings s = read_scene_settings(casefile::CaseFile::parse(kSmallCase, "small.toml"));
  // The cloud below is at its final radii before any growth, so its grains
  // overlap by up to half a radius: the pull's overlap guard would stop the
  // first step (rightly); this test checks the force bookkeeping only.
  s.overlap_limit = 0.0;
  // Spheres resting around a pipe region (no rigid pipe: the interface stands in).
  CloudSettings cloud;
  cloud.box = s.box;
  cloud.pipe = s.pipe_region();
  cloud.porosity = 0.6;
  Packing packing = make_cloud(ParticleSizeDistribution(s.psd), cloud);
  // The interface a little outside the stand-in's radius, so that some
  // spheres touch it, but inside every sphere's centre (a centre inside the
  // pipe is refused).
  CoupledSoil soil(s, packing);
  double nearest = INFINITY;
  for (const auto& p : packing.positions)
    nearest = std::min(nearest, std::hypot(p[1] - s.pipe_centre[0], p[2] - s.pipe_centre[1]));
  const double interface_radius = std::min(s.pipe_radius + 0.004, 0.99 * nearest);
  const TriangleSurface cylinder = make_cylinder_surface("c", s.pipe_region().start, Vec3::UnitX(),
                                                         s.pipe_region().length, interface_radius, 16, 6, 0);
  const auto [triangles, xyz] = flattened(cylinder);
  soil.attach_interface(triangles, xyz);
  const std::vector<double> velocities(xyz.size(), 0.0);
  for (int n = 0; n < 5; ++n) soil.step(xyz.data(), velocities.data());
  const std::vector<double>& forces = soil.step(xyz.data(), velocities.data());
  ASSERT_EQ(forces.size(), xyz.size());
  ASSERT_GT(soil.interface().n_contacts(), 0u);
  Vec3 sum = Vec3::Zero();
  for (std::size_t v = 0; v < forces.size() / 3; ++v) sum += Vec3(forces[3 * v], forces[3 * v + 1], forces[3 * v + 2]);
  const Vec3 total = soil.interface().total_force();
  EXPECT_NEAR((sum - total).norm(), 0.0, 1e-12 * total.norm());
}

// The grains of a packing settle on its stand-in pipe's flat facets. An FE
// surface with more vertices around (27-node elements, fe.degree = 2, put a
// node at each facet's middle on the circle) stands out of those chords by
// the sag R (1 − cos(π / n)) and the grains would start deep in it: refused,
// naming both counts and the key that fixes it. The same count is accepted.
TEST(SceneRigidPipe, AnInterfaceWithOtherVerticesAroundThanTheStandInIsRefused) {
  const SceneSettings s = read_scene_settings(casefile::CaseFile::parse(kSmallCase, "small.toml"));
  ASSERT_EQ(s.pipe_n_around, 16u);
  Packing packing;
  packing.add({0.5 * (s.box.lower[0] + s.box.upper[0]), s.pipe_centre[0], s.pipe_centre[1] + s.pipe_radius + 0.01},
              0.002);
  for (const std::size_t around : {32u, 16u}) {
    CoupledSoil soil(s, packing);
    const TriangleSurface cylinder = make_cylinder_surface("c", s.pipe_region().start, Vec3::UnitX(),
                                                           s.pipe_region().length, s.pipe_radius, around, 6, 0);
    const auto [triangles, xyz] = flattened(cylinder);
    if (around == 16u) {
      EXPECT_NO_THROW(soil.attach_interface(triangles, xyz));
      continue;
    }
    try {
      soil.attach_interface(triangles, xyz);
      FAIL() << "an interface of 32 vertices around on a stand-in of 16 facets was accepted";
    } catch (const std::invalid_argument& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("32 vertices around"), std::string::npos) << message;
      EXPECT_NE(message.find("[dem.pipe] n_around = 16"), std::string::npos) << message;
      EXPECT_NE(message.find("set [dem.pipe] n_around = 32"), std::string::npos) << message;
    }
  }
}

}  // namespace
}  // namespace fdcosim::dem
