#include "fdcosim/launcher/ensemble.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "fdcosim/coupler/settings.hpp"
#include "fdcosim/launcher/case_check.hpp"

namespace fdcosim::launcher {
namespace {

CaseOverride seed_override(long long seed) {
  return parse_override(std::string(ensemble_seed_key) + "=" + std::to_string(seed));
}

RunOptions options_for_seed(const RunOptions& options, const std::filesystem::path& out, long long seed) {
  RunOptions one = options;
  one.out = ensemble_run_folder(out, seed);
  one.overrides.push_back(seed_override(seed));
  return one;
}

void write_ensemble_record(const std::filesystem::path& out, const std::string& case_name,
                           const std::filesystem::path& case_file, const EnsemblePlan& plan, double wall_seconds) {
  nlohmann::json record;
  record["case"] = case_name;
  record["case_file"] = case_file.string();
  record["seed_key"] = ensemble_seed_key;
  record["seeds"] = plan.seeds;
  record["runs"] = nlohmann::json::array();
  for (long long seed : plan.seeds) record["runs"].push_back(ensemble_run_folder(".", seed).lexically_normal().string());
  record["wall_s"] = wall_seconds;
  std::filesystem::create_directories(out);
  std::ofstream file(out / "ensemble.json");
  file << record.dump(1) << "\n";
  if (!file) throw std::runtime_error("cannot write " + (out / "ensemble.json").string());
}

}  // namespace

std::optional<EnsemblePlan> read_ensemble(const casefile::Section& root, const std::filesystem::path& tools,
                                          const std::vector<CaseOverride>& overrides) {
  const auto section = root.optional_section("ensemble");
  if (!section) return std::nullopt;
  const bool one_seed = std::any_of(overrides.begin(), overrides.end(),
                                    [](const CaseOverride& o) { return o.key == ensemble_seed_key; });
  EnsemblePlan plan;
  if (!section->has("seeds"))
    section->fail("seeds", "expected the packing seeds the case runs over, e.g. seeds = [1, 2, 3, 4]");
  const std::vector<double> seeds =
      section->numbers("seeds", {}, 0, "the packing seeds the case runs over (dem.packing.seed of each run)",
                       casefile::non_negative());
  std::set<long long> seen;
  for (double seed : seeds) {
    if (seed != std::floor(seed) || seed > 9.0e15)
      section->fail("seeds", "expected whole numbers (packing seeds), got " + std::to_string(seed));
    if (!seen.insert(static_cast<long long>(seed)).second)
      section->fail("seeds", "expected distinct seeds, " + std::to_string(static_cast<long long>(seed)) +
                                 " is given twice");
    plan.seeds.push_back(static_cast<long long>(seed));
  }
  plan.report = read_tool_command(*section, "report", tools, "what to run after the last seed's run");
  section->finish();
  if (one_seed) return std::nullopt;
  return plan;
}

std::filesystem::path ensemble_run_folder(const std::filesystem::path& out, long long seed) {
  return out / ("seed-" + std::to_string(seed));
}

int run_ensemble(const RunOptions& options, const EnsemblePlan& plan, const casefile::CaseFile& file,
                 const std::filesystem::path& out, double seconds_before) {
  const auto begin = std::chrono::steady_clock::now();
  // Each seed's case is checked before the first run starts: a seed the
  // DEM refuses is named now, not after an hour of the others.
  for (long long seed : plan.seeds) {
    std::vector<CaseOverride> overrides = options.overrides;
    overrides.push_back(seed_override(seed));
    std::ostringstream check_output;
    if (check_resolved_case(ResolvedCase(options.case_path, overrides), options.bin_dir, check_output) != 0) {
      std::cerr << check_output.str() << "fdcosim: error: [ensemble] seeds: the case with " << ensemble_seed_key
                << " = " << seed << " is not valid; nothing was started" << std::endl;
      return 1;
    }
  }
  const std::string case_name = coupler::read_case_settings(file.root()).name;
  std::cout << "fdcosim: [ensemble] " << plan.seeds.size() << " packings of " << case_name << " into "
            << out.string() << std::endl;
  for (std::size_t k = 0; k < plan.seeds.size(); ++k) {
    const long long seed = plan.seeds[k];
    const RunOptions one = options_for_seed(options, out, seed);
    std::cout << "fdcosim: [ensemble] run " << k + 1 << " of " << plan.seeds.size() << ": " << ensemble_seed_key
              << " = " << seed << " -> " << one.out->string() << std::endl;
    const int status = run_case(one);
    if (options.signal_received && options.signal_received->load()) return 130;
    if (status != 0) {
      std::cerr << "fdcosim: error: [ensemble] stopped at seed " << seed << " (run " << k + 1 << " of "
                << plan.seeds.size() << "); the runs before it are kept in " << out.string() << std::endl;
      return status;
    }
  }
  const double wall_seconds =
      seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  write_ensemble_record(out, case_name, file.file(), plan, wall_seconds);
  return write_report(plan.report, {out, case_name, wall_seconds});
}

}  // namespace fdcosim::launcher
