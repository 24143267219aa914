// `fdcosim run|check CASE --set KEY=VALUE ...`: a variant of a case without
// copying its file (another pipe material, half the pull speed, a new seed).
//
// KEY is a dotted path (`fe.material.law`); its tables are created when they
// are missing. VALUE is a TOML value (`0.01`, `"kondner"`, `true`,
// `[1.0, 2.0]`); a bare word that is no TOML value is a string, so
// `fe.material.law=kondner` works too. Only the form is checked here: whether
// the key is one the case's readers know, and its range, is decided by the
// readers themselves (each solver's --check), and `blame_override` turns
// their error into one naming the --set argument.
//
// The case with its overrides (a ResolvedCase) is written as `case.toml` into
// each output folder it runs in, a record of exactly what ran, and that file
// is what the coupler and the solvers read. It carries `[case] base_dir` =
// the original case's folder, so its relative paths (`[dem.packing] file`)
// still mean the original case's files.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"

namespace fdcosim::launcher {

struct CaseOverride {
  std::string argument;  ///< as given: "fe.pull.speed=0.01"
  std::string key;       ///< "fe.pull.speed"
  std::string value;     ///< the value in TOML form: "0.01", "\"kondner\""
};

/// Parses one `--set` argument. std::invalid_argument naming the argument and
/// the expected form for a missing `=`, an empty or malformed key, an empty
/// value or a value that starts as TOML (quote, [ or {) but is not valid.
CaseOverride parse_override(const std::string& argument);

/// "fe.material.law = "kondner", fe.pull.speed = 0.01": the line `run` prints.
std::string describe_overrides(const std::vector<CaseOverride>& overrides);

/// If `message` (an error of a reader of the resolved case) names a key that
/// an override set, or a table it created or lies in, the message with the
/// case file's name dropped and "--set ARGUMENT: " in front; else nullopt.
std::optional<std::string> blame_override(const std::string& message, const std::vector<CaseOverride>& overrides);

/// The case a launcher command runs: the user's case file, with the --set
/// overrides applied when there are any.
class ResolvedCase {
 public:
  /// Reads `case_path` (a folder with case.toml, or a .toml file) and applies
  /// the overrides in order (a later one wins). A key below a value that is
  /// not a table, or a value replacing a whole table, is an error naming the
  /// override.
  ResolvedCase(const std::filesystem::path& case_path, std::vector<CaseOverride> overrides);

  /// The case as the launcher reads it (its [case], [coupling], stages' keys).
  casefile::CaseFile read() const;

  /// The case file the processes of a run writing into `folder` are given:
  /// the original file when there is no override, else the resolved case
  /// written as folder/case.toml (refusing to overwrite the original).
  std::filesystem::path file_for(const std::filesystem::path& folder) const;

  const std::vector<CaseOverride>& overrides() const { return overrides_; }
  const std::filesystem::path& original_file() const { return original_file_; }

 private:
  std::filesystem::path original_argument_;
  std::filesystem::path original_file_;
  std::vector<CaseOverride> overrides_;
  std::string resolved_text_;  ///< the TOML written by file_for, "" without overrides
};

}  // namespace fdcosim::launcher
