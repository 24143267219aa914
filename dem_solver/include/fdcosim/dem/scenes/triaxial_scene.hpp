// The drained triaxial test of the paper's calibration (§3.2): a DEM-only
// scene that turns the micro-parameters of Table 2 into the macro
// properties of Table 1 (φ = 45°, E = 40 MPa, ν = 0.3 for Fraser River sand
// at 25 kPa confinement).
//
// Stages, each reported (YADE's triaxial-test procedure, with the target
// porosity reached by lowering the friction during compaction):
//   1. sample: diameters drawn from the sieve curve (Figure 2, scaled), as
//      many as fill the cell at the target porosity; placed as a
//      non-contacting cloud at a fraction of their size in a cell sized for a
//      looser initial porosity;
//   2. radius expansion in the fixed cell to full size (loose: no stress
//      locked in), without rolling resistance;
//   3. compaction: all six walls servo-controlled to the confining stress,
//      starting loose (rolling resistance on), so that the target is
//      approached from above for every sample size; while the porosity at
//      rest is above the target, the micro friction is lowered step by step
//      (the sample rearranges and densifies: porosity only ever decreases,
//      so it lands just below target + tolerance);
//   4. isotropic consolidation: the test's friction and rolling resistance
//      restored, the servo holds the confining stress until every wall is
//      within tolerance and the sample at rest;
//   5. drained compression: the axial platens approach at a constant speed
//      (constant engineering strain rate), the four lateral walls held at
//      the confining stress by the servo, to the final axial strain.
#pragma once

#include <filesystem>

#include "fdcosim/dem/io/particle_io.hpp"
#include "fdcosim/dem/engine/particle_size_distribution.hpp"
#include "fdcosim/dem/scenes/triaxial_properties.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// The micro-parameters of the soil (paper Table 2), which the calibration varies.
struct SoilMicroParameters {
  double density = 2720.0;            // kg/m³
  double particle_modulus = 150e6;    // E of eq. 4, Pa
  double stiffness_ratio = 0.7;       // α = K_T/K_N
  double friction_angle_deg = 45.0;   // μ_micro of eq. 5
  double rolling_coefficient = 0.15;  // β_r of eq. 8
  double rolling_limit = 1.0;         // η_r of eq. 7
};

/// Fraser River sand scaled to d50 = 7.5 mm (paper §3.1, Figure 2): the
/// laboratory grading (d10 ≈ 0.18 mm, d50 ≈ 0.30 mm, d60 ≈ 0.33 mm,
/// Cu ≈ 1.8, 0.14–0.50 mm) times 25. Rows (diameter m, % passing by mass).
std::vector<ParticleSizeDistribution::Row> fraser_river_sand_scaled_psd();

struct TriaxialSettings {
  SoilMicroParameters soil;
  /// Sieve curve, rows (diameter m, % passing).
  std::vector<ParticleSizeDistribution::Row> psd = fraser_river_sand_scaled_psd();
  std::int64_t n_particles = 3000;  // approximate: the solid volume is set from it
  double aspect_ratio = 1.0;        // height / width of the cell
  double porosity = 0.41;           // paper Table 1
  /// The target porosity is that of the cell shrunk by this margin (in d50)
  /// on every face: the layer along a flat wall is looser than the bulk, so
  /// the porosity of the whole cell would make a small sample's interior
  /// denser than a large one's (a size effect of the criterion, not of the
  /// soil). 0: the whole cell.
  double porosity_wall_margin = 2.0;
  double confining_stress = 25e3;   // Pa, paper §3.2
  double axial_strain_rate = 0.5;   // 1/s, engineering
  double final_axial_strain = 0.15;
  // sample preparation
  double initial_porosity = 0.5;          // of the cell when the radii reach full size
  double initial_size_fraction = 0.6;     // cloud radii / final radii
  std::int64_t expansion_steps = 10000;
  /// Compaction stops once the interior porosity is below target + this.
  /// 0.002: the peak friction angle changes by up to 0.6° per 0.001 of
  /// interior porosity (cases/triaxial_frs/README.md), so a tolerance of
  /// ±0.005 would allow ±3° between two samples.
  double porosity_tolerance = 0.002;
  double friction_reduction = 0.8;        // factor on μ per compaction round (first step; later ones: secant)
  /// Micro friction of the first compaction round, degrees (0: the soil's),
  /// and whether the rolling resistance is on while compacting: a start
  /// looser than the target, so that compaction approaches it from above
  /// and the porosity criterion binds for every sample size.
  double compaction_friction_deg = 0.0;
  bool compaction_rolling = true;
  double rest_unbalanced_force = 0.01;    // "at rest": unbalanced force ratio below this
  double consolidation_tolerance = 0.01;  // every wall within this relative error
  std::int64_t max_consolidation_steps = 400000;
  // numerics
  double local_damping = 0.2;
  double timestep_safety = 0.5;
  double servo_gain = 0.3;
  /// Integral time of the servo (triaxial_cell.hpp), s: several wave
  /// transits of a 0.1 m sample (≈ 1 ms), short against the time over which
  /// the lateral speed changes (0.5 % strain: 10 ms at 0.5 /s).
  double servo_integral_time = 3e-3;
  /// The servo walls move with the sample's boundary (triaxial_cell.hpp):
  /// σ3 held through slip events.
  bool servo_follow_boundary = true;
  /// Servo wall speed cap, as a multiple of the platen speed of a shear at
  /// `preparation_strain_rate` (so that the sample does not depend on the
  /// shear's rate) or, during a faster shear, at the shear's rate: a slower
  /// shear keeps the cap, since the walls follow slip events at the
  /// sample's speed, not the platens'.
  double servo_speed_factor = 4.0;
  double preparation_strain_rate = 0.5;  // 1/s
  double record_strain_interval = 5e-5;
  /// After the compression, hold the platens and let the sample come to rest
  /// (lateral walls still servoed): the static state in which the wall
  /// stresses must equal the Love–Weber stress of the contacts.
  bool rest_after_shear = true;
  int threads = 0;
  std::uint64_t seed = 1;
  /// [dem.packing] file: a sample to consolidate and shear as it is (the
  /// case runner, triaxial_case.cpp); empty: prepare one (stages 1-3).
  std::filesystem::path packing_file;
};

/// One sampled instant of a stage.
struct TriaxialSample {
  double time = 0.0;
  double axial_strain = 0.0;       // from the start of the shear
  double volumetric_strain = 0.0;  // from the start of the shear
  // The stresses at the instant the step's forces were evaluated
  // (TriaxialCell::StressBalance): diagonal of contact_stress = mean of the
  // axis' two wall stresses + diagonal of unbalanced_stress, exactly.
  Eigen::Matrix<double, 6, 1> wall_stress;  // faces x−, x+, y−, y+, z−, z+ (Pa)
  Eigen::Matrix3d contact_stress;           // Love–Weber, all contacts, cell volume, Pa
  Eigen::Matrix3d unbalanced_stress;        // (1/V) Σ F_p ⊗ (x_p − x̄), Pa
  double porosity = 0.0;
  double unbalanced_force = 0.0;
  double coordination_number = 0.0;
};

struct TriaxialStageReport {
  std::string name;
  std::int64_t steps = 0;
  double porosity = 0.0;
  double mean_stress = 0.0;  // mean wall stress, Pa
  double wall_time = 0.0;    // s
};

struct TriaxialResult {
  std::vector<TriaxialSample> consolidation;  // stages 2 and 3
  std::vector<TriaxialSample> shear;          // stage 4
  TriaxialCurves curves;                      // from `shear`, wall stresses
  MacroProperties properties;
  std::vector<TriaxialStageReport> stages;
  std::size_t n_particles = 0;
  double d50 = 0.0;
  Eigen::Vector3d initial_cell_size = Eigen::Vector3d::Zero();  // at the start of the shear
  double timestep = 0.0;
  double wall_time = 0.0;
  /// Largest relative miss of a wall stress at the end of consolidation.
  double isotropic_error = 0.0;
  /// The micro friction at which compaction reached the target porosity, degrees.
  double compaction_friction_deg = 0.0;
  int compaction_rounds = 0;
  /// Porosity of the whole cell and of its interior (porosity_wall_margin)
  /// at the start of the shear.
  double initial_porosity = 0.0;
  double initial_inner_porosity = 0.0;
  /// Largest relative miss of the lateral stress σ3 (the mean of the four
  /// lateral walls, what a cell's pressure is) during the shear, and of any
  /// single lateral wall, over the samples after the first 0.1 % of axial
  /// strain (the servo's start).
  double lateral_stress_error = 0.0;
  double lateral_wall_error = 0.0;
  /// The sample at rest after the compression (rest_after_shear), and
  /// whether it got there within max_consolidation_steps.
  TriaxialSample rest;
  bool rest_reached = false;
};

/// Progress lines ("stage: ...") for the user.
using TriaxialLog = std::function<void(const std::string&)>;

/// Runs the whole test. Throws std::runtime_error if consolidation does not
/// reach the isotropic state within its step budget.
TriaxialResult run_triaxial(const TriaxialSettings& settings, const TriaxialLog& log = {});

/// A compacted sample (stages 1–3) at rest at the confining stress: the
/// spheres and the cell, without contact history.
struct PreparedTriaxialSample {
  Packing packing;  // final radii; box = the cell
  double d50 = 0.0;
  double compaction_friction_deg = 0.0;
  double particle_modulus = 0.0;  // Pa, the one it was prepared at
  std::vector<TriaxialStageReport> stages;
  double wall_time = 0.0;
};

/// Stages 1–3 only, with the settings' micro-parameters.
PreparedTriaxialSample prepare_triaxial_sample(const TriaxialSettings& settings, const TriaxialLog& log = {});

/// Stages 4–5 on a prepared sample with the settings' micro-parameters (the
/// contacts start without tangential history; a particle modulus other than
/// the sample's is reached in steps, each brought to rest, so that the
/// contacts' forces do not jump). The calibration runs every
/// test on one sample, so that the differences between its runs are those of
/// the parameters and not of the packing (a DEM packing is chaotic: any
/// change of parameter during its preparation gives another micro-structure
/// and about ±1° of peak friction angle).
TriaxialResult run_triaxial_on(const PreparedTriaxialSample& sample, const TriaxialSettings& settings,
                               const TriaxialLog& log = {});

}  // namespace fdcosim::dem
