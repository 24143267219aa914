#include "fdcosim/dem/scenes/scene_keys.hpp"

#include "fdcosim/case/solver_launch.hpp"
#include "fdcosim/dem/scenes/triaxial_scene.hpp"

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

void read_step_settings(const cf::Section& dem, int& threads, double& local_damping, double& timestep_safety) {
  // ranks and mpiexec are the launcher's (it starts the ranks through
  // mpiexec); the DEM takes its rank count from the MPI launcher that
  // started it, and validates the keys so a bad one is refused here too.
  threads = casefile::read_solver_launch(dem).threads;
  local_damping = dem.number("local_damping", local_damping, cf::between(0.0, 0.99),
                             "YADE's local non-viscous damping (0.2)");
  timestep_safety = dem.number("timestep_safety", timestep_safety, cf::between(1e-3, 2.0),
                               "fraction of the smaller of the p-wave step r / sqrt(E / rho) and the contact "
                               "step sqrt(m / (2 E r)) (default 0.5; above 1 only to find where it breaks, "
                               "cases/hard)");
}

PackingKeys read_packing_keys(const cf::CaseFile& file, const cf::Section& p, const PackingKeys& defaults) {
  PackingKeys keys = defaults;
  const std::string packing_file = p.text(
      "file", "", {},
      "packing to start from: CSV x,y,z,r (a first line '# box X0 Y0 Z0 X1 Y1 Z1' gives its box) or HDF5 "
      "from a deposition; empty: make one");
  if (!packing_file.empty()) keys.file = file.resolve(packing_file);
  keys.porosity = p.number("porosity", defaults.porosity, cf::between(0.2, 0.8), "target porosity (Table 1: 0.41)");
  keys.porosity_tolerance = p.number("porosity_tolerance", defaults.porosity_tolerance, cf::positive(),
                                     "accepted distance from the target porosity (compaction stops within it)");
  keys.seed = static_cast<std::uint64_t>(
      p.integer("seed", static_cast<std::int64_t>(defaults.seed), 0, 1000000000, "random seed of the cloud"));
  return keys;
}

void refuse_moved_keys(const cf::Section& section, const std::vector<std::string>& keys, const std::string& to) {
  for (const std::string& key : keys)
    if (section.has(key)) section.fail(key, "this key is read from " + to + " in every DEM scene: move it there");
}

}  // namespace fdcosim::dem
