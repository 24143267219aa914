// The launcher's live progress line, fed by the "@progress ..." lines the
// coupler (or a solo solver) prints; see fdcosim/protocol/progress_line.hpp.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/protocol/progress_line.hpp"

namespace fdcosim::launcher {

struct Progress {
  std::uint64_t step = 0;
  std::uint64_t n_steps = 0;
  double time = 0.0;
  double end_time = 0.0;
  std::vector<protocol::MonitorValue> monitors;  ///< whatever the emitter named, in its order
};

/// std::nullopt unless `line` is a well-formed @progress line: step and
/// n_steps given, every field NAME=NUMBER, every other name a monitor name
/// (protocol::is_monitor_name). Any monitor names are accepted.
std::optional<Progress> parse_progress_line(const std::string& line);

/// How one monitor value is shown: "pull 1.2 mm" for pull_mm=1.2 (its last
/// word a unit the launcher knows), else "name = value".
std::string describe_monitor(const protocol::MonitorValue& monitor);

class ProgressDisplay {
 public:
  using Clock = std::chrono::steady_clock;
  void update(const Progress& progress, Clock::time_point now = Clock::now());
  bool has_progress() const { return latest_.has_value(); }
  /// "step 1200/41667  t = 0.0144/0.5 s  pull 1.2 mm  pull force 35.1 N  850 steps/s  ETA 48 s"
  std::string render() const;

 private:
  std::optional<Progress> latest_;
  std::optional<Progress> first_;
  Clock::time_point first_time_, latest_time_;
};

}  // namespace fdcosim::launcher
