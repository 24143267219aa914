// The case's report: `[report] command`, what the launcher runs after a
// successful run (the pull-out's summary.json, report.md and plots/; the
// triaxial test's triaxial.png):
//
//   [report]
//   command = "pullout_report.py {results} --case-name {case} --wall-time {wall_time}"
//
// The command is words separated by spaces (no shell: a word cannot hold a
// space, and nothing is quoted or expanded but the placeholders). The first
// word is the program: a relative name is one of the project's tools
// (tools/, built into share/fdcosim/ beside the bin folder), an absolute path
// is used as it is; a program ending in .py runs under the project's
// python3. The other words may hold the placeholders {results} (the run's
// output folder), {case} (its [case] name) and {wall_time} (the seconds from
// the launcher's start to the end of the run, stages included).
// A case without [report] gets no report.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdcosim/case/case_reader.hpp"

namespace fdcosim::launcher {

struct ReportCommand {
  std::filesystem::path program;   ///< resolved: a tool of share/fdcosim/ or an absolute path
  std::vector<std::string> args;   ///< with their placeholders, resolved when the report is written
};

/// What a finished run gives the placeholders.
struct ReportContext {
  std::filesystem::path results;  ///< {results}
  std::string case_name;          ///< {case}
  double wall_seconds = 0.0;      ///< {wall_time}
};

/// The command of `key` in `section`, read as [report] command is (the
/// words, the placeholders, the program found); `what` says what it is for
/// in the error. CaseError naming the key otherwise.
ReportCommand read_tool_command(const casefile::Section& section, std::string_view key,
                                const std::filesystem::path& tools, std::string_view what);

/// Reads and validates `[report]` (its command, and the optional
/// [report.expected_error] the pull-out report states); std::nullopt when the
/// case has none. CaseError naming the key for an unknown key, an empty
/// command, an unknown or unclosed placeholder, or a program that does not
/// exist in `tools` (share/fdcosim/) or at its absolute path.
std::optional<ReportCommand> read_report_command(const casefile::Section& root, const std::filesystem::path& tools);

/// The command line to run: the program (under python3 if it is a .py),
/// then the arguments with the placeholders replaced.
std::vector<std::string> report_command_line(const ReportCommand& command, const ReportContext& context);

/// Runs the report, relays its output; returns its exit status (an error
/// line when it is not 0).
int write_report(const ReportCommand& command, const ReportContext& context);

}  // namespace fdcosim::launcher
