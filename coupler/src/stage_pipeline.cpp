#include "fdcosim/launcher/stage_pipeline.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

#include "fdcosim/case/solver_launch.hpp"
#include "fdcosim/launcher/child_process.hpp"

namespace fdcosim::launcher {

std::vector<StagePlan> read_stage_plans(const casefile::Section& root) {
  std::vector<StagePlan> plans;
  const auto case_section = root.optional_section("case");
  if (!case_section) return plans;
  const std::vector<std::string> names =
      case_section->texts("stages", {}, {}, "stages run (and cached) before the main run, in order");
  const auto stages = root.optional_section("stages");
  if (names.empty()) {
    if (stages) stages->fail("", "[stages] is given but case.stages lists no stage");
    return plans;
  }
  if (!stages) case_section->fail("stages", "each stage needs a table [stages.NAME]; there is no [stages]");
  std::set<std::string> seen;
  for (const auto& name : names) {
    if (!seen.insert(name).second) case_section->fail("stages", "stage \"" + name + "\" is listed twice");
    const casefile::Section table = stages->section(name);
    StagePlan plan;
    plan.name = name;
    plan.solver = table.required_text("solver", {"fe", "dem"}, "the solver that makes this stage");
    plan.keyed_on = table.texts("keyed_on", {plan.solver}, {},
                                "case sections that decide the stage's result (its cache key)");
    for (const auto& dotted : plan.keyed_on) {
      if (dotted.empty() || dotted.front() == '.' || dotted.back() == '.')
        table.fail("keyed_on", "\"" + dotted + "\" is not a dotted section name such as \"dem.soil\"");
    }
    table.finish();
    plans.push_back(std::move(plan));
  }
  stages->finish();
  return plans;
}

namespace {

// The canonical text of a dotted section ("dem.soil"), or a marker that it is
// absent (so adding the section later changes the key).
std::string section_text(const casefile::Section& root, const std::string& dotted) {
  std::optional<casefile::Section> section = root;
  std::size_t begin = 0;
  while (section && begin <= dotted.size()) {
    const std::size_t end = dotted.find('.', begin);
    const std::string part = dotted.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    // Reading for the key must not count as validating: the solver does that.
    section = section->has(part) ? section->optional_section(part) : std::nullopt;
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  // How a solver is started (its MPI ranks) is not what it computes.
  return "[" + dotted + "]\n" +
         (section ? section->canonical_text(casefile::launch_only_keys()) : std::string("<absent>"));
}

}  // namespace

std::string declared_stage_version(const std::filesystem::path& solver, const std::string& stage) {
  const std::string command = solver.filename().string() + " --stage-version " + stage;
  if (!std::filesystem::exists(solver))
    throw std::runtime_error(command + ": " + solver.string() + " is not built");
  std::string output;
  const int status = run_to_end({solver.string(), "--stage-version", stage}, output);
  std::size_t begin = 0, end = output.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(output[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(output[end - 1]))) --end;
  const std::string version = output.substr(begin, end - begin);
  const bool one_word = !version.empty() && std::none_of(version.begin(), version.end(), [](char c) {
    return std::isspace(static_cast<unsigned char>(c));
  });
  if (status != 0 || !one_word) {
    const std::string what = status != 0 ? "failed (exit " + std::to_string(status) + ")" : "printed no version";
    throw std::runtime_error(command + " " + what + (version.empty() ? std::string() : ": " + version) +
                             "; the stage cache keys stage " + stage + " on the version its solver declares" +
                             " (a solver built before --stage-version must be rebuilt)");
  }
  return version;
}

PreparedStages prepare_stages(const casefile::CaseFile& file, const std::vector<StagePlan>& plans,
                              const StageCache& cache, const StageVersion& version_of, const StageRun& run,
                              bool fresh, std::ostream& log) {
  PreparedStages prepared;
  std::string previous_key;
  const casefile::Section root = file.root();
  for (const auto& plan : plans) {
    StageInputs inputs;
    inputs.stage = plan.name;
    inputs.producer = "fdcosim-" + plan.solver;
    // Its declared format version, not the program's bytes: a rebuild that
    // leaves the stage's algorithm and file alone reuses what it made.
    inputs.stage_version = version_of(plan);
    for (const auto& dotted : plan.keyed_on) inputs.texts.push_back(section_text(root, dotted));
    inputs.texts.push_back("previous " + previous_key);
    const std::string key = stage_key(inputs);

    std::filesystem::path folder;
    if (auto found = cache.find(plan.name, key); found && !fresh) {
      folder = *found;
      log << "fdcosim: stage " << plan.name << ": reusing " << folder.string() << " (inputs unchanged, key " << key
          << ", " << inputs.producer << " stage version " << inputs.stage_version << ")" << std::endl;
    } else {
      log << "fdcosim: stage " << plan.name << ": running " << inputs.producer << " (key " << key
          << ", stage version " << inputs.stage_version << ")" << std::endl;
      const std::filesystem::path work = cache.begin(plan.name, key);
      const int status = run(plan, prepared.solver_args, work);
      if (status != 0) {
        log << "fdcosim: stage " << plan.name << " failed (exit " << status << "); its partial output stays in "
            << work.string() << std::endl;
        prepared.status = status;
        return prepared;
      }
      folder = cache.commit(plan.name, key, inputs);
      log << "fdcosim: stage " << plan.name << ": saved in " << folder.string() << std::endl;
    }
    prepared.solver_args.push_back("--stage-dir");
    prepared.solver_args.push_back(plan.name + "=" + folder.string());
    previous_key = key;
  }
  return prepared;
}

}  // namespace fdcosim::launcher
