// `fdcosim check` on a case read with its overrides: what the launcher reads
// itself, then each participant's `--check`.
#pragma once

#include <filesystem>
#include <ostream>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/coupler/settings.hpp"
#include "fdcosim/launcher/case_overrides.hpp"
#include "fdcosim/launcher/stage_pipeline.hpp"

namespace fdcosim::launcher {

/// Validates [case], [coupling], [output], [stages] and [report], then runs
/// `fdcosim-SOLVER --check` for each participant on the case as resolved
/// (with overrides: written into a scratch folder). An error naming a key an
/// override set is repeated naming the override. Writes what it finds to
/// `out`; returns 0 when every section is valid. CaseError for the
/// launcher's own sections.
int check_resolved_case(const ResolvedCase& resolved, const std::filesystem::path& bin_dir, std::ostream& out);

/// [dem] ranks and mpiexec as the launcher reads them: valid, and with
/// ranks > 1 the MPIEXEC found on PATH when this launcher starts a DEM
/// process here (its stages unless an agent makes them, the solver when it
/// is local); CaseError naming [dem] mpiexec otherwise. An agent's host
/// looks for its own when it starts the DEM.
void check_dem_launch(const casefile::Section& root, const coupler::CaseSettings& settings,
                      const std::vector<StagePlan>& stages);

}  // namespace fdcosim::launcher
