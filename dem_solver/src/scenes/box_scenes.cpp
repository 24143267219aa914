#include "fdcosim/dem/scenes/box_scenes.hpp"

#include "fdcosim/dem/io/output.hpp"
#include "fdcosim/dem/io/particle_io.hpp"
#include "fdcosim/dem/engine/radial_profile.hpp"
#include "fdcosim/dem/io/state_io.hpp"
#include "fdcosim/dem/scenes/scene.hpp"
#include "fdcosim/dem/scenes/scene_keys.hpp"
#include "fdcosim/protocol/progress_line.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace fdcosim::dem {

namespace cf = casefile;

namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr double kPipeMargin = 0.05;  // m of pipe beyond each end of the box
// m: the default thickness of a shell of fine grains around the pipe, the
// shear band of the paper-resolution pull-out at 14 mm of pull: the soil's
// dragged axial motion falls to a quarter of the first ring's 42 mm from the
// pipe (tools/shear_band.py; docs/validation.md, "Shear band").
constexpr double kDefaultShellThickness = 0.042;

WallStiffness read_stiffness(const cf::Section& section, const char* doc) {
  const std::string form =
      section.text("stiffness", "rigid", {"rigid", "yade_box", "yade_facet"}, doc);
  return form == "rigid" ? WallStiffness::rigid
                         : form == "yade_box" ? WallStiffness::yade_box : WallStiffness::yade_facet;
}

void read_packing_section(const cf::CaseFile& file, const cf::Section& p, SceneSettings& s) {
  GenerationSettings& g = s.generation;
  const PackingKeys keys = read_packing_keys(file, p, {s.packing_file, s.porosity, g.porosity_tolerance, s.seed});
  s.packing_file = keys.file;
  s.porosity = keys.porosity;
  g.porosity_tolerance = keys.porosity_tolerance;
  s.seed = keys.seed;
  s.loose_porosity = p.number("loose_porosity", s.loose_porosity, cf::between(0.2, 0.9),
                              "porosity of the raised box the cloud is grown in (no jamming)");
  g.deposition_friction_angle =
      kDegree * p.number("deposition_friction_angle", g.deposition_friction_angle / kDegree,
                         cf::between(0.0, 89.0), "soil friction while growing, degrees");
  g.friction_reduction = p.number("friction_reduction", g.friction_reduction, cf::between(0.05, 0.99),
                                  "factor on tan(friction) per compaction round");
  g.growth_time = p.number("growth_time", g.growth_time, cf::positive(), "duration of the radius growth, s");
  g.unbalanced_threshold = p.number("unbalanced_threshold", g.unbalanced_threshold, cf::positive(),
                                    "final settle: unbalanced force ratio below this");
  g.stage_unbalanced_threshold = p.number("stage_unbalanced_threshold", g.stage_unbalanced_threshold,
                                          cf::positive(), "growth/compaction settles: ratio below this");
  g.min_settle_time = p.number("min_settle_time", g.min_settle_time, cf::non_negative(), "s");
  g.max_settle_time = p.number("max_settle_time", g.max_settle_time, cf::positive(), "s");
  g.target_porosity = s.porosity;
  if (s.loose_porosity <= s.porosity) p.fail("loose_porosity", "must be larger than porosity");
  p.finish();
}

// The paper-resolution grading (cases/pullout_mdpe: Fraser River sand x 50,
// d50 = 15 mm, the fine tail from 10.5 mm): the default grains of a shell.
const std::vector<ParticleSizeDistribution::Row> kShellPsd{
    {0.0105, 0.0}, {0.0150, 50.0}, {0.0170, 65.0}, {0.0200, 85.0}, {0.0250, 100.0}};

// [dem.shell]: a zoned packing. Read after [dem.pipe] and [dem.packing],
// whose settings it depends on.
void read_shell_section(const cf::Section& section, SceneSettings& s) {
  ShellZone shell;
  shell.thickness = section.number(
      "thickness", kDefaultShellThickness, cf::positive(),
      "radial thickness of the zone of finer grains around the pipe, from its outer surface, m");
  // One bulk grain (d50): at the cases' size ratio a ring of half that
  // still left the full-size bed a layer 0.045 denser than the zones across
  // its outer boundary (docs/validation.md, "Zoned packings: the boundary").
  const double bulk_d50 = ParticleSizeDistribution(s.psd).diameter_at_fraction(0.5);
  shell.transition = section.number(
      "transition", bulk_d50, cf::non_negative(),
      "radial thickness of a ring beyond the shell whose grading lies halfway between the shell's and the bulk's "
      "(the geometric mean of their diameters at each percentage passing), so that no boundary joins gradings "
      "far apart, m (default the bulk's d50; 0: none)");
  shell.psd = read_psd(section, kShellPsd,
                       "sieve curve of the shell's grains, rows [diameter m, percent passing] (default: the "
                       "paper-resolution grading, d50 = 15 mm)");
  if (!s.has_pipe) section.fail("thickness", "a shell surrounds the pipe, and [dem.pipe] enabled = false");
  if (!s.packing_file.empty()) {
    section.fail("thickness", "a shell is made with the packing, and [dem.packing] file = " +
                                  s.packing_file.string() + " imports one");
  }
  const double outer = s.pipe_radius + shell.thickness + shell.transition;
  const double room = std::min({s.pipe_centre[0] - s.box.lower[1], s.box.upper[1] - s.pipe_centre[0],
                                s.pipe_centre[1] - s.box.lower[2], s.box.upper[2] - s.pipe_centre[1]});
  if (outer >= room) {
    std::ostringstream message;
    message << shell.thickness << " m";
    if (shell.transition > 0.0)
      message << " and its transition ring of " << shell.transition << " m reach";
    else
      message << " reaches";
    message << " a wall of the box: the pipe's axis is " << room << " m from the nearest, so the thickness"
            << (shell.transition > 0.0 ? " and the transition together" : "") << " must be below "
            << room - s.pipe_radius << " m";
    section.fail("thickness", message.str());
  }
  section.finish();
  s.shell = shell;
}

void write_stage(std::ostream& out, const StageReport& r) {
  out << r.stage << ',' << r.step << ',' << r.time << ',' << r.porosity << ',' << r.mean_stress << ','
      << r.vertical_stress << ',' << r.top_stress << ',' << r.bottom_stress << ',' << r.unbalanced
      << ',' << r.friction_angle / kDegree << ',' << r.pipe_settlement << ',' << r.pipe_unbalanced << '\n'
      << std::flush;
}

std::string describe(const StageReport& r) {
  std::ostringstream line;
  line << std::setprecision(4) << "stage " << r.stage << ": step " << r.step << ", porosity "
       << r.porosity << ", mean stress " << r.mean_stress << " Pa, sigma_zz " << r.vertical_stress
       << " Pa, top " << r.top_stress << " Pa, bottom " << r.bottom_stress << " Pa, unbalanced "
       << r.unbalanced << ", friction " << r.friction_angle / kDegree << " deg";
  if (r.pipe_settlement != 0.0)
    line << ", pipe down " << r.pipe_settlement * 1e3 << " mm (unbalanced " << r.pipe_unbalanced << ")";
  return line.str();
}

}  // namespace

std::vector<ParticleSizeDistribution::Row> pullout_sand_psd() {
  // The laboratory curve × 59: the factor that puts 345 000 spheres in the
  // paper's box at porosity 0.41 (cases/deposition/README.md).
  std::vector<ParticleSizeDistribution::Row> rows = fraser_river_sand_scaled_psd();  // × 25
  for (auto& row : rows) row.diameter *= 59.0 / 25.0;
  return rows;
}

void apply_pull_guards(const SceneSettings& s, Simulation& simulation) {
  simulation.set_overlap_limit(s.overlap_limit);
  simulation.set_overlap_warning(s.overlap_warning,
                                 [](const std::string& message) { std::cerr << "warning: " << message << std::endl; });
  simulation.set_tunnelled_limit(s.tunnelled_limit);
}

CylinderRegion SceneSettings::pipe_region() const {
  CylinderRegion region;
  region.start = Vec3(box.lower[0] - kPipeMargin, pipe_centre[0], pipe_centre[1]);
  region.axis = Vec3::UnitX();
  region.length = box.upper[0] - box.lower[0] + 2.0 * kPipeMargin;
  region.radius = pipe_radius;
  return region;
}

SceneSettings read_scene_settings(const cf::CaseFile& file) {
  SceneSettings s;
  const cf::Section dem = file.root().section("dem");
  s.scene = dem.text("scene", "deposition", scene_names(), "the DEM scene");
  read_step_settings(dem, s.threads, s.local_damping, s.timestep_safety);
  if (const auto soil = dem.optional_section("soil")) {
    const bool has_psd = soil->has("psd");
    std::vector<ParticleSizeDistribution::Row> psd;
    s.soil = read_soil_section(*soil, psd);
    if (has_psd) s.psd = psd;
  }
  if (const auto walls = dem.optional_section("walls")) {
    s.wall_friction_deg = walls->number("friction_angle", s.wall_friction_deg, cf::between(0.0, 89.0),
                                        "soil-wall friction, degrees (paper 3.3: frictionless)");
    s.wall_stiffness = read_stiffness(*walls, "K_N of a sphere-wall contact (material.hpp WallStiffness)");
    walls->finish();
  }
  if (const auto interface = dem.optional_section("interface")) {
    s.interface_stiffness = read_stiffness(
        *interface, "K_N of a sphere-interface contact (rigid: 2 E r, 'equal to that of the particles')");
    // Rigid: K_N = 2 E_s r with the grain's modulus; the interface's is unused.
    interface->refuse_unless("particle_modulus", s.interface_stiffness != WallStiffness::rigid,
                             interface->path() + ".stiffness = \"rigid\" (K_N = 2 E r of the grain)");
    s.interface_modulus = interface->number("particle_modulus", s.interface_modulus, cf::positive(),
                                            "interface material modulus, Pa (Table 2: 150 MPa)");
    s.interface_stiffness_ratio = interface->number("stiffness_ratio", s.interface_stiffness_ratio,
                                                    cf::positive(), "K_T / K_N (Table 2: 0.7)");
    s.interface_friction_deg = interface->number("friction_angle", s.interface_friction_deg,
                                                 cf::between(0.0, 89.0),
                                                 "interface micro friction, degrees (Table 2: 40)");
    interface->finish();
  }
  if (const auto box = dem.optional_section("box")) {
    const auto size = box->numbers("size", {3.85, 0.5, 0.5}, 3, "box length, width, height, m",
                                   cf::positive());
    s.box = Box{{0, 0, 0}, {size[0], size[1], size[2]}};
    s.surcharge = box->number("surcharge", s.surcharge, cf::non_negative(),
                              "stress held by the servo top wall, Pa (paper 3.3: 5.6 kPa)");
    s.servo.gain = box->number("servo_gain", s.servo.gain, cf::between(1e-4, 1.0),
                               "fraction of the Newton step per step (servo_control.hpp)");
    s.servo.max_speed = box->number("servo_max_speed", 0.5, cf::positive(), "servo wall speed cap, m/s");
    const bool flexible_top =
        box->text("top_wall", "rigid", {"rigid", "flexible"},
                  "the servo top wall: one rigid plate holding the mean surcharge, or a membrane whose nodes each "
                  "hold it, as the sand it replaces would (wall_membrane.hpp)") == "flexible";
    box->refuse_unless("top_node_spacing", flexible_top, box->path() + ".top_wall = \"rigid\" (one plate)");
    const double spacing = box->number("top_node_spacing", 0.25, cf::positive(),
                                       "distance between the flexible top wall's nodes, m (several grains)");
    s.top_node_spacing = flexible_top ? spacing : 0.0;
    box->finish();
  } else {
    s.servo.max_speed = 0.5;
  }
  s.servo.target_stress = s.surcharge;
  if (const auto pipe = dem.optional_section("pipe")) {
    s.has_pipe = pipe->boolean("enabled", true, "a pipe along x through the box");
    s.pipe_radius = pipe->number("radius", s.pipe_radius, cf::positive(), "outer radius, m (114.3 mm OD)");
    const auto centre = pipe->numbers("centre", {0.5 * s.box.upper[1], 0.5 * s.box.upper[2]}, 2,
                                      "(y, z) of the pipe axis, m");
    s.pipe_centre = {centre[0], centre[1]};
    s.pipe_n_around = std::size_t(pipe->integer("n_around", 24, 3, 10000, "rigid pipe facets around"));
    s.pipe_n_along = std::size_t(pipe->integer("n_along", 40, 1, 100000, "rigid pipe segments along"));
    s.pipe_settles = pipe->text("packing_motion", "fixed", {"fixed", "settles"},
                                "the stand-in for the pipe while the packing is made: held in place, or free to "
                                "move vertically under the soil and its own weight (paper 3.3: the model settles "
                                "freely under gravity)") == "settles";
    pipe->refuse_unless("mass_per_length", s.pipe_settles,
                        pipe->path() + ".packing_motion = \"fixed\" (the stand-in is held in place)");
    s.pipe_mass_per_length =
        pipe->number("mass_per_length", s.pipe_mass_per_length, cf::positive(),
                     "mass of the settling stand-in per metre, kg/m (MDPE pipe 114.3 x 10.3 mm: 3.16)");
    if (s.has_pipe && (s.pipe_centre[0] - s.pipe_radius <= 0.0 || s.pipe_centre[0] + s.pipe_radius >= s.box.upper[1] ||
                       s.pipe_centre[1] - s.pipe_radius <= 0.0 || s.pipe_centre[1] + s.pipe_radius >= s.box.upper[2])) {
      pipe->fail("centre", "the pipe must lie inside the box cross-section");
    }
    pipe->finish();
  } else {
    s.pipe_centre = {0.5 * s.box.upper[1], 0.5 * s.box.upper[2]};
  }
  if (const auto packing = dem.optional_section("packing")) read_packing_section(file, *packing, s);
  s.generation.target_porosity = s.porosity;
  if (const auto shell = dem.optional_section("shell")) read_shell_section(*shell, s);
  if (const auto pull = dem.optional_section("pull")) {
    s.pull_speed = pull->number("speed", s.pull_speed, cf::positive(), "pull speed along x, m/s");
    s.pull_displacement = pull->number("displacement", s.pull_displacement, cf::positive(),
                                       "pull distance, m");
    s.overlap_limit = pull->number(
        "overlap_limit", s.overlap_limit, cf::between(0.0, 1.0),
        "stop the pull when two grains overlap by more than this fraction of the smaller radius, or a grain "
        "moves fast enough that meeting a rigid wall would press it that deep (0: off; sand at 10-100 kPa "
        "overlaps by 1e-4 to 1e-3)");
    s.overlap_warning = pull->number(
        "overlap_warning", s.overlap_warning, cf::between(0.0, 1.0),
        "warn (once, naming the grains) when two grains overlap by more than this fraction of the smaller radius; "
        "the run's largest overlap is in the DEM's log and dem_interface.csv (0: off)");
    if (s.overlap_limit > 0.0 && s.overlap_warning >= s.overlap_limit)
      pull->fail("overlap_warning", "must be below overlap_limit = " + std::to_string(s.overlap_limit) +
                                        ", where the run stops (lower it, or raise overlap_limit)");
    s.tunnelled_limit = static_cast<std::size_t>(pull->integer(
        "tunnelled_limit", static_cast<std::int64_t>(s.tunnelled_limit), 0, 1000000000,
        "stop the pull when more grains than this have tunnelled through the pipe or a wall (each lost its "
        "contact)"));
    s.interface_step_limit = pull->boolean(
        "interface_step_limit", s.interface_step_limit,
        "coupled runs: lower the coupling step to what the interface springs allow against the pipe's masses, "
        "and refuse a first step 10 times past it (false only to study a solver's own step alone)");
    s.stress_controlled_sides =
        pull->text("side_walls", "fixed", {"fixed", "stress"},
                   "the two side walls across the pipe during the coupled pull: fixed in place (paper 3.1), or "
                   "holding the normal stress they carry when the pull starts, as soil beyond them would") ==
        "stress";
    s.stress_controlled_front =
        pull->text("front_wall", "fixed", {"fixed", "stress"},
                   "the front wall, which the pipe is pulled out through, during the coupled pull: fixed in place "
                   "(paper 3.1), or holding the normal stress it carries when the pull starts, as soil beyond it "
                   "would") == "stress";
    // Below the pipe's radius plus the smallest grain's diameter, no grain
    // can pass between the rim and the pipe and leave the box.
    double smallest = ParticleSizeDistribution(s.psd).min_diameter();
    if (s.shell) smallest = std::min(smallest, ParticleSizeDistribution(s.shell->psd).min_diameter());
    s.front_opening_radius = pull->number(
        "front_opening_radius", 0.0, cf::non_negative(),
        "radius of an opening in the front wall about the pipe's axis, which the pipe leaves the box through as in "
        "the laboratory, m (0: a closed wall, paper 3.1)");
    if (s.front_opening_radius != 0.0 &&
        !(s.front_opening_radius > s.pipe_radius && s.front_opening_radius < s.pipe_radius + smallest)) {
      std::ostringstream expected;
      expected << "expected 0 (a closed wall) or a radius between the pipe's, " << s.pipe_radius
               << " m, and that plus the smallest grain's diameter, " << s.pipe_radius + smallest
               << " m (no grain can then leave the box through it)";
      pull->fail("front_opening_radius", expected.str());
    }
    if ((s.stress_controlled_front || s.front_opening_radius > 0.0) && (s.scene != "pullout" || !s.has_pipe)) {
      pull->fail(s.stress_controlled_front ? "front_wall" : "front_opening_radius",
                 "applies to the coupled pull-out (dem.scene = \"pullout\") only");
    }
    pull->finish();
  }
  if (const auto output = dem.optional_section("output")) {
    s.record_interval = output->number("record_interval", s.record_interval, cf::positive(),
                                       "simulated time between two rows of the series, s");
    s.snapshots = output->boolean("snapshots", true, "write particle snapshots (HDF5 + XDMF)");
    s.energy_balance = output->boolean("energy_balance", s.energy_balance,
                                       "coupled run: keep the soil's energy ledger (dem_energy.csv) for the coupled "
                                       "energy balance of summary.json");
    s.snapshots_at = output->numbers("snapshots_at", s.snapshots_at, 0,
                                     "leading-end displacements at which the coupled pull-out writes a particle "
                                     "snapshot, m (paper Figures 15-16: 0.014)",
                                     cf::positive());
    output->finish();
  }
  dem.finish();
  return s;
}

SceneMaterials make_scene_materials(const SceneSettings& s) {
  SceneMaterials m;
  PairProperties soil_pair;
  soil_pair.stiffness_ratio = s.soil.stiffness_ratio;
  soil_pair.friction_angle = s.soil.friction_angle_deg * kDegree;
  soil_pair.rolling = s.soil.rolling_coefficient > 0.0;
  soil_pair.rolling_stiffness = s.soil.rolling_coefficient;
  soil_pair.rolling_limit = s.soil.rolling_limit;
  PairProperties wall_pair = soil_pair;
  wall_pair.friction_angle = s.wall_friction_deg * kDegree;
  wall_pair.rolling = false;
  wall_pair.wall_stiffness = s.wall_stiffness;
  // The interface has no rolling resistance (Table 2 lists none for it).
  PairProperties interface_pair = soil_pair;
  interface_pair.stiffness_ratio = s.interface_stiffness_ratio;
  interface_pair.friction_angle = s.interface_friction_deg * kDegree;
  interface_pair.rolling = false;
  interface_pair.wall_stiffness = s.interface_stiffness;
  m.soil = m.table.add({"soil", s.soil.particle_modulus, s.soil.density}, soil_pair);
  m.wall = m.table.add({"wall", s.soil.particle_modulus, s.soil.density}, wall_pair);
  m.interface = m.table.add({"interface", s.interface_modulus, s.soil.density}, interface_pair);
  m.table.set_pair(m.soil, m.soil, soil_pair);
  m.table.set_pair(m.soil, m.wall, wall_pair);
  m.table.set_pair(m.soil, m.interface, interface_pair);
  return m;
}

SceneModel make_scene_model(const SceneSettings& s, const Packing& packing, bool rigid_pipe,
                            const std::optional<Box>& box) {
  SceneModel model;
  model.materials = make_scene_materials(s);
  ParticleStore particles;
  add_packing(particles, packing, model.materials.soil, model.materials.table);
  SimulationSettings settings;
  settings.threads = s.threads;
  settings.integrator.local_damping = s.local_damping;
  settings.timestep_safety = s.timestep_safety;
  model.simulation = std::make_unique<Simulation>(std::move(particles), model.materials.table, settings);
  BoxSceneSettings b;
  b.box = box.value_or(s.box);
  b.wall_material = model.materials.wall;
  b.servo_top = s.servo;
  b.top_node_spacing = s.top_node_spacing;
  // The packing stage (rigid pipe) always has fixed sides; the choice is the pull's.
  b.stress_controlled_sides = !rigid_pipe && s.stress_controlled_sides;
  b.stress_controlled_front = !rigid_pipe && s.stress_controlled_front;
  b.side_servo = s.servo;
  if (rigid_pipe && s.has_pipe) {
    b.pipe = PipeSurfaceSettings{s.pipe_region(), s.pipe_n_around, s.pipe_n_along, model.materials.interface,
                                 std::nullopt};
    if (s.pipe_settles) {
      VerticalFreedom freedom;
      freedom.mass = s.pipe_mass_per_length * b.pipe->region.length;
      freedom.gravity_z = settings.integrator.gravity.z();
      freedom.local_damping = settings.integrator.local_damping;
      b.pipe->vertical_freedom = freedom;
    }
  }
  model.box = std::make_unique<BoxScene>(*model.simulation, b);
  // A packing left under a flexible top wall: the wall goes back where the
  // grains are (a flat wall at the mean height would cut into the high spots).
  if (!packing.top_membrane_offsets.empty()) {
    WallMembrane* membrane = model.box->top().membrane();
    if (membrane == nullptr || membrane->n_nodes() != packing.top_membrane_offsets.size()) {
      throw std::invalid_argument(
          "dem.box.top_wall: the packing was left under a flexible top wall of " +
          std::to_string(packing.top_membrane_offsets.size()) + " nodes, but the case has " +
          (membrane == nullptr ? std::string("a rigid one") : std::to_string(membrane->n_nodes()) + " nodes") +
          "; use the same top_wall and top_node_spacing as the stage that made it");
    }
    membrane->restore(packing.top_membrane_offsets,
                      std::vector<double>(packing.top_membrane_offsets.size(), 0.0));
  }
  return model;
}

void distribute_under_mpi(SceneModel& model) {
  if (!launched_by_mpi() || !mpi_built()) return;
  const Box box = model.box->box();
  model.simulation->distribute(std::make_unique<DomainDecomposition>(
      Communicator::world(), Vec3(box.lower[0], box.lower[1], box.lower[2]), Vec3(box.upper[0], box.upper[1], box.upper[2])));
}

Packing packing_of(const SceneModel& model) {
  Packing packing = packing_of(model.simulation->particles(), model.box->box());
  if (const WallMembrane* membrane = model.box->top().membrane()) packing.top_membrane_offsets = membrane->offsets();
  return packing;
}

namespace {

// radial_profile.csv of a packing around a pipe: porosity, grain size and
// stresses in 10 mm rings from the pipe's surface to the nearest wall, so
// that a zoned packing's boundary can be inspected (radial_profile.hpp).
void write_radial_profile(const SceneModel& model, const Simulation& grains, const SceneSettings& s,
                          const SceneSettings& grown, const TriangleSurface& pipe, const std::filesystem::path& out) {
  const double axis_y = grown.pipe_centre[0];
  const double axis_z = grown.pipe_centre[1] + pipe.vertical_offset();
  const Box& box = model.box->box();
  const double room = std::min({axis_y - box.lower[1], box.upper[1] - axis_y, axis_z - box.lower[2],
                                box.upper[2] - axis_z});
  if (room <= s.pipe_radius + 0.01) return;
  const auto bins = radial_profile(grains, axis_y, axis_z, s.pipe_radius, room, 0.01, box.lower[0],
                                   box.upper[0]);
  std::ofstream csv(out / "radial_profile.csv");
  csv << "# rings about the pipe axis, from its surface to the nearest wall: r in m from the axis, "
         "stresses in Pa (compression positive)\n";
  csv << "r_inner,r_outer,porosity,grains,mean_diameter,sigma_rr,sigma_tt,sigma_zz,mean_stress,contacts\n";
  for (const RadialBin& b : bins) {
    csv << b.inner << ',' << b.outer << ',' << b.porosity << ',' << b.grains << ',' << b.mean_diameter << ','
        << b.radial_stress << ',' << b.hoop_stress << ',' << b.vertical_stress << ',' << b.mean_stress << ','
        << b.contacts << '\n';
  }
}

}  // namespace

double free_surface_stress(const SceneSettings& s) {
  // A bed whose surface is free (no surcharge): a servo wall whose target is
  // 0 only ever retreats, so the top wall stayed where the raised cloud put
  // it, the container measured up to it, and the porosity never came down to
  // its target (the chamber's slice: 0.517 after the growth, 0.527 after a
  // round). While the packing is made the wall rests on the surface with the
  // weight of a tenth of one median grain's layer, rho_s g (1 - n) d50 / 10:
  // 24 Pa at the paper-resolution grading, 0.25 % of the geostatic stress at
  // the chamber pipe's depth (0.6 m), so the bed is that of a free surface.
  const double d50 = ParticleSizeDistribution(s.psd).diameter_at_fraction(0.5);
  const double gravity = IntegratorSettings{}.gravity.norm();  // the scenes' gravity
  return 0.1 * s.soil.density * gravity * (1.0 - s.porosity) * d50;
}

SceneModel generate_scene_packing(const SceneSettings& s, const std::filesystem::path& out,
                                  const std::function<void(const std::string&)>& log) {
  std::filesystem::create_directories(out);
  // A settling stand-in starts at the same fraction of the raised cloud box's
  // height as it should end at in the packed box, so that the bed's
  // compaction brings it close to its case position (from the case position
  // it went down by 25 mm in the quick case: the loose cloud under it is
  // 10 % thicker than the packed soil).
  SceneSettings grown = s;
  const bool free_surface = s.surcharge == 0.0;
  if (free_surface) grown.servo.target_stress = free_surface_stress(s);
  if (s.has_pipe && s.pipe_settles && s.loose_porosity > s.porosity) {
    const double height = s.box.upper[2] - s.box.lower[2];
    const double footprint = (s.box.upper[0] - s.box.lower[0]) * (s.box.upper[1] - s.box.lower[1]);
    const double pores = container_volume(s.box, s.pipe_region());
    const double raised = height + pores / footprint * ((1.0 - s.porosity) / (1.0 - s.loose_porosity) - 1.0);
    grown.pipe_centre[1] = s.box.lower[2] + (s.pipe_centre[1] - s.box.lower[2]) * raised / height;
  }
  CloudSettings cloud;
  cloud.box = s.box;
  if (s.has_pipe) cloud.pipe = grown.pipe_region();
  cloud.porosity = s.porosity;
  cloud.loose_porosity = s.loose_porosity;
  cloud.seed = s.seed;
  cloud.shell = s.shell;
  std::size_t shell_grains = 0;
  const Packing final_packing = make_cloud(ParticleSizeDistribution(s.psd), cloud, &shell_grains);
  Packing scaled = final_packing;
  for (double& r : scaled.radii) r *= cloud.radius_scale;
  SceneModel model = make_scene_model(grown, scaled, true, final_packing.box);
  distribute_under_mpi(model);  // a distributed packing: every rank steps its part, rank 0 writes
  const bool writes = Communicator::world().rank() == 0;
  std::ostringstream line;
  line << "cloud: " << final_packing.size() << " particles (d50 "
       << ParticleSizeDistribution(s.psd).diameter_at_fraction(0.5) * 1e3 << " mm) in a box "
       << s.box.upper[0] << " x " << s.box.upper[1] << " x " << final_packing.box->upper[2]
       << " m (raised from " << s.box.upper[2] << "), dt " << model.simulation->timestep() << " s";
  if (s.shell) {
    line << "; " << shell_grains << " of them in a shell " << s.shell->thickness * 1e3
         << " mm thick around the pipe (d50 "
         << ParticleSizeDistribution(s.shell->psd).diameter_at_fraction(0.5) * 1e3 << " mm)";
  }
  if (free_surface) {
    line << "; no surcharge: the top wall rests on the free surface with " << std::setprecision(3)
         << grown.servo.target_stress << " Pa while the packing is made (a tenth of a median grain's layer)";
  }
  log(line.str());
  std::ofstream stages;
  if (writes) stages.open(out / "stages.csv");
  stages << "stage,step,time,porosity,mean_stress,vertical_stress,top_stress,bottom_stress,unbalanced,"
            "friction_deg,pipe_settlement,pipe_unbalanced\n";
  // A progress line at most once a second (the launcher shows it, with its
  // rate and ETA): the steps so far against the most the current stage may
  // still take, so the ETA is that of the stage's end at the latest (a stage
  // that comes to rest, or to the target porosity, ends sooner).
  const std::int64_t first_step = model.simulation->step_index();
  auto last_line = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  const auto tell = [&](const GenerationProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_line < std::chrono::seconds(1)) return;
    last_line = now;
    const std::int64_t done = model.simulation->step_index() - first_step;
    const std::int64_t left = std::max<std::int64_t>(0, p.stage_step_budget - p.stage_step);
    std::cout << protocol::progress_line(std::uint64_t(done), std::uint64_t(done + left), p.time,
                                         p.time + double(left) * model.simulation->timestep(),
                                         {{"porosity", p.porosity}, {"unbalanced", p.unbalanced}})
              << std::endl;
  };
  generate_packing(*model.simulation, *model.box, model.materials.soil, final_packing.radii, s.generation,
                   [&](const StageReport& r) {
                     write_stage(stages, r);
                     log(describe(r));
                   },
                   tell);
  // Distributed: the whole run on rank 0, which writes what one rank would.
  const double porosity = model.box->porosity(*model.simulation);  // collective
  const std::unique_ptr<Simulation> whole = model.simulation->gather_on_root();
  const Simulation& grains = whole ? *whole : *model.simulation;
  if (!writes) {
    save_state(*model.simulation, out / "state.h5");  // collective
    return model;
  }
  {
    // The packing's state as its preparation left it: the coordination
    // number (grain-grain contacts per grain, rattlers counted) tells two
    // packings of one porosity apart.
    const Simulation& sim = grains;
    const std::size_t pair_contacts = whole ? whole->contact_statistics().pair_contacts : sim.n_pair_contacts();
    std::ostringstream line;
    line << std::setprecision(4) << "packed: " << sim.particles().size() << " grains, porosity " << porosity
         << ", coordination number "
         << 2.0 * double(pair_contacts) / double(std::max<std::size_t>(1, sim.particles().size()));
    // The deepest contact: a load too heavy for the grains' stiffness shows
    // here first (the pull stops past [dem.pull] overlap_limit).
    const Simulation::LargestOverlap deepest = sim.largest_overlap();
    line << ", largest overlap " << deepest.ratio << " of the smaller radius (grains " << deepest.id1 << " and "
         << deepest.id2 << ")";
    if (s.overlap_warning > 0.0 && deepest.ratio > s.overlap_warning)
      line << ": past [dem.pull] overlap_warning = " << s.overlap_warning
           << ", the linear contact law is stretched (the pull stops past overlap_limit = " << s.overlap_limit << ")";
    log(line.str());
    // The rounds stop at the target, but a bed set moving by the last
    // lowering of the friction goes on densifying when it is restored.
    if (std::abs(porosity - s.porosity) > s.generation.porosity_tolerance) {
      std::ostringstream warning;
      warning << std::setprecision(4) << "warning: the packing's porosity " << porosity
              << " is outside [dem.packing] porosity = " << s.porosity << " +/- porosity_tolerance = "
              << s.generation.porosity_tolerance
              << " (stages.csv: the bed densified after the last round; a friction_reduction nearer 1 "
                 "lowers the friction in smaller steps)";
      log(warning.str());
    }
  }
  Packing result = packing_of(grains.particles(), model.box->box());
  if (const WallMembrane* membrane = model.box->top().membrane()) result.top_membrane_offsets = membrane->offsets();
  if (const TriangleSurface* pipe = model.box->pipe(); pipe != nullptr && s.pipe_settles) {
    // The coupled run builds the FE pipe at the case's axis: the packing is
    // saved in the frame in which the settled pipe is there, every grain and
    // wall moved up by the distance the pipe ended below it (the floor then
    // off z = 0 by as much, the soil under the pipe as thick as it settled to).
    const double raise = s.pipe_centre[1] - (grown.pipe_centre[1] + pipe->vertical_offset());
    for (auto& x : result.positions) x[2] += raise;
    result.box.value().lower[2] += raise;  // packing_of always gives the box
    result.box.value().upper[2] += raise;
    std::ostringstream line;
    line << "the pipe went down " << -pipe->vertical_offset() * 1e3 << " mm with the bed, from z = "
         << grown.pipe_centre[1] << " to " << grown.pipe_centre[1] + pipe->vertical_offset()
         << " m; packing.h5 is saved with its axis at the case's z = " << s.pipe_centre[1]
         << " m, grains and walls raised by " << raise * 1e3 << " mm";
    log(line.str());
  }
  if (const TriangleSurface* pipe = model.box->pipe()) write_radial_profile(model, grains, s, grown, *pipe, out);
  save_packing(result, out / "packing.h5");
  write_packing_csv(result, out / "packing.csv");
  save_state(*model.simulation, out / "state.h5");
  return model;
}

}  // namespace fdcosim::dem
