// Helpers shared by the FE tests: settings from a TOML snippet of [fe].
#pragma once

#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/fe_case.hpp>

#include <string>

namespace fdcosim::fe::testing {

/// FeSettings from the text of a case file (which must hold an [fe] table).
inline FeSettings settings_from(const std::string& case_text) {
  return read_fe_settings(casefile::CaseFile::parse(case_text, "test case").root().section("fe"));
}

/// A 1 m pipe held axially at its trailing end and pulled at its free
/// leading end by 2000 N, ramped over 2 ms, with these [fe.damping] keys.
inline std::string end_loaded_bar(const std::string& damping_keys) {
  return R"(
[fe.pipe]
length = 1.0
elements_around = 8
elements_along = 10
[fe.supports]
leading_end = "free"
trailing_end = "axial"
[fe.loads]
end_force = 2000.0
ramp_time = 0.002
[fe.damping]
)" + damping_keys;
}

/// A 1 m pipe of `elements_around` x 5 elements pulled at 0.5 m/s by 10 mm
/// from a free trailing end, damped (ratio 0.2, local 0.2), its stable step
/// re-evaluated every 7 steps; `pull_keys` are added to [fe.pull] and
/// `sections` (the material, ...) after it.
inline std::string pulled_pipe(const std::string& sections, const std::string& pull_keys = "",
                               int elements_around = 8) {
  return R"(
[fe]
density = 940.0
[fe.pipe]
length = 1.0
elements_around = )" + std::to_string(elements_around) + R"(
elements_along = 5
[fe.damping]
ratio = 0.2
local = 0.2
[fe.supports]
leading_end = "pulled"
trailing_end = "free"
[fe.timestep]
recompute_every = 7
[fe.pull]
speed = 0.5
target_displacement = 0.01
)" + pull_keys + "\n" + sections;
}

}  // namespace fdcosim::fe::testing
