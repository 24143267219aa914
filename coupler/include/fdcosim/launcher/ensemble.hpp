// A case run over several packings: `[ensemble]`. A granular answer
// scatters from one packing to the next (the quick pull-out's peak by about
// 10 %), so a small case is run over a few packing seeds and its answer is
// their mean, with the spread and the standard error beside it:
//
//   [ensemble]
//   seeds = [1, 2, 3, 4]   # each run with --set dem.packing.seed=S, into OUT/seed-S
//   report = "ensemble_report.py {results} --case-name {case} --wall-time {wall_time}"
//
// `fdcosim run` then runs the case once per seed (each with its stages and
// its own [report]) and, after the last, the ensemble's report in OUT (the
// same placeholders as [report] command). OUT/ensemble.json lists the runs.
// A run that sets dem.packing.seed itself (`--set dem.packing.seed=7`, as a
// study or a calibration of single packings does) is one run: the
// ensemble is not read.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/launcher/case_overrides.hpp"
#include "fdcosim/launcher/commands.hpp"
#include "fdcosim/launcher/report.hpp"

namespace fdcosim::launcher {

struct EnsemblePlan {
  std::vector<long long> seeds;  ///< the packing seeds, in the order they run
  ReportCommand report;          ///< the ensemble's report, run after the last seed
};

/// The key each run of an ensemble sets to its seed.
inline constexpr const char* ensemble_seed_key = "dem.packing.seed";

/// `[ensemble]` of the case, or std::nullopt when it has none or when an
/// override sets ensemble_seed_key (one run of one packing). CaseError
/// naming the key for seeds that are not a non-empty array of distinct
/// integers >= 0, or a bad report command (read_tool_command).
std::optional<EnsemblePlan> read_ensemble(const casefile::Section& root, const std::filesystem::path& tools,
                                          const std::vector<CaseOverride>& overrides);

/// The folder of one seed's run in the ensemble's folder `out`: out/seed-S.
std::filesystem::path ensemble_run_folder(const std::filesystem::path& out, long long seed);

/// Runs `options`' case (`file`: it read with the options' overrides) once
/// per seed of `plan` (run_case with the seed's override and folder),
/// stopping at the first that fails (the runs before it are kept), then
/// writes out/ensemble.json and runs the ensemble's report. Every seed's
/// case is checked before the first starts.
int run_ensemble(const RunOptions& options, const EnsemblePlan& plan, const casefile::CaseFile& file,
                 const std::filesystem::path& out, double seconds_before);

}  // namespace fdcosim::launcher
