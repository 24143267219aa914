// The triaxial scene as a case: `[dem] scene = "triaxial"` runs it through
// `fdcosim-dem --case CASE --out DIR` (and so `fdcosim run CASE`), DEM alone.
//
//   [dem]            scene, threads
//   [dem.soil]       the micro-parameters (paper Table 2) and the sieve curve
//   [dem.triaxial]   the sample, the loading and the numerics of the test
//
// Every key has a default, a range and a doc string (see read_triaxial_settings);
// cases/triaxial_frs/README.md lists them.
#pragma once

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/dem/triaxial_scene.hpp"

#include <filesystem>

namespace fdcosim::dem {

/// Reads [dem.soil], shared by every DEM scene: the micro-parameters (Table 2)
/// and the sieve curve (rows diameter m, percent passing) into `psd`.
SoilMicroParameters read_soil_section(const casefile::Section& soil,
                                      std::vector<ParticleSizeDistribution::Row>& psd);

/// Reads the key `psd` of a section (rows diameter m, percent passing),
/// `fallback` when absent; a curve that is not a sieve curve is refused.
std::vector<ParticleSizeDistribution::Row> read_psd(const casefile::Section& section,
                                                    const std::vector<ParticleSizeDistribution::Row>& fallback,
                                                    const char* doc);

/// Reads [dem], [dem.soil] and [dem.triaxial]; every key is checked where it
/// is read and any unknown key of the three is an error (CaseError).
TriaxialSettings read_triaxial_settings(const casefile::Section& dem);

/// Runs the scene of a case and writes summary.json and triaxial.h5 into
/// `out_dir`, with progress lines on stdout. Returns the process exit code.
int run_triaxial_case(const casefile::CaseFile& file, const std::filesystem::path& out_dir);

}  // namespace fdcosim::dem
