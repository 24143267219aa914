#include "fdcosim/launcher/case_overrides.hpp"

#include <toml++/toml.h>

#include <cctype>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fdcosim::launcher {

namespace fs = std::filesystem;

namespace {

const char* const expected_form =
    "expected --set KEY=VALUE, KEY a dotted path such as fe.pull.speed, VALUE a TOML value such as 0.01, "
    "\"kondner\", true or [0.0, 1.0]";

[[noreturn]] void reject(const std::string& argument, const std::string& why) {
  throw std::invalid_argument("--set " + argument + ": " + why + "; " + expected_form);
}

bool is_bare_key(const std::string& part) {
  if (part.empty()) return false;
  for (char c : part)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = key.find('.', begin);
    parts.push_back(key.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}

std::string toml_text(const toml::table& table) {
  std::ostringstream out;
  out << toml::toml_formatter(table, toml::format_flags::none);
  return out.str();
}

/// `text` (TOML from toml_formatter) with each float written in its shortest
/// form that reads back to the same double: toml++ writes 17 significant
/// digits (0.8 as 0.80000000000000004), which would make the case as run
/// hard to compare with the case as written. Only numbers after `=`, `[` or
/// `,` outside strings are touched (not the parts of a date or time).
std::string with_shortest_floats(const std::string& text) {
  std::string out;
  char quote = 0;        // inside "..." or '...'
  char previous = '\n';  // the last character outside spaces
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (quote) {
      out += c;
      if (c == '\\' && quote == '"' && i + 1 < text.size()) out += text[++i];
      else if (c == quote) quote = 0;
      ++i;
      continue;
    }
    const bool starts_number = std::isdigit(static_cast<unsigned char>(c)) || ((c == '-' || c == '+') && i + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[i + 1])));
    if (starts_number && (previous == '=' || previous == '[' || previous == ',')) {
      std::size_t end = i + 1;
      while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || std::strchr(".eE+-_", text[end]))) ++end;
      const std::string number = text.substr(i, end - i);
      const bool is_float = number.find_first_of(".eE") != std::string::npos && number.find('_') == std::string::npos;
      const bool ends_value = end == text.size() || std::strchr(" ,]}\n", text[end]);
      if (is_float && ends_value) {
        char* parsed_end = nullptr;
        const double value = std::strtod(number.c_str(), &parsed_end);
        char shortest[64];
        const auto [written, error] = std::to_chars(shortest, shortest + sizeof shortest, value);
        if (parsed_end == number.c_str() + number.size() && error == std::errc()) {
          std::string replacement(shortest, written);
          if (replacement.find_first_of(".e") == std::string::npos) replacement += ".0";  // stays a TOML float
          out += replacement;
        } else {
          out += number;
        }
      } else {
        out += number;
      }
      previous = number.back();
      i = end;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '#') {  // a comment runs to the end of the line
      const std::size_t end = text.find('\n', i);
      out += text.substr(i, end == std::string::npos ? std::string::npos : end - i);
      i = end == std::string::npos ? text.size() : end;
      continue;
    }
    out += c;
    if (c != ' ' && c != '\t') previous = c;
    ++i;
  }
  return out;
}

/// The TOML text of `value` alone, as it would be written after `key = `.
std::string value_text(toml::table holder) {
  const std::string line = with_shortest_floats(toml_text(holder));  // "value = ...\n"
  const std::string prefix = "value = ";
  std::string text = line.rfind(prefix, 0) == 0 ? line.substr(prefix.size()) : line;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

/// `value = VALUE` parsed; nullopt if VALUE is not one TOML value.
std::optional<toml::table> parse_value(const std::string& value, std::string* error = nullptr) {
  try {
    const std::string document = "value = " + value;
    toml::table table = toml::parse(std::string_view(document), std::string_view("--set"));
    if (table.size() != 1) {
      if (error) *error = "more than one value";
      return std::nullopt;
    }
    return table;
  } catch (const toml::parse_error& parse_error) {
    if (error) *error = std::string(parse_error.description());
    return std::nullopt;
  }
}

std::string kind_of(const toml::node& node) {
  if (node.is_array_of_tables()) return "an array of tables";
  if (node.is_array()) return "an array";
  if (node.is_string()) return "a string";
  if (node.is_boolean()) return "a boolean";
  if (node.is_number()) return "a number";
  return "a value";
}

/// Sets override.key in `root`, creating the tables on the way.
void apply(toml::table& root, const CaseOverride& override_) {
  const std::vector<std::string> parts = split_key(override_.key);
  toml::table* table = &root;
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    walked += (i ? "." : "") + parts[i];
    toml::node* node = table->get(parts[i]);
    if (!node) node = &table->insert(parts[i], toml::table{}).first->second;
    if (!node->is_table())
      throw std::invalid_argument("--set " + override_.argument + ": " + walked + " is " + kind_of(*node) +
                                  " in the case, not a table, so it has no key " + parts[i + 1]);
    table = node->as_table();
  }
  toml::table parsed = *parse_value(override_.value);  // parse_override made sure it parses
  toml::node& value = *parsed.get("value");
  const toml::node* existing = table->get(parts.back());
  if (existing && existing->is_table() && !value.is_table())
    throw std::invalid_argument("--set " + override_.argument + ": " + override_.key + " is the table [" +
                                override_.key + "] in the case; set its keys one by one (--set " + override_.key +
                                ".KEY=VALUE)");
  table->insert_or_assign(parts.back(), std::move(value));
}

/// The dotted keys a message names: words with a dot in them, or followed by
/// " = " (the reader writes "key = value"), but not "[section]" titles.
std::vector<std::string> keys_named_in(const std::string& message) {
  std::vector<std::string> keys;
  const auto is_key_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  };
  for (std::size_t begin = 0; begin < message.size();) {
    if (!is_key_char(message[begin])) {
      ++begin;
      continue;
    }
    std::size_t end = begin;
    while (end < message.size() && is_key_char(message[end])) ++end;
    std::string word = message.substr(begin, end - begin);
    const bool titled = begin > 0 && message[begin - 1] == '[';
    while (!word.empty() && word.back() == '.') word.pop_back();
    const bool assigned = message.compare(end, 3, " = ") == 0;
    if (!titled && !word.empty() && (word.find('.') != std::string::npos || assigned)) keys.push_back(word);
    begin = end;
  }
  return keys;
}

bool is_dotted_prefix(const std::string& prefix, const std::string& key) {
  return key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0 && key[prefix.size()] == '.';
}

std::string display_of(const fs::path& case_path) {
  return fs::is_directory(case_path) ? (case_path / "case.toml").string() : case_path.string();
}

}  // namespace

CaseOverride parse_override(const std::string& argument) {
  const std::size_t equals = argument.find('=');
  if (equals == std::string::npos) reject(argument, "no '=' in it");
  CaseOverride result;
  result.argument = argument;
  result.key = argument.substr(0, equals);
  if (result.key.empty()) reject(argument, "the key is empty");
  for (const auto& part : split_key(result.key))
    if (!is_bare_key(part))
      reject(argument, "the key " + result.key + " is not a dotted path of names made of letters, digits, _ and -");
  const std::string value = argument.substr(equals + 1);
  if (value.empty()) reject(argument, "the value is empty (an empty string is written \"\")");
  std::string error;
  if (auto parsed = parse_value(value, &error)) {
    result.value = value_text(std::move(*parsed));
    return result;
  }
  // A bare word is a string: `--set fe.material.law=kondner`. Something that
  // starts as a TOML string, array or inline table but does not parse is a
  // typo, not a word.
  if (value.find_first_of("\"'[{") == 0) reject(argument, value + " is not a TOML value (" + error + ")");
  toml::table holder;
  holder.insert("value", value);
  result.value = value_text(std::move(holder));
  return result;
}

std::string describe_overrides(const std::vector<CaseOverride>& overrides) {
  std::string text;
  for (const auto& override_ : overrides) text += (text.empty() ? "" : ", ") + override_.key + " = " + override_.value;
  return text;
}

std::optional<std::string> blame_override(const std::string& message, const std::vector<CaseOverride>& overrides) {
  // "fdcosim-fe: error: out/case.toml: unknown key ..." -> "unknown key ..."
  const std::string file_marker = ".toml: ";
  const std::size_t file_end = message.find(file_marker);
  const std::string reason = file_end == std::string::npos ? message : message.substr(file_end + file_marker.size());
  const std::vector<std::string> named = keys_named_in(reason);
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {  // the last override of a key is the one used
    for (const auto& key : named)
      if (key == it->key || is_dotted_prefix(key, it->key) || is_dotted_prefix(it->key, key))
        return "--set " + it->argument + ": " + reason;
  }
  return std::nullopt;
}

ResolvedCase::ResolvedCase(const fs::path& case_path, std::vector<CaseOverride> overrides)
    : original_argument_(case_path), overrides_(std::move(overrides)) {
  const casefile::CaseFile original = casefile::CaseFile::load(case_path);  // a clear error if it is no valid case
  original_file_ = original.file();
  if (overrides_.empty()) return;
  toml::table table = toml::parse_file(original_file_.string());
  // Relative paths in the case keep meaning the original case's files.
  toml::node* case_node = table.get("case");
  if (!case_node) case_node = &table.insert("case", toml::table{}).first->second;
  if (!case_node->is_table()) original.root().section("case");  // throws: case is not a table
  case_node->as_table()->insert_or_assign("base_dir", original.folder().string());
  std::string arguments;
  for (const auto& override_ : overrides_) {
    apply(table, override_);
    arguments += " --set " + override_.argument;
  }
  for (char& c : arguments)
    if (c == '\n' || c == '\r') c = ' ';
  resolved_text_ = "# The case as fdcosim ran it: " + original_file_.string() + "\n# with" + arguments +
                   "\n# [case] base_dir keeps its relative paths pointing at the original case's folder.\n\n" +
                   with_shortest_floats(toml_text(table)) + "\n";
}

casefile::CaseFile ResolvedCase::read() const {
  if (overrides_.empty()) return casefile::CaseFile::load(original_argument_);
  return casefile::CaseFile::parse(resolved_text_, display_of(original_argument_));
}

fs::path ResolvedCase::file_for(const fs::path& folder) const {
  if (overrides_.empty()) return original_file_;
  fs::create_directories(folder);
  const fs::path target = fs::absolute(folder / "case.toml");
  if (fs::exists(target) && fs::equivalent(target, original_file_))
    throw std::runtime_error("the output folder " + folder.string() + " is the case's own folder: the case run with "
                             "--set would overwrite " + original_file_.string() + "; choose another --out");
  std::ofstream out(target);
  out << resolved_text_;
  out.close();
  if (!out) throw std::runtime_error("cannot write the resolved case " + target.string());
  return target;
}

}  // namespace fdcosim::launcher
