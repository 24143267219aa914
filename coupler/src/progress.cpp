#include "fdcosim/launcher/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

namespace fdcosim::launcher {
namespace {

/// The units a monitor name may end in (its last word) and how they are
/// written: the unit convention of fdcosim/protocol/progress_line.hpp.
struct Unit {
  const char* suffix;
  const char* symbol;
};
constexpr Unit known_units[] = {{"m", "m"},     {"mm", "mm"},   {"s", "s"},   {"n", "N"},
                                {"kn", "kN"},   {"pa", "Pa"},   {"kpa", "kPa"}, {"mpa", "MPa"},
                                {"j", "J"},     {"percent", "%"}};

/// The number `text` spells, std::nullopt when any of it is not part of the number.
std::optional<double> parse_number(const std::string& text) {
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used != text.size()) return std::nullopt;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

}  // namespace

std::optional<Progress> parse_progress_line(const std::string& line) {
  const std::string tag = "@progress ";
  if (line.rfind(tag, 0) != 0) return std::nullopt;
  std::map<std::string, double> fixed;
  Progress p;
  std::istringstream in(line.substr(tag.size()));
  std::string field;
  while (in >> field) {
    const auto eq = field.find('=');
    if (eq == std::string::npos) return std::nullopt;
    const std::string name = field.substr(0, eq);
    const auto value = parse_number(field.substr(eq + 1));
    if (!value) return std::nullopt;
    if (protocol::is_monitor_name(name))
      p.monitors.push_back({name, *value});
    else if (std::find(std::begin(protocol::progress_fixed_fields), std::end(protocol::progress_fixed_fields), name) !=
             std::end(protocol::progress_fixed_fields))
      fixed[name] = *value;
    else
      return std::nullopt;
  }
  if (!fixed.count("step") || !fixed.count("n_steps")) return std::nullopt;
  p.step = static_cast<std::uint64_t>(fixed["step"]);
  p.n_steps = static_cast<std::uint64_t>(fixed["n_steps"]);
  p.time = fixed["time"];
  p.end_time = fixed["end_time"];
  return p;
}

std::string describe_monitor(const protocol::MonitorValue& monitor) {
  const auto last = monitor.name.rfind('_');
  if (last != std::string::npos && last > 0) {
    const std::string suffix = monitor.name.substr(last + 1);
    for (const Unit& unit : known_units) {
      if (suffix != unit.suffix) continue;
      std::string label = monitor.name.substr(0, last);
      for (char& c : label)
        if (c == '_') c = ' ';
      return label + " " + format_number(monitor.value) + " " + unit.symbol;
    }
  }
  return monitor.name + " = " + format_number(monitor.value);
}

void ProgressDisplay::update(const Progress& progress, Clock::time_point now) {
  if (!first_) {
    first_ = progress;
    first_time_ = now;
  }
  latest_ = progress;
  latest_time_ = now;
}

std::string ProgressDisplay::render() const {
  if (!latest_) return "";
  const Progress& p = *latest_;
  std::string text = "step " + std::to_string(p.step) + "/" + std::to_string(p.n_steps) + "  t = " +
                     format_number(p.time) + "/" + format_number(p.end_time) + " s";
  for (const auto& monitor : p.monitors) text += "  " + describe_monitor(monitor);
  const double elapsed = std::chrono::duration<double>(latest_time_ - first_time_).count();
  if (elapsed > 0.0 && p.step > first_->step) {
    const double rate = static_cast<double>(p.step - first_->step) / elapsed;
    const double eta = static_cast<double>(p.n_steps - std::min(p.step, p.n_steps)) / rate;
    char tail[64];
    std::snprintf(tail, sizeof tail, "  %.0f steps/s  ETA %.0f s", rate, std::round(eta));
    text += tail;
  }
  return text;
}

}  // namespace fdcosim::launcher
