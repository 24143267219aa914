#include "fdcosim/launcher/resume.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "fdcosim/case/solver_launch.hpp"

namespace fdcosim::launcher {
namespace {

void flatten(const toml::table& table, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (const auto& [key, node] : table) {
    const std::string dotted = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* inner = node.as_table()) {
      flatten(*inner, dotted, out);
      continue;
    }
    if (const auto* number = node.as_floating_point()) {
      // The shortest text that reads back as the same double (0.1, not 0.10000000000000001).
      char text[32];
      const auto end = std::to_chars(text, text + sizeof text, number->get()).ptr;
      out[dotted] = std::string(text, end);
      continue;
    }
    std::ostringstream value;
    value << toml::toml_formatter(node);  // arrays and other scalars as TOML writes them
    out[dotted] = value.str();
  }
}

std::map<std::string, std::string> flattened(const std::filesystem::path& path) {
  try {
    const toml::table table = toml::parse_file(path.string());
    std::map<std::string, std::string> keys;
    flatten(table, "", keys);
    return keys;
  } catch (const toml::parse_error& error) {
    throw std::runtime_error(path.string() + ": cannot be read as TOML: " + std::string(error.description()));
  }
}

bool starts_with(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

}  // namespace

bool key_may_change_on_resume(const std::string& key) {
  return starts_with(key, "checkpoint.") || starts_with(key, "report.") || starts_with(key, "output.") ||
         key == "case.description" || key == "case.base_dir" || key == "coupling.timeout" ||
         key == "coupling.startup_timeout" || key == "coupling.endpoint" ||
         starts_with(key, "coupling.security.") ||  // how the link is secured, not what it computes
         std::find(casefile::launch_only_keys().begin(), casefile::launch_only_keys().end(), key) !=
             casefile::launch_only_keys().end();  // how a solver is started (dem.ranks, dem.mpiexec)
}

std::vector<std::string> differing_case_keys(const std::filesystem::path& checkpoint_case,
                                             const std::filesystem::path& current_case) {
  const auto before = flattened(checkpoint_case);
  const auto now = flattened(current_case);
  std::map<std::string, std::pair<std::string, std::string>> all;
  for (const auto& [key, value] : before) all[key] = {value, "(absent)"};
  for (const auto& [key, value] : now) {
    auto [it, inserted] = all.try_emplace(key, "(absent)", value);
    if (!inserted) it->second.second = value;
  }
  std::vector<std::string> differing;
  for (const auto& [key, values] : all)
    if (values.first != values.second && !key_may_change_on_resume(key))
      differing.push_back(key + ": was " + values.first + ", now " + values.second);
  return differing;
}

coupler::ResumePoint choose_resume_point(const std::filesystem::path& results, const std::filesystem::path& current_case,
                                         std::ostream& log) {
  const std::filesystem::path root = results / "checkpoints";
  coupler::ResumePoint point = coupler::find_resume_point(root);
  for (const std::string& skipped : point.skipped)
    log << "fdcosim: skipped the checkpoint " << skipped << std::endl;
  const std::vector<std::string> differing = differing_case_keys(point.folder / "case.toml", current_case);
  if (!differing.empty()) {
    std::string message = "cannot resume from " + point.folder.string() + ": the case differs from the one it was made with in " +
                          std::to_string(differing.size()) + " key(s) that change the run: " + differing.front();
    for (std::size_t k = 1; k < std::min<std::size_t>(differing.size(), 4); ++k) message += "; " + differing[k];
    message += " (run without --resume to start afresh, or set the key back)";
    throw std::runtime_error(message);
  }
  return point;
}

}  // namespace fdcosim::launcher
