// The "@progress" line: how the coupler, or a solver running alone, tells
// the launcher where the run is. One line on stdout, the four fixed fields
// first, then any number of named monitor values in the order given:
//   @progress step=<completed steps> n_steps=<n> time=<s> end_time=<s> [<name>=<value> ...]
// e.g. the pull-out's
//   @progress step=1200 n_steps=41667 time=0.0144 end_time=0.5 pull_mm=1.2 pull_force_n=35.1
//
// A monitor name is lower-case letters, digits and underscores, and none of
// the fixed fields. Its last word is the unit its value is given in, so the
// launcher shows it without knowing the scene: `pull_mm=1.2` is shown as
// "pull 1.2 mm", `pull_force_n=35.1` as "pull force 35.1 N" (the units the
// launcher knows are in coupler/src/progress.cpp; a name whose last word is
// none of them is shown as it is, "name = value"). An emitter scales its
// values to the unit its name says.
#pragma once

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace fdcosim::protocol {

/// One named value of the run the launcher shows beside the step and time.
struct MonitorValue {
  std::string name;  ///< [a-z0-9_]+, its last word the unit of `value`
  double value = 0.0;
};

/// The fields every progress line has, in this order; no monitor takes their names.
inline constexpr std::string_view progress_fixed_fields[] = {"step", "n_steps", "time", "end_time"};

/// True for a name made of [a-z0-9_] only, not empty, and not a fixed field.
inline bool is_monitor_name(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  for (std::string_view fixed : progress_fixed_fields)
    if (name == fixed) return false;
  return true;
}

/// The line for the launcher; values with %.9g, so what it reads back is the
/// value to 9 digits. std::invalid_argument for a bad or repeated monitor name
/// (an emitter's mistake, not the user's).
inline std::string progress_line(std::uint64_t step, std::uint64_t n_steps, double time, double end_time,
                                 const std::vector<MonitorValue>& monitors = {}) {
  char field[128];
  std::snprintf(field, sizeof field, "@progress step=%llu n_steps=%llu time=%.9g end_time=%.9g",
                static_cast<unsigned long long>(step), static_cast<unsigned long long>(n_steps), time, end_time);
  std::string line = field;
  for (std::size_t i = 0; i < monitors.size(); ++i) {
    const MonitorValue& monitor = monitors[i];
    if (!is_monitor_name(monitor.name))
      throw std::invalid_argument("progress line: monitor name \"" + monitor.name +
                                  "\": expected [a-z0-9_]+ and none of step, n_steps, time, end_time");
    for (std::size_t j = 0; j < i; ++j)
      if (monitors[j].name == monitor.name)
        throw std::invalid_argument("progress line: monitor name \"" + monitor.name + "\" given twice");
    std::snprintf(field, sizeof field, "=%.9g", monitor.value);
    line += " " + monitor.name + field;
  }
  return line;
}

}  // namespace fdcosim::protocol
