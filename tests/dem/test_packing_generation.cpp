// Staged packing generation (packing_generator.hpp) on a small box of the
// paper's particles (Table 2) under the 5.6 kPa surcharge. Physics checked:
// - the porosity ends at the target 0.41 within ± 0.005 (the scatter of a
//   laboratory sample's porosity; the compaction rounds approach it from
//   above in steps of a few thousandths);
// - the sieve curve of the packing is the one asked for (the radii are not
//   changed by the stages; 1.5 percentage points is the sampling tolerance,
//   see test_packing_size_distribution.cpp);
// - the packing is left at gravity + surcharge stresses, not at locked-in
//   MPa stresses: the top wall carries the surcharge within 2 %, the bottom
//   wall the surcharge plus the weight within 5 % (side-wall friction is
//   zero, so only the dynamics' residual remains), and the mean contact
//   stress lies between the top and bottom stresses' orders (0.3–2 × the
//   mid-depth vertical stress, for K0 ≈ 0.3–1);
// - the bed is in equilibrium (unbalanced force ratio below the threshold);
// - the friction is lowered only after a round at rest (second test);
// - a bed with a free surface (no surcharge) compacts to its porosity too,
//   the top wall resting on it (last test).
#include "dem_test_scenes.hpp"

#include "fdcosim/dem/scenes/box_scene.hpp"
#include "fdcosim/dem/scenes/packing.hpp"
#include "fdcosim/dem/scenes/packing_generator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

namespace fdcosim::dem {
namespace {

struct SmallBox {
  ParticleSizeDistribution psd{{{6e-3, 0.0}, {8e-3, 50.0}, {10e-3, 100.0}}};
  Packing packing;
  std::unique_ptr<Simulation> simulation;
  std::unique_ptr<BoxScene> scene;
  std::uint16_t soil = 0;
};

// A 0.1 m cube of the paper's particles (Table 2) grown from a loose cloud
// under the 5.6 kPa servo top wall.
SmallBox make_small_box(double loose_porosity = 0.5) {
  SmallBox b;
  MaterialTable materials;
  PairProperties soil_pair;  // Table 2
  b.soil = materials.add({"soil", 150e6, 2720.0}, soil_pair);
  PairProperties wall_pair = soil_pair;
  wall_pair.friction_angle = 0.0;
  wall_pair.rolling = false;
  const std::uint16_t wall = materials.add({"wall", 150e6, 2720.0}, wall_pair);
  materials.set_pair(b.soil, wall, wall_pair);

  CloudSettings cloud;
  cloud.box = Box{{0, 0, 0}, {0.1, 0.1, 0.1}};
  cloud.porosity = 0.41;
  cloud.loose_porosity = loose_porosity;
  cloud.seed = 2;
  b.packing = make_cloud(b.psd, cloud);
  Packing scaled = b.packing;
  for (double& r : scaled.radii) r *= cloud.radius_scale;
  ParticleStore particles;
  add_packing(particles, scaled, b.soil, materials);

  SimulationSettings settings;
  settings.threads = 1;
  b.simulation = std::make_unique<Simulation>(std::move(particles), std::move(materials), settings);
  BoxSceneSettings box;
  box.box = *b.packing.box;  // raised: the loose cloud
  box.wall_material = wall;
  StressServoSettings servo;
  servo.target_stress = 5.6e3;
  servo.max_speed = 0.5;  // the top wall comes down onto the loose cloud quickly
  box.servo_top = servo;
  b.scene = std::make_unique<BoxScene>(*b.simulation, box);
  return b;
}

void print_stage(const StageReport& r) {
  std::printf("%-10s step %7lld porosity %.4f (drop %.4f) p %.0f Pa top %.0f bottom %.0f "
              "unbalanced %.4f friction %.1f deg\n",
              r.stage.c_str(), (long long)r.step, r.porosity, r.porosity_drop, r.mean_stress,
              r.top_stress, r.bottom_stress, r.unbalanced, r.friction_angle * 57.29577951308232);
}

TEST(PackingGeneration, ReachesPorosityAndGravitySurchargeStresses) {
  SmallBox b = make_small_box();
  Simulation& simulation = *b.simulation;
  const ParticleSizeDistribution& psd = b.psd;
  GenerationSettings generation;
  // A box ten grains wide has a loose wall layer: the target needs a low
  // compaction friction. Start low and step quickly to keep the test short.
  generation.deposition_friction_angle = 15.0 / 57.29577951308232;
  generation.friction_reduction = 0.7;
  generation.min_settle_time = 0.005;
  const auto reports =
      generate_packing(simulation, *b.scene, b.soil, b.packing.radii, generation, print_stage);
  const StageReport& last = reports.back();
  EXPECT_EQ(last.stage, "restore");
  EXPECT_NEAR(last.porosity, 0.41, 0.005);
  EXPECT_LT(last.unbalanced, generation.unbalanced_threshold);
  EXPECT_NEAR(last.top_stress / 5.6e3, 1.0, 0.02);
  const double area = 0.1 * 0.1;
  const double weight_stress = solid_volume(simulation.particles()) * 2720.0 * 9.81 / area;
  EXPECT_NEAR(last.bottom_stress / (5.6e3 + weight_stress), 1.0, 0.05);
  const double mid_depth = 5.6e3 + 0.5 * weight_stress;
  EXPECT_GT(last.mean_stress, 0.3 * mid_depth);
  EXPECT_LT(last.mean_stress, 2.0 * mid_depth);

  std::vector<double> diameters;
  for (double r : simulation.particles().radius) diameters.push_back(2.0 * r);
  for (const auto& row : psd.rows()) {
    EXPECT_NEAR(100.0 * passing_fraction_of(diameters, row.diameter), row.percent_passing, 1.5);
  }
}

// The progress a long preparation reports (the launcher's progress line and
// ETA): the stages in their order, each within the budget it announces
// (stage_step <= stage_step_budget: the ETA to a stage's budget is an upper
// bound), the last one at the final report's porosity; and reporting it
// changes nothing: the same grains, bit for bit, with and without a listener.
TEST(PackingGeneration, ReportsEachStageWithinItsBudgetAndChangesNothing) {
  GenerationSettings generation;
  generation.deposition_friction_angle = 15.0 / 57.29577951308232;
  generation.friction_reduction = 0.7;
  generation.min_settle_time = 0.002;
  generation.max_settle_time = 0.012;
  SmallBox quiet = make_small_box();
  const auto quiet_reports = generate_packing(*quiet.simulation, *quiet.scene, quiet.soil, quiet.packing.radii,
                                              generation, print_stage);
  SmallBox told = make_small_box();
  std::vector<GenerationProgress> progress;
  const auto reports = generate_packing(*told.simulation, *told.scene, told.soil, told.packing.radii, generation,
                                        print_stage, [&](const GenerationProgress& p) { progress.push_back(p); });
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.front().stage, "grow");
  EXPECT_EQ(progress.back().stage, "restore");
  std::vector<std::string> order;
  for (const GenerationProgress& p : progress) {
    EXPECT_GT(p.stage_step, 0) << p.stage;
    EXPECT_LE(p.stage_step, p.stage_step_budget) << p.stage;
    if (order.empty() || order.back() != p.stage) order.push_back(p.stage);
  }
  ASSERT_GE(order.size(), 3u);
  EXPECT_EQ(order[1], "settle");
  for (std::size_t k = 2; k + 1 < order.size(); ++k) EXPECT_EQ(order[k], "compact " + std::to_string(k - 1));
  EXPECT_EQ(progress.back().porosity, reports.back().porosity);
  EXPECT_EQ(progress.back().time, told.simulation->time());
  ASSERT_EQ(quiet_reports.size(), reports.size());
  const ParticleStore& a = quiet.simulation->particles();
  const ParticleStore& b = told.simulation->particles();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    ASSERT_EQ(a.position[i], b.position[i]) << "grain " << a.id[i];
  }
}

// Rounds too short for the bed to come to rest: a bed still densifying goes
// on densifying at the friction it has, so the friction may be lowered only
// after a round that ended at rest (unbalanced ratio below the stage
// threshold) or with the porosity no longer falling (less than
// densification_limit over the last densification_window), and the rounds
// stop at the target. Lowering it after every
// round regardless overshot a 348 000-grain bed from 0.414 to 0.394. The
// porosity must end within ± 0.005 of 0.41 (above) and, approached from
// above, not more than 0.0025 below it (one check interval of densification).
TEST(PackingGeneration, LowersFrictionOnlyAfterARoundAtRest) {
  SmallBox b = make_small_box();
  GenerationSettings generation;
  generation.deposition_friction_angle = 15.0 / 57.29577951308232;
  generation.friction_reduction = 0.7;
  generation.min_settle_time = 0.002;
  generation.max_settle_time = 0.012;  // a round often ends with the bed moving
  generation.max_compaction_rounds = 40;
  const auto reports =
      generate_packing(*b.simulation, *b.scene, b.soil, b.packing.radii, generation, print_stage);
  int densifying_rounds = 0;
  for (std::size_t k = 1; k + 1 < reports.size(); ++k) {  // compaction rounds
    const StageReport& before = reports[k - 1];
    const StageReport& round = reports[k];
    ASSERT_EQ(round.stage.rfind("compact", 0), 0u) << round.stage;
    // the flag is what the reported numbers say
    EXPECT_EQ(before.still_densifying,
              before.unbalanced >= generation.stage_unbalanced_threshold &&
                  before.porosity_drop > generation.densification_limit)
        << before.stage;
    if (before.still_densifying) {
      ++densifying_rounds;
      EXPECT_DOUBLE_EQ(round.friction_angle, before.friction_angle) << round.stage;
    } else {
      EXPECT_LT(round.friction_angle, before.friction_angle) << round.stage;
    }
  }
  EXPECT_GT(densifying_rounds, 0) << "every round ended at rest: the rule was not exercised";
  const StageReport& last = reports.back();
  EXPECT_EQ(last.stage, "restore");
  EXPECT_LT(last.porosity, 0.41 + 0.0025 + 1e-4);
  EXPECT_GT(last.porosity, 0.41 - 0.0025);
}

// A cloud grown near its porosity under the surcharge can reach the target
// in the settle that follows the growth (the paper-resolution box grown at
// 0.44 went on to 0.399 there, past the tolerance): that settle stops at the
// target as the rounds do. Here the cloud grown at 0.45 and 5° settles to
// 0.4167 (measured), so a target of 0.42 is passed in that settle. Checked:
// no compaction round was needed, and the settle ended at the target, at
// most + 0.0025 above it (where the rounds stop) and not more than 0.0025
// below (one check interval of densification, as the third test); without
// the stop it ends at 0.4167.
TEST(PackingGeneration, AGrowthThatReachesThePorosityStopsThere) {
  SmallBox b = make_small_box(0.45);
  GenerationSettings generation;
  generation.deposition_friction_angle = 5.0 / 57.29577951308232;
  generation.min_settle_time = 0.005;
  generation.target_porosity = 0.42;
  const auto reports =
      generate_packing(*b.simulation, *b.scene, b.soil, b.packing.radii, generation, print_stage);
  ASSERT_EQ(reports.size(), 2u) << "compaction rounds were needed: the growth did not reach the target";
  EXPECT_EQ(reports.front().stage, "grow");
  EXPECT_LE(reports.front().porosity, 0.42 + 0.5 * generation.porosity_tolerance);
  EXPECT_GE(reports.front().porosity, 0.42 - 0.5 * generation.porosity_tolerance);
  EXPECT_NEAR(reports.back().porosity, 0.42, generation.porosity_tolerance);
}

// A bed whose surface is free ([dem.box] surcharge = 0, as the whole chamber
// of cases/pullout_chamber): a servo wall at a target of 0 only retreats, so
// the top wall used to stay where the raised cloud put it and the porosity,
// measured up to it, stayed at the loose cloud's (0.517 for the chamber's
// slice). The scene's packing makes the wall rest on the surface with a
// tenth of a median grain layer's weight (free_surface_stress). Checked: the
// porosity reaches 0.41 within the ± 0.005 of the first test; the top wall
// carries at most twice that resting stress (the servo's residual; without
// it the wall would be off the bed, carrying nothing, or pressing it); the
// floor carries the whole weight within 5 % (frictionless walls: the first
// test's bound).
TEST(PackingGeneration, AFreeSurfaceBedCompactsUnderARestingTopWall) {
  const std::string text =
      "[dem]\nscene = \"deposition\"\nthreads = 1\n"
      "[dem.soil]\npsd = [[0.012, 0.0], [0.016, 50.0], [0.020, 100.0]]\n"
      "[dem.walls]\nfriction_angle = 0.0\n"
      "[dem.box]\nsize = [0.16, 0.16, 0.4]\nsurcharge = 0.0\n"
      "[dem.pipe]\nenabled = false\n"
      "[dem.packing]\nporosity = 0.41\nloose_porosity = 0.44\nseed = 3\ndeposition_friction_angle = 15.0\n"
      "friction_reduction = 0.7\nmin_settle_time = 0.005\n"
      "[dem.output]\nsnapshots = false\n";
  const SceneSettings s = read_scene_settings(casefile::CaseFile::parse(text, "free_surface.toml"));
  const double resting = free_surface_stress(s);
  EXPECT_NEAR(resting, 0.1 * 2720.0 * 9.81 * 0.59 * 0.016, 1e-9);
  const auto out = testing::fresh_temp_dir("free_surface");
  SceneModel model = generate_scene_packing(s, out, [](const std::string& line) { std::cout << line << "\n"; });
  const double porosity = model.box->porosity(*model.simulation);
  EXPECT_NEAR(porosity, 0.41, 0.005);
  EXPECT_GT(model.box->top_stress(), 0.0) << "the top wall is off the bed";
  EXPECT_LT(model.box->top_stress(), 2.0 * resting);
  const double weight_stress = solid_volume(model.simulation->particles()) * 2720.0 * 9.81 / (0.16 * 0.16);
  EXPECT_NEAR(model.box->bottom_stress() / (weight_stress + model.box->top_stress()), 1.0, 0.05);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace fdcosim::dem
