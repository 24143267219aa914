// The triaxial scene as a case: `[dem] scene = "triaxial"` runs it through
// `fdcosim-dem --case CASE --out DIR` (and so `fdcosim run CASE`), DEM alone.
//
//   [dem]            scene, threads, local_damping, timestep_safety
//   [dem.soil]       the micro-parameters (paper Table 2) and the sieve curve
//   [dem.packing]    porosity, porosity_tolerance, seed; or file: a sample
//                    to start from (CSV x,y,z,r or HDF5), consolidated and
//                    sheared as it is
//   [dem.triaxial]   the sample's size, the loading and the numerics of the test
//
// Every key has a default, a range and a doc string (see read_triaxial_settings);
// cases/triaxial_frs/README.md lists them.
#pragma once

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/dem/scenes/scene_keys.hpp"
#include "fdcosim/dem/scenes/triaxial_scene.hpp"

#include <filesystem>

namespace fdcosim::dem {

/// Reads [dem], [dem.soil], [dem.packing] and [dem.triaxial]; every key is
/// checked where it is read and any unknown key of the four is an error
/// (CaseError).
TriaxialSettings read_triaxial_settings(const casefile::CaseFile& file);

/// Runs the scene of a case and writes summary.json and triaxial.h5 into
/// `out_dir`, with progress lines on stdout. Returns the process exit code.
int run_triaxial_case(const casefile::CaseFile& file, const std::filesystem::path& out_dir);

}  // namespace fdcosim::dem
