// The case file reader shared by every fdcosim process.
//
// A case is one TOML file (SI units) naming the participants it needs and
// holding one section per process ([case], [coupling], [output], [fe],
// [dem]). Each process reads only its own section through this reader, which
// checks every value when it is read: a wrong type, a value out of range or a
// missing required key throws CaseError naming the file, the dotted key, the
// value given and what was expected. `Section::finish()` then reports every key
// of the section that no one read, so a misspelt key never passes silently.
//
// Every parameter is declared once, where it is read, with its default, its
// range and a doc string (the deal.II ParameterHandler idea).
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace fdcosim::casefile {

/// Bad input in a case file. The message names the file, key, value and
/// what was expected.
class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An interval a number must lie in, with the words that explain it.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;

  bool contains(double value) const;
  std::string describe() const;  // e.g. "a number > 0", "a number in [0, 1]"
};

Range any();
Range positive();                  // > 0
Range non_negative();              // >= 0
Range greater_than(double lower);  // > lower
Range at_least(double lower);      // >= lower
Range at_most(double upper);       // <= upper
Range between(double lower, double upper);  // [lower, upper]

struct CaseFileData;

/// One TOML table of the case, e.g. "dem" or "fe.pipe".
class Section {
 public:
  /// The dotted path of this section ("" for the root).
  const std::string& path() const { return path_; }

  bool has(std::string_view key) const;

  /// A required sub-table; CaseError if it is missing or not a table.
  Section section(std::string_view key) const;
  /// An optional sub-table.
  std::optional<Section> optional_section(std::string_view key) const;

  double number(std::string_view key, double default_value, const Range& range,
                std::string_view doc) const;
  double required_number(std::string_view key, const Range& range, std::string_view doc) const;
  std::int64_t integer(std::string_view key, std::int64_t default_value, std::int64_t min,
                       std::int64_t max, std::string_view doc) const;
  std::int64_t required_integer(std::string_view key, std::int64_t min, std::int64_t max,
                                std::string_view doc) const;
  bool boolean(std::string_view key, bool default_value, std::string_view doc) const;
  /// A string; if `allowed` is not empty the value must be one of them.
  std::string text(std::string_view key, std::string_view default_value,
                   const std::vector<std::string>& allowed, std::string_view doc) const;
  std::string required_text(std::string_view key, const std::vector<std::string>& allowed,
                            std::string_view doc) const;
  /// An array of numbers; `size` 0 accepts any length (but not empty).
  std::vector<double> numbers(std::string_view key, const std::vector<double>& default_value,
                              std::size_t size, std::string_view doc,
                              const Range& range = any()) const;
  /// An array of strings; each must be one of `allowed` when it is not empty.
  std::vector<std::string> texts(std::string_view key, const std::vector<std::string>& default_value,
                                 const std::vector<std::string>& allowed, std::string_view doc) const;
  /// An array of rows of numbers, each row `columns` long (e.g. a PSD table).
  std::vector<std::vector<double>> table(std::string_view key,
                                         const std::vector<std::vector<double>>& default_value,
                                         std::size_t columns, std::string_view doc) const;

  /// Marks keys as handled by another reader (e.g. the launcher ignores [fe]).
  void skip(const std::vector<std::string>& keys) const;

  /// This section's content in a canonical TOML form (keys sorted): equal for
  /// two cases whose values are equal, whatever the formatting or comments.
  /// The stage cache keys on it, `leaving_out` the dotted keys (full paths,
  /// "dem.ranks") that do not change a stage's result.
  std::string canonical_text(const std::vector<std::string>& leaving_out = {}) const;

  /// Throws CaseError listing every key of this section that was not read.
  void finish() const;

  /// "file: key = value: expected ..." for errors raised by callers that check
  /// relations between several keys.
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;

  /// A key that another option makes meaningless is refused rather than
  /// silently ignored: if `key` is given while `meaningful` is false, fails
  /// with "meaningless with <overridden_by>" (e.g. `dem.interface.stiffness =
  /// "rigid"`, which takes the particles' own stiffness). Call before reading
  /// the key, or instead of it.
  void refuse_unless(std::string_view key, bool meaningful, std::string_view overridden_by) const;

 private:
  friend class CaseFile;
  Section(std::shared_ptr<const CaseFileData> file, const toml::table* table, std::string path);

  std::string dotted(std::string_view key) const;
  [[noreturn]] void bad_value(std::string_view key, std::string_view expected,
                              std::string_view doc) const;

  std::shared_ptr<const CaseFileData> file_;
  const toml::table* table_;
  std::string path_;
};

/// A parsed case file: a cheap handle; Sections keep the data alive.
class CaseFile {
 public:
  /// `path` is a .toml file or a folder holding case.toml.
  static CaseFile load(const std::filesystem::path& path);
  /// Parse text (tests); `name` is used in error messages.
  static CaseFile parse(std::string_view text, std::string name);

  Section root() const;
  /// The file that was read ("case.toml" of a folder, or the file itself).
  const std::filesystem::path& file() const;
  /// The folder relative paths in the case are relative to: the case file's
  /// folder, or `[case] base_dir` when given (itself relative to the file's
  /// folder; the launcher sets it in a case resolved from --set overrides).
  std::filesystem::path folder() const;
  /// A path from the case made absolute against the case folder.
  std::filesystem::path resolve(const std::string& relative) const;

 private:
  explicit CaseFile(std::shared_ptr<CaseFileData> data) : data_(std::move(data)) {}
  std::shared_ptr<CaseFileData> data_;
};

/// Resolves a CASE argument (folder or .toml) to the case file path, with a
/// clear error if neither exists.
std::filesystem::path case_file_path(const std::filesystem::path& argument);

}  // namespace fdcosim::casefile
