// The triaxial cell does what a drained triaxial test needs, on a tiny sample
// (about 300 particles, 1 % axial strain, a few seconds): the servo reaches
// and holds the isotropic state, holds the lateral stress during the
// compression, and the stress the walls carry equals the average stress of
// the contacts inside (Love–Weber): exactly once the unbalanced forces are
// counted, and within 3 % at rest.
#include "fdcosim/dem/scenes/triaxial_case.hpp"
#include "fdcosim/dem/scenes/triaxial_output.hpp"
#include "fdcosim/dem/scenes/triaxial_scene.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fdcosim::dem {
namespace {

TriaxialSettings tiny_sample() {
  TriaxialSettings s;
  s.n_particles = 300;
  // A 5-d50 cell is dominated by the loose layers along its walls: it cannot
  // reach the 0.41 of a large sample; the checks here do not need it to.
  s.porosity = 0.44;
  s.porosity_wall_margin = 0.0;  // the whole cell: its interior is too small to measure
  s.final_axial_strain = 0.01;
  s.expansion_steps = 4000;
  s.threads = 1;
  return s;
}

const TriaxialResult& tiny_result() {
  static const TriaxialResult result = run_triaxial(tiny_sample());
  return result;
}

TEST(TriaxialScene, ReachesTheIsotropicStateWithinTwoPercent) {
  // Every wall at 25 kPa: consolidation stops only once all six walls are
  // within the 1 % consolidation tolerance over three successive checks, so
  // 2 % (what a laboratory cell's pressure control holds) is met with margin.
  const TriaxialResult& r = tiny_result();
  EXPECT_LT(r.isotropic_error, 0.02);
  const TriaxialSample& consolidated = r.consolidation.back();
  for (int face = 0; face < 6; ++face) EXPECT_NEAR(consolidated.wall_stress[face] / 25e3, 1.0, 0.02) << face;
  EXPECT_LT(consolidated.unbalanced_force, 0.02);
}

TEST(TriaxialScene, CompactionApproachesTheTargetPorosityFromAbove) {
  // The first compaction round (rolling resistance on, the test's friction)
  // leaves the sample looser than the target, so the friction had to be
  // lowered at least once: the porosity is set by the criterion, not by the
  // sample. It lands within the tolerance of the target (porosity only falls,
  // so it can land below, but by less than one tolerance with steps planned
  // on the secant, triaxial_scene.cpp).
  const TriaxialResult& r = tiny_result();
  EXPECT_GT(r.compaction_rounds, 1);
  EXPECT_LT(r.compaction_friction_deg, tiny_sample().soil.friction_angle_deg);
  EXPECT_NEAR(r.initial_porosity, tiny_sample().porosity, tiny_sample().porosity_tolerance);
}

TEST(TriaxialScene, HoldsTheLateralStressWithinTwoPercentDuringCompression) {
  // σ3 (the mean of the four lateral walls, what a cell pressure is) stays
  // within 2 % of 25 kPa (a laboratory cell's pressure control), at every recorded sample,
  // not a window mean, while σ1 rises several-fold, after the first 0.1 % of
  // strain (the platens' start). The walls follow the sample's boundary
  // (servo_follow_boundary), so a slip event does not open a gap the servo
  // has to close; each single lateral wall, which carries a fluctuating share
  // of the load on a 5-d50 face, within 5 % (1.5 % measured on 3000
  // particles over 15 % of strain).
  const TriaxialResult& r = tiny_result();
  EXPECT_LT(r.lateral_stress_error, 0.02);
  EXPECT_LT(r.lateral_wall_error, 0.05);
  EXPECT_GT(r.properties.peak_deviator_stress, 2 * 25e3);  // the sample was really loaded
  EXPECT_GE(r.shear.back().axial_strain, 0.01);
}

TEST(TriaxialScene, ContactStressIsTheWallStressPlusTheUnbalancedForcesAtEveryInstant) {
  // The measure itself. Summing f ⊗ l over every contact (sphere–sphere and
  // sphere–wall, branch to the contact point) and regrouping by body gives
  // exactly σ_LW,ii = σ_wall,i + (1/V) Σ_p F_p,i (x_p − x̄)_i over the cell
  // volume V (triaxial_cell.hpp), whatever the sample does. So the residual
  // is rounding plus the few pairs that separated within the step (their
  // force at its start was one step's approach times K_N): 1.6e-4 measured
  // here, 3–6e-4 on 3000 particles over 15 %. Each of these wrong measures
  // fails it (tried): the contacts of one wall left out (8 % off), the
  // tangential force with the wrong sign (136 %), a volume 3 % off (3 %),
  // the forces of the step with the positions after it instead of before
  // (0.27 % at the start of the compression, where the platens' speed is
  // new to the sample).
  const TriaxialResult& r = tiny_result();
  EXPECT_LT(stress_balance_residual(r), 1e-3);
  for (const TriaxialSample& x : r.shear)
    for (int axis = 0; axis < 3; ++axis) {
      const double wall = 0.5 * (x.wall_stress[2 * axis] + x.wall_stress[2 * axis + 1]);
      ASSERT_NEAR(x.contact_stress(axis, axis) - x.unbalanced_stress(axis, axis), wall, 1e-3 * wall)
          << "axis " << axis << " at axial strain " << x.axial_strain;
    }
}

TEST(TriaxialScene, WallStressEqualsTheContactStressWithinThreePercentAtRest) {
  // The physical statement: in static equilibrium the unbalanced forces
  // vanish and the walls carry the Love–Weber stress of the contacts. Two
  // static states: the isotropic one at the end of consolidation and the
  // sheared one (σ1 several times σ3) after the platens stopped at the
  // final strain and the sample came to rest. "At rest" is an unbalanced
  // force ratio below 0.01, which leaves a share of the stress in the
  // unbalanced forces of 1.5 % at most (0.4–1.5 % measured on 3000
  // particles at 15 %); 3 % leaves twice that for a larger sample's spread.
  const TriaxialResult& r = tiny_result();
  ASSERT_TRUE(r.rest_reached);
  EXPECT_GT(r.rest.wall_stress.tail<2>().mean(), 2 * 25e3);  // the anisotropic state, not the isotropic one
  EXPECT_LT(static_wall_contact_stress_mismatch(r), 0.03);
  const TriaxialSample& consolidated = r.consolidation.back();
  for (int axis = 0; axis < 3; ++axis) {
    const double wall = 0.5 * (consolidated.wall_stress[2 * axis] + consolidated.wall_stress[2 * axis + 1]);
    EXPECT_NEAR(consolidated.contact_stress(axis, axis) / wall, 1.0, 0.03) << axis;
  }
}

TEST(TriaxialScene, WallStressFollowsTheContactStressWithinThreePercentDuringCompression) {
  // While the platens move the particles are not in equilibrium, and the
  // walls carry the contact stress less the unbalanced term: the inertia of
  // the slip events and the local damping's drag, which opposes the mean
  // motion, so the contacts must push the dilating sample outwards (contact
  // stress above the lateral wall stress) and hold back the inflowing axial
  // one (below the platens'). On this tiny sample, 1 % strain before any
  // slip event, that term stays within 3 % (1.2 % measured); on 3000
  // particles over 15 % it reaches 6 % in the slip events after the peak,
  // where the sample is not quasi-static (cases/triaxial_frs/README.md).
  const TriaxialResult& r = tiny_result();
  EXPECT_LT(wall_contact_stress_mismatch(r), 0.03);
  EXPECT_LT(unbalanced_stress_share(r), 0.03);
}

TEST(TriaxialScene, AStifferParticleModulusGivesAStifferSampleOnThePreparedPacking) {
  // The calibration shears one prepared sample at other particle moduli
  // (run_triaxial_on). Rebuilt at once at a stiffer modulus, every contact
  // force jumps by the ratio and the sample springs apart: on 3000 particles
  // at 3 × the modulus the coordination number after consolidation fell
  // from 2.03 to 1.03, the cell's porosity rose from 0.4392 to 0.4403, and
  // the macro modulus rose only 1.2-fold (17.4 -> 21.3 MPa), so the search
  // could not reach 40 MPa. Reached in steps of at most 25 %, each brought to
  // rest, the sample keeps its packing (porosity 0.4377 -> 0.4385, Z 1.5 at
  // 3.3 ×: fewer contacts carry 25 kPa with smaller overlaps) and its
  // modulus rises about as the square root of the particle modulus (19.5 ->
  // 40.1 MPa). Here, on 300 particles, 4 × the modulus: 2.19 × the macro
  // modulus with the steps, 1.86 × at once (the small sample springs apart
  // less): at least 2 × (the square root), which fails without the steps.
  TriaxialSettings s = tiny_sample();
  s.final_axial_strain = 0.004;
  const PreparedTriaxialSample sample = prepare_triaxial_sample(s);
  const TriaxialResult same = run_triaxial_on(sample, s);
  s.soil.particle_modulus *= 4.0;
  const TriaxialResult stiffer = run_triaxial_on(sample, s);
  EXPECT_GT(stiffer.properties.youngs_modulus / same.properties.youngs_modulus, 2.0)
      << same.properties.youngs_modulus << " " << stiffer.properties.youngs_modulus;
  EXPECT_NEAR(stiffer.initial_porosity, same.initial_porosity, 1e-3);
  EXPECT_LT(stiffer.isotropic_error, 0.02);
}

// summary.json holds the macro properties and the checks of the run, each the
// double the run computed (written in full precision, so read back equal).
TEST(TriaxialScene, WritesTheSummaryAndHistories) {
  const auto folder = std::filesystem::temp_directory_path() / "fdcosim_test_triaxial_output";
  std::filesystem::remove_all(folder);
  const TriaxialResult& result = tiny_result();
  write_triaxial_results(result, tiny_sample(), folder);
  EXPECT_TRUE(std::filesystem::exists(folder / "triaxial.h5"));
  std::ifstream json(folder / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(json);
  for (const char* key : {"peak_friction_angle_deg", "youngs_modulus_Pa", "poisson_ratio", "dilation_angle_deg",
                          "residual_friction_angle_deg", "wall_time_s", "static_wall_vs_contact_stress_error",
                          "stress_balance_residual"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_EQ(summary.at("scene"), "triaxial");
  EXPECT_EQ(summary.at("peak_friction_angle_deg").get<double>(), result.properties.peak_friction_angle_deg);
  EXPECT_EQ(summary.at("youngs_modulus_Pa").get<double>(), result.properties.youngs_modulus);
  EXPECT_EQ(summary.at("n_particles").get<std::size_t>(), result.n_particles);
  EXPECT_EQ(summary.at("cell_size_m").at(2).get<double>(), result.initial_cell_size.z());
  ASSERT_EQ(summary.at("stages").size(), result.stages.size());
  EXPECT_EQ(summary.at("stages").at(0).at("stage"), result.stages.at(0).name);
  EXPECT_EQ(summary.at("stages").at(0).at("steps").get<std::int64_t>(), result.stages.at(0).steps);
  std::filesystem::remove_all(folder);
}

TEST(TriaxialCase, ReadsTheCaseAndRefusesUnknownKeys) {
  const auto file = casefile::CaseFile::parse(R"(
[dem]
scene = "triaxial"
threads = 1
[dem.soil]
particle_modulus = 3e8
friction_angle = 30.0
[dem.triaxial]
particles = 500
confining_stress = 50e3
compaction_friction = 50.0
compaction_rolling = false
servo_follow_boundary = false
rest_after_shear = false
)", "case.toml");
  const TriaxialSettings s = read_triaxial_settings(file);
  EXPECT_EQ(s.soil.particle_modulus, 3e8);
  EXPECT_EQ(s.soil.friction_angle_deg, 30.0);
  EXPECT_EQ(s.soil.rolling_coefficient, 0.15);  // Table 2 default
  EXPECT_EQ(s.n_particles, 500);
  EXPECT_EQ(s.confining_stress, 50e3);
  EXPECT_EQ(s.compaction_friction_deg, 50.0);
  EXPECT_FALSE(s.compaction_rolling);
  EXPECT_FALSE(s.servo_follow_boundary);
  EXPECT_FALSE(s.rest_after_shear);
  const auto misspelt = casefile::CaseFile::parse("[dem]\nscene = \"triaxial\"\n[dem.triaxial]\nconfinig_stress = 1.0\n",
                                                  "case.toml");
  EXPECT_THROW(read_triaxial_settings(misspelt), casefile::CaseError);
  const auto negative = casefile::CaseFile::parse("[dem]\nscene = \"triaxial\"\n[dem.soil]\nparticle_modulus = -1\n",
                                                  "case.toml");
  EXPECT_THROW(read_triaxial_settings(negative), casefile::CaseError);
}

}  // namespace
}  // namespace fdcosim::dem
