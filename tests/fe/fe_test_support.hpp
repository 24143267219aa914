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

}  // namespace fdcosim::fe::testing
