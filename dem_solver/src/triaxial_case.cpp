#include "fdcosim/dem/triaxial_case.hpp"

#include "fdcosim/dem/triaxial_output.hpp"

#include <cstdio>
#include <iostream>

namespace fdcosim::dem {

namespace cf = casefile;

SoilMicroParameters read_soil_section(const cf::Section& soil,
                                      std::vector<ParticleSizeDistribution::Row>& psd) {
  SoilMicroParameters m;
  m.density = soil.number("density", m.density, cf::positive(), "particle density, kg/m^3 (Table 1: Gs 2.72)");
  m.particle_modulus = soil.number("particle_modulus", m.particle_modulus, cf::positive(),
                                   "particle modulus E of eq. 4, Pa (Table 2: 150 MPa)");
  m.stiffness_ratio = soil.number("stiffness_ratio", m.stiffness_ratio, cf::positive(),
                                  "K_T / K_N, alpha (Table 2: 0.7)");
  m.friction_angle_deg = soil.number("friction_angle", m.friction_angle_deg, cf::between(0.0, 89.0),
                                     "micro friction angle of eq. 5, degrees (Table 2: 45)");
  m.rolling_coefficient = soil.number("rolling_coefficient", m.rolling_coefficient, cf::non_negative(),
                                      "rolling resistance coefficient beta_r of eq. 8 (Table 2: 0.15; 0: none)");
  m.rolling_limit = soil.number("rolling_limit", m.rolling_limit, cf::non_negative(),
                                "eta_r of eq. 7, limit of the rolling moment (Table 2: 1)");
  psd = read_psd(soil, fraser_river_sand_scaled_psd(), "sieve curve, rows [diameter m, percent passing] (Figure 2, scaled)");
  soil.finish();
  return m;
}

std::vector<ParticleSizeDistribution::Row> read_psd(const cf::Section& section,
                                                    const std::vector<ParticleSizeDistribution::Row>& fallback,
                                                    const char* doc) {
  std::vector<std::vector<double>> default_rows;
  for (const auto& row : fallback) default_rows.push_back({row.diameter, row.percent_passing});
  const auto rows = section.table("psd", default_rows, 2, doc);
  std::vector<ParticleSizeDistribution::Row> psd;
  for (const auto& row : rows) psd.push_back({row[0], row[1]});
  try {
    ParticleSizeDistribution check(psd);
  } catch (const std::invalid_argument& error) {
    section.fail("psd", error.what());
  }
  return psd;
}

namespace {

void read_test(const cf::Section& t, TriaxialSettings& s) {
  s.n_particles = t.integer("particles", s.n_particles, 50, 10000000,
                            "about how many particles the sample has (sets its size)");
  s.aspect_ratio = t.number("aspect_ratio", s.aspect_ratio, cf::between(0.25, 4.0), "height / width of the cell");
  s.porosity = t.number("porosity", s.porosity, cf::between(0.2, 0.7), "target porosity (Table 1: 0.41)");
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
  s.porosity_tolerance = t.number("porosity_tolerance", s.porosity_tolerance, cf::positive(),
                                  "compaction stops once the porosity is within this of the target");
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
  s.local_damping = t.number("local_damping", s.local_damping, cf::between(0.0, 0.99),
                             "YADE's local non-viscous damping");
  s.timestep_safety = t.number("timestep_safety", s.timestep_safety, cf::between(1e-3, 1.0),
                               "fraction of the stable timestep used");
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
  s.seed = static_cast<std::uint64_t>(t.integer("seed", 1, 0, 1000000000, "random seed of the sample"));
  t.finish();
}

}  // namespace

TriaxialSettings read_triaxial_settings(const cf::Section& dem) {
  TriaxialSettings s;
  dem.text("scene", "triaxial", {"triaxial"}, "the DEM scene");
  s.threads = static_cast<int>(dem.integer("threads", 0, 0, 1024, "OpenMP threads (0: the OpenMP default)"));
  if (const auto soil = dem.optional_section("soil")) {
    s.soil = read_soil_section(*soil, s.psd);
  }
  if (const auto test = dem.optional_section("triaxial")) read_test(*test, s);
  dem.finish();
  return s;
}

int run_triaxial_case(const cf::CaseFile& file, const std::filesystem::path& out_dir) {
  const TriaxialSettings settings = read_triaxial_settings(file.root().section("dem"));
  const TriaxialResult result = run_triaxial(settings, [](const std::string& line) {
    std::cout << line << std::endl;
  });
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
