#include "fdcosim/dem/scenes/triaxial_case.hpp"

#include "scene_list.hpp"

#include "fdcosim/dem/io/particle_io.hpp"
#include "fdcosim/dem/scenes/scene_keys.hpp"
#include "fdcosim/dem/scenes/triaxial_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace fdcosim::dem {

namespace cf = casefile;

namespace {

void read_test(const cf::Section& t, TriaxialSettings& s) {
  s.n_particles = t.integer("particles", s.n_particles, 50, 10000000,
                            "about how many particles the sample has (sets its size)");
  s.aspect_ratio = t.number("aspect_ratio", s.aspect_ratio, cf::between(0.25, 4.0), "height / width of the cell");
  s.porosity_wall_margin = t.number("porosity_wall_margin", s.porosity_wall_margin, cf::non_negative(),
                                    "the target porosity is that of the cell less this margin along every "
                                    "wall, in d50 (0: the whole cell)");
  s.confining_stress = t.number("confining_stress", s.confining_stress, cf::positive(),
                                "confining stress sigma_3, Pa (paper 3.2: 25 kPa)");
  s.axial_strain_rate = t.number("axial_strain_rate", s.axial_strain_rate, cf::positive(),
                                 "engineering axial strain rate of the compression, 1/s");
  s.final_axial_strain = t.number("final_axial_strain", s.final_axial_strain, cf::between(0.005, 0.5),
                                  "axial strain at which the compression stops");
  s.initial_porosity = t.number("initial_porosity", s.initial_porosity, cf::between(0.3, 0.9),
                                "porosity of the cell when the radii reach full size (loose)");
  s.initial_size_fraction = t.number("initial_size_fraction", s.initial_size_fraction, cf::between(0.1, 1.0),
                                     "radii of the initial cloud / final radii");
  s.expansion_steps = t.integer("expansion_steps", s.expansion_steps, 10, 100000000,
                                "steps over which the radii grow to full size");
  s.friction_reduction = t.number("friction_reduction", s.friction_reduction, cf::between(0.05, 0.99),
                                  "factor on the micro friction per compaction round");
  s.compaction_friction_deg =
      t.number("compaction_friction", s.compaction_friction_deg, cf::between(0.0, 89.0),
               "micro friction of the first compaction round, degrees (0: the soil's friction_angle)");
  s.compaction_rolling = t.boolean("compaction_rolling", s.compaction_rolling,
                                   "rolling resistance on while compacting (a looser start: the target is "
                                   "approached from above)");
  s.rest_unbalanced_force = t.number("rest_unbalanced_force", s.rest_unbalanced_force, cf::positive(),
                                     "at rest: unbalanced force ratio below this");
  s.consolidation_tolerance = t.number("consolidation_tolerance", s.consolidation_tolerance, cf::positive(),
                                       "consolidated: every wall stress within this relative error");
  s.max_consolidation_steps = t.integer("max_consolidation_steps", s.max_consolidation_steps, 1000, 1000000000,
                                        "step budget of each compaction round and of the consolidation");
  s.servo_gain = t.number("servo_gain", s.servo_gain, cf::between(1e-4, 1.0),
                          "fraction of the Newton step of the servo law per step");
  s.servo_integral_time = t.number("servo_integral_time", s.servo_integral_time, cf::non_negative(),
                                   "integral time of the servo, s (0: proportional only)");
  s.servo_follow_boundary = t.boolean("servo_follow_boundary", s.servo_follow_boundary,
                                      "servo walls also move at the mean normal speed of the particles "
                                      "touching them (holds sigma_3 through slip events)");
  s.servo_speed_factor = t.number("servo_speed_factor", s.servo_speed_factor, cf::positive(),
                                  "servo wall speed cap / axial platen speed");
  s.preparation_strain_rate = t.number("preparation_strain_rate", s.preparation_strain_rate, cf::positive(),
                                       "strain rate whose platen speed sets the servo speed cap while preparing, 1/s");
  s.record_strain_interval = t.number("record_strain_interval", s.record_strain_interval, cf::positive(),
                                      "axial strain between two recorded samples");
  s.rest_after_shear = t.boolean("rest_after_shear", s.rest_after_shear,
                                 "after the compression, hold the platens until the sample is at rest "
                                 "(the static check of the wall stresses against the contacts)");
  refuse_moved_keys(t, {"local_damping", "timestep_safety"}, "[dem]");
  refuse_moved_keys(t, {"porosity", "porosity_tolerance", "seed", "file"}, "[dem.packing]");
  t.finish();
}

// [dem.packing]: the sample's porosity and seed (with their tolerance), or a
// packing to start from, under the same keys as the box scenes'.
void read_packing_section(const cf::CaseFile& file, const cf::Section& p, TriaxialSettings& s) {
  const PackingKeys keys = read_packing_keys(file, p, {s.packing_file, s.porosity, s.porosity_tolerance, s.seed});
  s.packing_file = keys.file;
  s.porosity = keys.porosity;
  s.porosity_tolerance = keys.porosity_tolerance;
  s.seed = keys.seed;
  if (!s.packing_file.empty()) {
    // an imported sample is taken as it is: nothing is prepared
    p.refuse_unless("porosity", false, p.path() + ".file (the sample's own porosity)");
    p.refuse_unless("seed", false, p.path() + ".file");
  }
  p.finish();
}

}  // namespace

TriaxialSettings read_triaxial_settings(const cf::CaseFile& file) {
  const cf::Section dem = file.root().section("dem");
  TriaxialSettings s;
  const std::string scene = dem.text("scene", "triaxial", scene_names(), "the DEM scene");
  if (scene != "triaxial") dem.fail("scene", "a triaxial test reads a case of scene \"triaxial\"");
  read_step_settings(dem, s.threads, s.local_damping, s.timestep_safety);
  if (const auto soil = dem.optional_section("soil")) {
    s.soil = read_soil_section(*soil, s.psd);
  }
  if (const auto packing = dem.optional_section("packing")) read_packing_section(file, *packing, s);
  if (const auto test = dem.optional_section("triaxial")) read_test(*test, s);
  dem.finish();
  return s;
}

namespace {

// The median diameter by mass of a packing's grains (the d50 of a sieve curve).
double mass_median_diameter(const Packing& packing) {
  std::vector<double> radii = packing.radii;
  std::sort(radii.begin(), radii.end());
  double total = 0.0;
  for (const double r : radii) total += r * r * r;
  double passing = 0.0;
  for (const double r : radii) {
    passing += r * r * r;
    if (passing >= 0.5 * total) return 2.0 * r;
  }
  return radii.empty() ? 0.0 : 2.0 * radii.back();
}

// An imported sample as the triaxial's stages 4-5 take it: its cell is the
// packing's box, or the grains' bounding box when the file gives none.
PreparedTriaxialSample imported_sample(const std::filesystem::path& file) {
  PreparedTriaxialSample sample;
  sample.packing = read_packing(file);
  if (sample.packing.size() == 0) throw std::invalid_argument("[dem.packing] file " + file.string() + " holds no grains");
  if (!sample.packing.box) {
    Box box{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
    for (std::size_t i = 0; i < sample.packing.size(); ++i)
      for (int axis = 0; axis < 3; ++axis) {
        box.lower[axis] = std::min(box.lower[axis], sample.packing.positions[i][axis] - sample.packing.radii[i]);
        box.upper[axis] = std::max(box.upper[axis], sample.packing.positions[i][axis] + sample.packing.radii[i]);
      }
    sample.packing.box = box;
  }
  sample.d50 = mass_median_diameter(sample.packing);
  return sample;  // particle_modulus 0: built at the case's own
}

class TriaxialScene final : public Scene {
 public:
  std::string name() const override { return "triaxial"; }
  std::string summary() const override {
    return "the drained triaxial test of the soil (paper 3.2), alone: triaxial.h5, summary.json";
  }
  void check(const cf::CaseFile& file) const override { read_triaxial_settings(file); }
  int run_alone(const cf::CaseFile& file, const std::filesystem::path& out) const override {
    return run_triaxial_case(file, out);
  }
};

}  // namespace

const Scene& scene_list::triaxial() {
  static const TriaxialScene scene;
  return scene;
}

int run_triaxial_case(const cf::CaseFile& file, const std::filesystem::path& out_dir) {
  const TriaxialSettings settings = read_triaxial_settings(file);
  const TriaxialLog log = [](const std::string& line) { std::cout << line << std::endl; };
  TriaxialResult result;
  if (settings.packing_file.empty()) {
    result = run_triaxial(settings, log);
  } else {
    const PreparedTriaxialSample sample = imported_sample(settings.packing_file);
    std::cout << "triaxial: the sample of " << settings.packing_file.string() << ", " << sample.packing.size()
              << " grains, d50 " << 1e3 * sample.d50 << " mm, taken as it is: consolidation and shear" << std::endl;
    result = run_triaxial_on(sample, settings, log);
  }
  write_triaxial_results(result, settings, out_dir);
  const MacroProperties& p = result.properties;
  std::printf(
      "triaxial: peak friction angle %.1f deg (Table 1: 45), residual %.1f deg, E = %.1f MPa (Table 1: 40), "
      "nu = %.2f (Table 1: 0.3), dilation %.1f deg; %.0f s; results in %s\n",
      p.peak_friction_angle_deg, p.residual_friction_angle_deg, p.youngs_modulus / 1e6, p.poisson_ratio,
      p.dilation_angle_deg, result.wall_time, out_dir.string().c_str());
  return 0;
}

}  // namespace fdcosim::dem
