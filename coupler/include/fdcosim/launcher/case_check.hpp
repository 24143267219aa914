// `fdcosim check` on a case read with its overrides: what the launcher reads
// itself, then each participant's `--check`.
#pragma once

#include <filesystem>
#include <ostream>

#include "fdcosim/launcher/case_overrides.hpp"

namespace fdcosim::launcher {

/// Validates [case], [coupling], [output], [stages] and [report], then runs
/// `fdcosim-SOLVER --check` for each participant on the case as resolved
/// (with overrides: written into a scratch folder). An error naming a key an
/// override set is repeated naming the override. Writes what it finds to
/// `out`; returns 0 when every section is valid. CaseError for the
/// launcher's own sections.
int check_resolved_case(const ResolvedCase& resolved, const std::filesystem::path& bin_dir, std::ostream& out);

}  // namespace fdcosim::launcher
