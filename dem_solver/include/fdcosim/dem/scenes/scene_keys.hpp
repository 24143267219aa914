// The case keys that every DEM scene reads the same way, under the same
// names: [dem.soil] (the micro-parameters, paper Table 2, and the sieve
// curve), [dem] threads, local_damping, timestep_safety, ranks and mpiexec, [dem.packing]
// file, porosity, porosity_tolerance and seed.
#pragma once

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/dem/engine/particle_size_distribution.hpp"
#include "fdcosim/dem/scenes/triaxial_scene.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// Reads [dem.soil]: the micro-parameters (Table 2) and the sieve curve
/// (rows diameter m, percent passing) into `psd`.
SoilMicroParameters read_soil_section(const casefile::Section& soil,
                                      std::vector<ParticleSizeDistribution::Row>& psd);

/// Reads the key `psd` of a section (rows diameter m, percent passing),
/// `fallback` when absent; a curve that is not a sieve curve is refused.
std::vector<ParticleSizeDistribution::Row> read_psd(const casefile::Section& section,
                                                    const std::vector<ParticleSizeDistribution::Row>& fallback,
                                                    const char* doc);

/// Reads [dem] threads, local_damping and timestep_safety (the integrator's), and
/// validates ranks and mpiexec (the launcher's: casefile::read_solver_launch).
void read_step_settings(const casefile::Section& dem, int& threads, double& local_damping, double& timestep_safety);

/// [dem.packing]'s keys that every scene's packing has.
struct PackingKeys {
  std::filesystem::path file;  ///< a packing to start from; empty: make one
  double porosity;             ///< target porosity
  double porosity_tolerance;   ///< accepted distance from it
  std::uint64_t seed;          ///< random seed of the cloud
};

/// Reads [dem.packing] file (resolved against the case's folder), porosity,
/// porosity_tolerance and seed; `defaults` where a key is absent.
PackingKeys read_packing_keys(const casefile::CaseFile& file, const casefile::Section& packing,
                              const PackingKeys& defaults);

/// Refuses `keys` in `section`, naming the section `to` that every scene
/// reads them from.
void refuse_moved_keys(const casefile::Section& section, const std::vector<std::string>& keys, const std::string& to);

}  // namespace fdcosim::dem
