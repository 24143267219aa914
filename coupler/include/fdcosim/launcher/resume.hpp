// `fdcosim run CASE --resume [DIR]`: which checkpoint a resumed run starts
// from, and whether the case may continue it (coupler/README.md,
// "Checkpoints and resume").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fdcosim/coupler/checkpoint_store.hpp"

namespace fdcosim::launcher {

/// Keys a resumed run may change without changing its answer: how long to
/// wait, where to listen, when to checkpoint, what to report, where the
/// results go, the case's description and where its relative paths point.
/// Every other key must be as the checkpoint's case had it.
bool key_may_change_on_resume(const std::string& dotted_key);

/// The keys whose values differ between two case files (TOML), each as
/// "key: was V1, now V2" ("(absent)" for a missing key), keys that may
/// change on resume left out. Throws std::runtime_error if either file
/// cannot be parsed.
std::vector<std::string> differing_case_keys(const std::filesystem::path& checkpoint_case,
                                             const std::filesystem::path& current_case);

/// The checkpoint to resume a run in `results` from: the newest complete one
/// that passes its checks (find_resume_point), checked against the case the
/// run would now use. Prints which one, and any newer ones skipped and why,
/// to `log`. Throws std::runtime_error when there is none, or when the case
/// differs in a key that matters (naming it), or when the case traces.
coupler::ResumePoint choose_resume_point(const std::filesystem::path& results, const std::filesystem::path& current_case,
                                         std::ostream& log);

}  // namespace fdcosim::launcher
