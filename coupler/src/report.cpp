#include "fdcosim/launcher/report.hpp"

#include <iostream>
#include <sstream>

#include "fdcosim/launcher/child_process.hpp"

namespace fdcosim::launcher {
namespace {

constexpr const char* placeholder_names[] = {"results", "case", "wall_time"};

std::vector<std::string> words_of(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string word; in >> word;) words.push_back(word);
  return words;
}

bool is_placeholder(const std::string& name) {
  for (const char* known : placeholder_names)
    if (name == known) return true;
  return false;
}

/// What is wrong with the placeholders of `word`, "" when nothing is.
std::string placeholder_problem(const std::string& word) {
  for (std::size_t at = 0; at < word.size(); ++at) {
    if (word[at] == '}') return "\"}\" without its \"{\" in \"" + word + "\"";
    if (word[at] != '{') continue;
    const auto end = word.find('}', at);
    if (end == std::string::npos) return "\"{\" without its \"}\" in \"" + word + "\"";
    const std::string name = word.substr(at + 1, end - at - 1);
    if (!is_placeholder(name))
      return "unknown placeholder {" + name + "}: expected {results}, {case} or {wall_time}";
    at = end;
  }
  return "";
}

std::string value_of(const std::string& name, const ReportContext& context) {
  if (name == "results") return context.results.string();
  if (name == "case") return context.case_name;
  return std::to_string(context.wall_seconds);  // wall_time
}

/// `word` with each placeholder replaced (read_report_command checked them).
std::string substitute(const std::string& word, const ReportContext& context) {
  std::string result;
  for (std::size_t at = 0; at < word.size(); ++at) {
    if (word[at] != '{') {
      result += word[at];
      continue;
    }
    const auto end = word.find('}', at);
    result += value_of(word.substr(at + 1, end - at - 1), context);
    at = end;
  }
  return result;
}

/// [report.expected_error]: what the pull-out report tells its reader about
/// how far to trust the case, its error against a finer reference as the
/// last study measured it.
void read_expected_error(const casefile::Section& report) {
  const auto expected = report.optional_section("expected_error");
  if (!expected) return;
  expected->required_text("reference", {}, "the case the errors are measured against");
  expected->required_text("source", {}, "where they were measured: a study file, or the section of docs/ "
                                        "with the runs and their commands");
  expected->text("measured", "", {}, "the commit and date of the runs");
  for (const char* key : {"peak_pull_force", "leading_end_strain_at_peak"}) {
    expected->required_number(key, casefile::between(-1.0, 1.0),
                              "relative error of the study's mean against the reference's (0.05: 5 % above)");
  }
  expected->number("seed_spread", 0.0, casefile::between(0.0, 1.0),
                   "this case's own relative scatter between packings: how far one run strays from its mean");
  expected->finish();
}

}  // namespace

ReportCommand read_tool_command(const casefile::Section& section, std::string_view key,
                                const std::filesystem::path& tools, std::string_view what) {
  const std::string doc = std::string(what) + ": a tool of tools/ or an absolute path, then its arguments, "
                          "with {results}, {case}, {wall_time}";
  const std::vector<std::string> words = words_of(section.required_text(key, {}, doc));
  if (words.empty()) section.fail(key, "expected a program and its arguments (" + doc + ")");
  for (const auto& word : words)
    if (const std::string problem = placeholder_problem(word); !problem.empty()) section.fail(key, problem);
  if (words[0].find('{') != std::string::npos) section.fail(key, "expected a program first, not a placeholder");
  ReportCommand command;
  command.program = std::filesystem::path(words[0]).is_absolute() ? std::filesystem::path(words[0]) : tools / words[0];
  if (!std::filesystem::is_regular_file(command.program))
    section.fail(key, "no program " + command.program.string() +
                          " (a relative name is a tool of tools/, built into " + tools.string() +
                          ": build the project, or give an absolute path)");
  command.args.assign(words.begin() + 1, words.end());
  return command;
}

std::optional<ReportCommand> read_report_command(const casefile::Section& root, const std::filesystem::path& tools) {
  const auto report = root.optional_section("report");
  if (!report) return std::nullopt;
  if (report->has("script"))
    report->fail("script", "replaced by [report] command, e.g. command = \"pullout_report.py {results} --case-name "
                           "{case} --wall-time {wall_time}\"");
  ReportCommand command = read_tool_command(*report, "command", tools, "what to run after a successful run");
  read_expected_error(*report);
  report->finish();
  return command;
}

std::vector<std::string> report_command_line(const ReportCommand& command, const ReportContext& context) {
  std::vector<std::string> line;
  if (command.program.extension() == ".py") line.push_back(FDCOSIM_PYTHON);
  line.push_back(command.program.string());
  for (const auto& arg : command.args) line.push_back(substitute(arg, context));
  return line;
}

int write_report(const ReportCommand& command, const ReportContext& context) {
  const std::vector<std::string> line = report_command_line(command, context);
  std::string shown;
  for (const auto& word : line) shown += (shown.empty() ? "" : " ") + word;
  std::cout << "fdcosim: report: " << shown << std::endl;
  std::string output;
  const int status = run_to_end(line, output);
  std::cout << output << std::flush;
  if (status != 0) std::cerr << "fdcosim: error: the report failed (exit " << status << "): " << shown << std::endl;
  return status;
}

}  // namespace fdcosim::launcher
