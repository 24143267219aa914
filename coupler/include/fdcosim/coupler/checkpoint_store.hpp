// The checkpoints of a coupled run on the disk (coupler/README.md,
// "Checkpoints and resume"):
//
//   <results>/checkpoints/step-0000012000/          one complete checkpoint
//       manifest.json    format, step, time, the case's CRC-32, the code version, and
//                        every file of every part with its size and CRC-32
//       case.toml        the case as it was run (a resume compares its keys)
//       coupler_state.h5 the coupler's part (coupler_checkpoint.hpp)
//       fe_*, dem_*      the solvers' parts, named by each solver
//   <results>/checkpoints/step-0000013000.partial/  one being written
//
// A checkpoint becomes complete in one step: its manifest is committed
// (durable_file.hpp) and the folder renamed from .partial. A kill at any
// moment leaves the complete ones as they were; a damaged file is found by
// its CRC-32 on resume, and the checkpoint before is used.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "fdcosim/protocol/messages.hpp"

namespace fdcosim::coupler {

/// Version of this layout and of the coupler's part; a resume refuses
/// another. Bump when either changes.
inline constexpr int checkpoint_format = 1;

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A checkpoint of another format than this fdcosim reads.
class CheckpointFormatError : public CheckpointError {
 public:
  using CheckpointError::CheckpointError;
};

struct CheckpointManifest {
  int format = checkpoint_format;
  std::uint64_t step = 0;
  double time = 0.0;                ///< s, exactly the time of the step as the coupler holds it
  std::uint32_t case_crc32 = 0;     ///< of case.toml
  std::string code_version;
  /// "coupler", "fe", "dem": the files of each part; the first of a solver's
  /// files is the one it is handed back on resume.
  std::map<std::string, std::vector<protocol::CheckpointFile>> parts;
};

/// "step-0000012000".
std::string checkpoint_folder_name(std::uint64_t step);

/// Writes and removes checkpoint folders under one root (<results>/checkpoints).
class CheckpointStore {
 public:
  CheckpointStore(std::filesystem::path root, unsigned keep);
  const std::filesystem::path& root() const { return root_; }
  /// Creates (empty) the .partial folder of `step` and returns it.
  std::filesystem::path begin(std::uint64_t step);
  /// Commits the manifest of a checkpoint begun with begin(), renames its
  /// folder to the complete name and removes the oldest complete ones
  /// beyond `keep`. Returns the complete folder.
  std::filesystem::path complete(const CheckpointManifest& manifest);

 private:
  std::filesystem::path root_;
  unsigned keep_;
};

/// The complete checkpoints under `root`, newest first.
std::vector<std::filesystem::path> complete_checkpoints(const std::filesystem::path& root);

/// Reads a checkpoint's manifest. Throws CheckpointError naming the file if
/// it is unreadable, or if it has another format than checkpoint_format
/// (naming both).
CheckpointManifest read_checkpoint_manifest(const std::filesystem::path& folder);

/// Empty if every file the manifest names exists with its size and CRC-32;
/// else what is wrong with the first that does not.
std::string verify_checkpoint(const std::filesystem::path& folder, const CheckpointManifest& manifest);

struct ResumePoint {
  std::filesystem::path folder;
  CheckpointManifest manifest;
  std::vector<std::string> skipped;  ///< newer checkpoints that failed their checks, and why
};

/// The newest complete checkpoint under `root` that passes verify_checkpoint.
/// Throws CheckpointError when there is none (naming the root and, if some
/// were skipped, why), or when the newest readable manifest has another
/// format (a resume would not read it).
ResumePoint find_resume_point(const std::filesystem::path& root);

/// Removes every checkpoint (complete or partial) of a step after `step`:
/// the resumed run writes them again.
void remove_checkpoints_after(const std::filesystem::path& root, std::uint64_t step);

}  // namespace fdcosim::coupler
