#include "fdcosim/case/case_reader.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <mutex>
#include <set>
#include <iomanip>
#include <sstream>

namespace fdcosim::casefile {

struct CaseFileData {
  std::filesystem::path file;
  std::string display;  // name used in messages
  toml::table table;
  std::filesystem::path base_dir;  // relative paths of the case resolve against it
  // Dotted keys read so far, by every Section of this file (finish() needs
  // them whichever Section object read them).
  mutable std::mutex mutex;
  mutable std::set<std::string> read_keys;

  void mark(const std::string& dotted) const {
    std::lock_guard<std::mutex> lock(mutex);
    read_keys.insert(dotted);
  }
  bool was_read(const std::string& dotted) const {
    std::lock_guard<std::mutex> lock(mutex);
    return read_keys.count(dotted) != 0;
  }
};

namespace {

std::string format_number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

// The value as the user wrote it, for error messages.
std::string show(const toml::node& node) {
  std::ostringstream out;
  if (node.is_string()) {
    out << '"' << node.as_string()->get() << '"';
  } else if (node.is_table()) {
    out << "a table";
  } else if (node.is_array()) {
    out << *node.as_array();
  } else if (const auto* f = node.as_floating_point()) {
    // The shortest form that reads back to the same double: 0.1, not
    // 0.10000000000000001; 1.5e+09, not 1500000000.0; 15.0 as 15.0.
    const double value = f->get();
    for (int digits = 6; digits <= 17; ++digits) {
      std::ostringstream attempt;
      attempt << std::setprecision(digits) << value;
      std::string text = attempt.str();
      if (digits == 17 || std::stod(text) == value) {
        // A float stays a float: 15.0, not 15.
        if (text.find_first_of(".eni") == std::string::npos) text += ".0";
        out << text;
        break;
      }
    }
  } else {
    node.visit([&out](const auto& value) { out << value; });
  }
  return out.str();
}

std::optional<double> as_number(const toml::node& node) {
  if (auto f = node.as_floating_point()) return f->get();
  if (auto i = node.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

}  // namespace

// ----------------------------------------------------------------- Range

bool Range::contains(double value) const {
  if (!std::isfinite(value)) return false;
  const bool above = min_inclusive ? value >= min : value > min;
  const bool below = max_inclusive ? value <= max : value < max;
  return above && below;
}

std::string Range::describe() const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (!has_min && !has_max) return "a finite number";
  if (has_min && !has_max) return std::string("a number ") + (min_inclusive ? ">= " : "> ") + format_number(min);
  if (!has_min) return std::string("a number ") + (max_inclusive ? "<= " : "< ") + format_number(max);
  return std::string("a number in ") + (min_inclusive ? "[" : "(") + format_number(min) + ", " +
         format_number(max) + (max_inclusive ? "]" : ")");
}

Range any() { return Range{}; }
Range positive() { return Range{0.0, std::numeric_limits<double>::infinity(), false, true}; }
Range non_negative() { return Range{0.0, std::numeric_limits<double>::infinity(), true, true}; }
Range greater_than(double lower) { return Range{lower, std::numeric_limits<double>::infinity(), false, true}; }
Range at_least(double lower) { return Range{lower, std::numeric_limits<double>::infinity(), true, true}; }
Range at_most(double upper) { return Range{-std::numeric_limits<double>::infinity(), upper, true, true}; }
Range between(double lower, double upper) { return Range{lower, upper, true, true}; }

// --------------------------------------------------------------- Section

Section::Section(std::shared_ptr<const CaseFileData> file, const toml::table* table, std::string path)
    : file_(std::move(file)), table_(table), path_(std::move(path)) {}

std::string Section::dotted(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool Section::has(std::string_view key) const { return table_->contains(key); }

void Section::fail(std::string_view key, std::string_view message) const {
  std::string text = file_->display + ": " + dotted(key);
  if (auto n = table_->get(key)) text += " = " + show(*n);
  throw CaseError(text + ": " + std::string(message));
}

void Section::refuse_unless(std::string_view key, bool meaningful, std::string_view overridden_by) const {
  if (meaningful || !has(key)) return;
  fail(key, "meaningless with " + std::string(overridden_by) + ", which overrides it: leave it out, or change that");
}

void Section::bad_value(std::string_view key, std::string_view expected, std::string_view doc) const {
  std::string message = "expected " + std::string(expected);
  if (!doc.empty()) message += " (" + std::string(doc) + ")";
  fail(key, message);
}

Section Section::section(std::string_view key) const {
  auto sub = optional_section(key);
  if (!sub) {
    throw CaseError(file_->display + ": missing required section [" + dotted(key) + "]");
  }
  return *sub;
}

std::optional<Section> Section::optional_section(std::string_view key) const {
  const toml::node* n = table_->get(key);
  if (!n) return std::nullopt;
  if (!n->is_table()) bad_value(key, "a table [" + dotted(key) + "]", "");
  file_->mark(dotted(key));
  return Section(file_, n->as_table(), dotted(key));
}

double Section::number(std::string_view key, double default_value, const Range& range,
                       std::string_view doc) const {
  if (!has(key)) return default_value;
  return required_number(key, range, doc);
}

double Section::required_number(std::string_view key, const Range& range, std::string_view doc) const {
  const toml::node* n = table_->get(key);
  if (!n) throw CaseError(file_->display + ": missing required key " + dotted(key) + ": expected " +
                          range.describe() + (doc.empty() ? "" : " (" + std::string(doc) + ")"));
  file_->mark(dotted(key));
  auto value = as_number(*n);
  if (!value || !range.contains(*value)) bad_value(key, range.describe(), doc);
  return *value;
}

std::int64_t Section::integer(std::string_view key, std::int64_t default_value, std::int64_t min,
                              std::int64_t max, std::string_view doc) const {
  if (!has(key)) return default_value;
  return required_integer(key, min, max, doc);
}

std::int64_t Section::required_integer(std::string_view key, std::int64_t min, std::int64_t max,
                                       std::string_view doc) const {
  const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  const toml::node* n = table_->get(key);
  if (!n) throw CaseError(file_->display + ": missing required key " + dotted(key) + ": expected " +
                          expected + (doc.empty() ? "" : " (" + std::string(doc) + ")"));
  file_->mark(dotted(key));
  auto i = n->as_integer();
  if (!i || i->get() < min || i->get() > max) bad_value(key, expected, doc);
  return i->get();
}

bool Section::boolean(std::string_view key, bool default_value, std::string_view doc) const {
  const toml::node* n = table_->get(key);
  if (!n) return default_value;
  file_->mark(dotted(key));
  auto b = n->as_boolean();
  if (!b) bad_value(key, "true or false", doc);
  return b->get();
}

namespace {
std::string one_of(const std::vector<std::string>& allowed) {
  std::string text = "one of";
  for (std::size_t i = 0; i < allowed.size(); ++i) text += (i ? ", \"" : " \"") + allowed[i] + "\"";
  return text;
}
bool is_allowed(const std::vector<std::string>& allowed, const std::string& value) {
  if (allowed.empty()) return true;
  for (const auto& a : allowed)
    if (a == value) return true;
  return false;
}
}  // namespace

std::string Section::text(std::string_view key, std::string_view default_value,
                          const std::vector<std::string>& allowed, std::string_view doc) const {
  if (!has(key)) return std::string(default_value);
  return required_text(key, allowed, doc);
}

std::string Section::required_text(std::string_view key, const std::vector<std::string>& allowed,
                                   std::string_view doc) const {
  const std::string expected = allowed.empty() ? std::string("a string") : one_of(allowed);
  const toml::node* n = table_->get(key);
  if (!n) throw CaseError(file_->display + ": missing required key " + dotted(key) + ": expected " +
                          expected + (doc.empty() ? "" : " (" + std::string(doc) + ")"));
  file_->mark(dotted(key));
  auto s = n->as_string();
  if (!s || !is_allowed(allowed, s->get())) bad_value(key, expected, doc);
  return s->get();
}

std::vector<double> Section::numbers(std::string_view key, const std::vector<double>& default_value,
                                     std::size_t size, std::string_view doc, const Range& range) const {
  const toml::node* n = table_->get(key);
  if (!n) return default_value;
  file_->mark(dotted(key));
  const std::string expected = "an array of " + (size ? std::to_string(size) : std::string("one or more")) +
                               " numbers, each " + range.describe();
  auto array = n->as_array();
  if (!array || array->empty() || (size && array->size() != size)) bad_value(key, expected, doc);
  std::vector<double> values;
  for (const auto& element : *array) {
    auto v = as_number(element);
    if (!v || !range.contains(*v)) bad_value(key, expected, doc);
    values.push_back(*v);
  }
  return values;
}

std::vector<std::string> Section::texts(std::string_view key, const std::vector<std::string>& default_value,
                                        const std::vector<std::string>& allowed, std::string_view doc) const {
  const toml::node* n = table_->get(key);
  if (!n) return default_value;
  file_->mark(dotted(key));
  const std::string expected =
      "an array of strings" + (allowed.empty() ? std::string() : ", each " + one_of(allowed));
  auto array = n->as_array();
  if (!array) bad_value(key, expected, doc);
  std::vector<std::string> values;
  for (const auto& element : *array) {
    auto s = element.as_string();
    if (!s || !is_allowed(allowed, s->get())) bad_value(key, expected, doc);
    values.push_back(s->get());
  }
  return values;
}

std::vector<std::vector<double>> Section::table(std::string_view key,
                                                const std::vector<std::vector<double>>& default_value,
                                                std::size_t columns, std::string_view doc) const {
  const toml::node* n = table_->get(key);
  if (!n) return default_value;
  file_->mark(dotted(key));
  const std::string expected =
      "an array of rows, each an array of " + std::to_string(columns) + " finite numbers";
  auto array = n->as_array();
  if (!array || array->empty()) bad_value(key, expected, doc);
  std::vector<std::vector<double>> rows;
  for (const auto& row_node : *array) {
    auto row = row_node.as_array();
    if (!row || row->size() != columns) bad_value(key, expected, doc);
    std::vector<double> values;
    for (const auto& element : *row) {
      auto v = as_number(element);
      if (!v || !std::isfinite(*v)) bad_value(key, expected, doc);
      values.push_back(*v);
    }
    rows.push_back(std::move(values));
  }
  return rows;
}

void Section::skip(const std::vector<std::string>& keys) const {
  for (const auto& key : keys) file_->mark(dotted(key));
}

std::string Section::canonical_text(const std::vector<std::string>& leaving_out) const {
  toml::table copy = *table_;
  const std::string prefix = path_.empty() ? std::string() : path_ + ".";
  for (const std::string& dotted : leaving_out) {
    if (dotted.rfind(prefix, 0) != 0) continue;
    toml::table* holder = &copy;
    std::string rest = dotted.substr(prefix.size());
    for (std::size_t dot; holder && (dot = rest.find('.')) != std::string::npos; rest.erase(0, dot + 1))
      holder = holder->get_as<toml::table>(rest.substr(0, dot));
    if (holder) holder->erase(rest);
  }
  // toml::table keeps its keys in a std::map, so the printed form is sorted;
  // numbers print at full precision, so equal values give equal text.
  std::ostringstream out;
  out << toml::toml_formatter(copy, toml::format_flags::none);
  return out.str();
}

void Section::finish() const {
  std::vector<std::string> unknown;
  for (const auto& [key, value] : *table_) {
    if (!file_->was_read(dotted(key.str()))) unknown.push_back(dotted(key.str()));
  }
  if (unknown.empty()) return;
  std::string message = file_->display + ": unknown key";
  message += unknown.size() > 1 ? "s " : " ";
  for (std::size_t i = 0; i < unknown.size(); ++i) {
    message += (i ? ", " : "") + unknown[i];
    if (auto n = table_->get(unknown[i].substr(path_.empty() ? 0 : path_.size() + 1)))
      message += " = " + show(*n);
  }
  message += path_.empty() ? std::string(": not a section of a case file")
                           : ": not a key of [" + path_ + "] (misspelt, or not used by this scene)";
  throw CaseError(message);
}

// -------------------------------------------------------------- CaseFile

namespace {

// `[case] base_dir`: the folder the case's relative paths resolve against,
// when it is not the case file's own folder. The launcher writes it into the
// case it resolves from --set overrides (written into the output folder), so
// that `[dem.packing] file = "x.csv"` still means the original case's x.csv.
// Read here, once, for every reader of the case.
void read_base_dir(CaseFileData& data) {
  data.base_dir = data.file.parent_path();
  const toml::table* case_table = data.table.get_as<toml::table>("case");
  const toml::node* node = case_table ? case_table->get("base_dir") : nullptr;
  if (!node) return;
  data.mark("case.base_dir");
  const auto* text = node->as_string();
  if (!text || text->get().empty())
    throw CaseError(data.display + ": case.base_dir = " + show(*node) +
                    ": expected a folder name (relative paths of the case resolve against it; relative to the "
                    "case file's folder)");
  data.base_dir = (data.file.parent_path() / text->get()).lexically_normal();
}

}  // namespace

std::filesystem::path case_file_path(const std::filesystem::path& argument) {
  namespace fs = std::filesystem;
  if (fs::is_directory(argument)) {
    const fs::path file = argument / "case.toml";
    if (!fs::is_regular_file(file))
      throw CaseError("case folder " + argument.string() + " holds no case.toml");
    return file;
  }
  if (!fs::is_regular_file(argument))
    throw CaseError("case " + argument.string() + ": no such file or folder (expected a folder holding "
                    "case.toml, or a .toml file)");
  return argument;
}

CaseFile CaseFile::load(const std::filesystem::path& path) {
  auto data = std::make_shared<CaseFileData>();
  data->file = std::filesystem::absolute(case_file_path(path));
  data->display = path.string();
  if (std::filesystem::is_directory(path)) data->display = (path / "case.toml").string();
  try {
    data->table = toml::parse_file(data->file.string());
  } catch (const toml::parse_error& error) {
    const auto& where = error.source().begin;
    throw CaseError(data->display + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) +
                    ": not valid TOML: " + std::string(error.description()));
  }
  read_base_dir(*data);
  return CaseFile(std::move(data));
}

CaseFile CaseFile::parse(std::string_view text, std::string name) {
  auto data = std::make_shared<CaseFileData>();
  data->file = std::filesystem::current_path() / name;
  data->display = name;
  try {
    data->table = toml::parse(text, name);
  } catch (const toml::parse_error& error) {
    const auto& where = error.source().begin;
    throw CaseError(name + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) +
                    ": not valid TOML: " + std::string(error.description()));
  }
  read_base_dir(*data);
  return CaseFile(std::move(data));
}

Section CaseFile::root() const { return Section(data_, &data_->table, ""); }

const std::filesystem::path& CaseFile::file() const { return data_->file; }

std::filesystem::path CaseFile::folder() const { return data_->base_dir; }

std::filesystem::path CaseFile::resolve(const std::string& relative) const {
  const std::filesystem::path p(relative);
  return p.is_absolute() ? p : folder() / p;
}

}  // namespace fdcosim::casefile
