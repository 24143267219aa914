// The DEM's case-driven scenes (besides the triaxial, triaxial_case.hpp):
//
//   [dem] scene = "deposition"  the packing of the pull-out box (paper §3.1):
//                               staged generation around a rigid pipe, under
//                               the servo surcharge; writes packing.h5/.csv,
//                               state.h5, stages.csv, snapshots, summary.json
//   [dem] scene = "rigid_pipe"  a rigid (steel) triangulated pipe pulled
//                               axially at constant speed through the packing
//                               (Meidani, Meguid & Chouinard 2017); writes
//                               pull.csv/.h5 (force vs displacement) too
//   [dem] scene = "pullout"     the DEM side of the coupled pull-out: the
//                               interface triangles come from the coupler
//                               (coupled.hpp)
//
// Sections: [dem] scene, threads, local_damping, timestep_safety;
// [dem.soil] (read_soil_section, Table 2 and the sieve curve);
// [dem.walls] friction_angle, stiffness; [dem.interface] particle_modulus,
// stiffness_ratio, friction_angle, stiffness; [dem.box] size, surcharge,
// servo_gain, servo_max_speed; [dem.pipe] radius, centre, n_around, n_along;
// [dem.packing] file, porosity, loose_porosity, seed and the stage
// settings; [dem.shell] thickness, psd (a zoned packing); [dem.pull] speed, displacement, side_walls, front_wall, front_opening_radius, overlap_limit, overlap_warning, tunnelled_limit, interface_step_limit; [dem.output] record_interval,
// snapshots, snapshots_at. cases/deposition/README.md and cases/rigid_pipe/README.md list
// every key with its default and source.
#pragma once

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/dem/scenes/box_scene.hpp"
#include "fdcosim/dem/scenes/packing_generator.hpp"
#include "fdcosim/dem/scenes/triaxial_scene.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// Fraser River sand (Figure 2) scaled by 59 to d50 = 17.7 mm: the grading
/// that gives the paper's 345 000 spheres in the 3.85 × 0.5 × 0.5 m box at
/// porosity 0.41 (see cases/deposition/README.md for the reconciliation).
std::vector<ParticleSizeDistribution::Row> pullout_sand_psd();

struct SceneSettings {
  std::string scene = "deposition";
  int threads = 0;
  double local_damping = 0.2;
  double timestep_safety = 0.5;
  SoilMicroParameters soil;
  std::vector<ParticleSizeDistribution::Row> psd = pullout_sand_psd();
  double wall_friction_deg = 0.0;  ///< frictionless walls (paper §3.3)
  WallStiffness wall_stiffness = WallStiffness::rigid;
  double interface_modulus = 150e6;  ///< Table 2
  double interface_stiffness_ratio = 0.7;
  double interface_friction_deg = 40.0;
  WallStiffness interface_stiffness = WallStiffness::rigid;
  Box box{{0, 0, 0}, {3.85, 0.5, 0.5}};
  double surcharge = 5.6e3;  ///< Pa (§3.3: 0.35 m of sand at 16 kN/m³)
  StressServoSettings servo;
  /// > 0: the servo top wall is a membrane with nodes this far apart
  /// (wall_membrane.hpp), each holding the surcharge; 0: one rigid plate.
  double top_node_spacing = 0.0;
  bool has_pipe = true;
  double pipe_radius = 0.05715;          ///< 114.3 mm OD
  std::array<double, 2> pipe_centre{0.25, 0.25};  ///< (y, z) of the axis
  std::size_t pipe_n_around = 24, pipe_n_along = 40;
  /// Packing stage: the stand-in moves along z under the soil and its weight
  /// (VerticalFreedom, triangle_surface.hpp) instead of being held in place.
  bool pipe_settles = false;
  /// kg/m of the stand-in when it settles: the MDPE pipe, 940 kg/m³ over the
  /// 114.3 / 93.7 mm annulus.
  double pipe_mass_per_length = 3.16;
  /// [dem.shell]: a zoned packing, finer grains around the pipe (packing.hpp).
  std::optional<ShellZone> shell;
  std::filesystem::path packing_file;    ///< empty: generate
  double porosity = 0.41;
  double loose_porosity = 0.5;
  std::uint64_t seed = 1;
  GenerationSettings generation;
  double pull_speed = 0.02;         ///< m/s
  double pull_displacement = 0.005; ///< m
  /// Coupled pull-out: the y side walls hold, from the pull's start, the
  /// stress they carry then instead of their position ([dem.pull] side_walls).
  bool stress_controlled_sides = false;
  /// Coupled pull-out: the front wall (x+, the pulled end's) holds, from the
  /// pull's start, the normal stress it carries then ([dem.pull] front_wall).
  bool stress_controlled_front = false;
  /// Coupled pull-out: radius of an opening in the front wall about the
  /// pipe's axis from the coupled run's start, m (0: none; [dem.pull]
  /// front_opening_radius).
  double front_opening_radius = 0.0;
  /// The pull's guards (Simulation::set_overlap_limit, set_tunnelled_limit):
  /// [dem.pull] overlap_limit and tunnelled_limit.
  double overlap_limit = 0.1;
  /// [dem.pull] overlap_warning: the largest overlap past which the log
  /// warns (Simulation::set_overlap_warning), below overlap_limit.
  double overlap_warning = 0.05;
  std::size_t tunnelled_limit = 0;
  /// [dem.pull] interface_step_limit: in a coupled run, lower the coupling
  /// step to what the interface springs allow against the pipe's masses
  /// (CoupledSoil::interface_stable_step); off only to study a solver's own
  /// step alone (cases/hard).
  bool interface_step_limit = true;
  double record_interval = 1e-3;    ///< s between two rows of the series
  bool snapshots = true;
  /// [dem.output] energy_balance: the coupled run keeps the soil's energy
  /// ledger (dem_energy.csv) for the coupled energy balance of the report.
  bool energy_balance = true;
  /// Leading-end displacements (m) at which the coupled pull-out writes a
  /// snapshot besides first step, pull start and end (snapshot_schedule.hpp):
  /// 14 mm, the state of the paper's Figures 15 and 16b.
  std::vector<double> snapshots_at{0.014};

  /// The pipe as a region (axis along x through the whole box and a margin
  /// beyond each end, so that a pulled pipe still spans the box).
  CylinderRegion pipe_region() const;
};

/// Reads and checks the [dem] section and its subsections (CaseError).
SceneSettings read_scene_settings(const casefile::CaseFile& file);

/// The materials of a scene: soil, wall and interface, with their pairs.
struct SceneMaterials {
  MaterialTable table;
  std::uint16_t soil = 0, wall = 0, interface = 0;
};
SceneMaterials make_scene_materials(const SceneSettings& settings);

/// A simulation of the box with the given spheres; with `rigid_pipe` the
/// triangulated pipe is one of its boundaries.
struct SceneModel {
  std::unique_ptr<Simulation> simulation;
  std::unique_ptr<BoxScene> box;
  SceneMaterials materials;
};
SceneModel make_scene_model(const SceneSettings& settings, const Packing& packing, bool rigid_pipe,
                            const std::optional<Box>& box = std::nullopt);

/// Under an MPI launcher: cuts the model's box among the ranks (one rank
/// included: the same code path), before its first step. Every rank built
/// the whole scene.
void distribute_under_mpi(SceneModel& model);

/// The model's spheres and box as a Packing, with the node offsets of a
/// flexible top wall (Packing::top_membrane_offsets).
Packing packing_of(const SceneModel& model);

/// Arms the guards of a pull (the coupled pull-out, the rigid-pipe scene's
/// pull) from [dem.pull] overlap_limit and tunnelled_limit.
void apply_pull_guards(const SceneSettings& settings, Simulation& simulation);

/// The stress the top wall rests on a free surface with (surcharge 0) while
/// a packing is made: a tenth of the weight of one median grain's layer, Pa.
double free_surface_stress(const SceneSettings& settings);

/// Generates the packing (staged, around the rigid pipe if any), writing
/// packing.h5, packing.csv, state.h5 and stages.csv into out_dir; returns
/// the model in its final state. `log` receives one line per stage.
SceneModel generate_scene_packing(const SceneSettings& settings, const std::filesystem::path& out_dir,
                                  const std::function<void(const std::string&)>& log);

}  // namespace fdcosim::dem
