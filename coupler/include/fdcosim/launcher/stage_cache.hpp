// The stage cache of the launcher.
//
// A scene runs as stages (for the pull-out: generate the packing, settle with
// the pipe in place under the surcharge, pull). Each stage saves its state in
// a folder; a later run reuses the saved folder of a stage whose inputs are
// unchanged instead of redoing it, and says so. The key of a stage is a hash
// of everything that decides its result: the canonical text of the case
// sections it reads, the contents of the input files it reads (including the
// key of the stage before it), the program that makes it and the format
// version that program declares for the stage (`fdcosim-dem --stage-version
// packing`), so a rebuilt solver that declares the same version reuses it.
//
// A stage is written into "<stage>-<key>.partial" and renamed to
// "<stage>-<key>" only when it completed, so an interrupted or failed stage is
// never reused.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fdcosim::launcher {

struct StageInputs {
  std::string stage;                            // "packing", "settle", ...
  std::string producer;                         // e.g. "fdcosim-dem"
  std::string stage_version;                    // what the producer declares for this stage, e.g. "1"
  std::vector<std::string> texts;               // canonical case sections, previous keys
  std::vector<std::filesystem::path> files;     // input files whose bytes matter
};

/// 16 hex digits (64-bit FNV-1a over every input, each length-prefixed so
/// that moving bytes from one input to the next changes the key).
std::string stage_key(const StageInputs& inputs);

class StageCache {
 public:
  /// `root` is created on first use.
  explicit StageCache(std::filesystem::path root);

  /// The default root: $XDG_CACHE_HOME/fdcosim/stages, else ~/.cache/fdcosim/stages.
  static std::filesystem::path default_root();

  /// The folder of a completed stage with this key, if there is one.
  std::optional<std::filesystem::path> find(const std::string& stage, const std::string& key) const;

  /// An empty folder to write the stage into (any earlier partial one is removed).
  std::filesystem::path begin(const std::string& stage, const std::string& key) const;

  /// Marks the stage complete (atomic rename) and writes a manifest listing
  /// its inputs; returns the final folder.
  std::filesystem::path commit(const std::string& stage, const std::string& key,
                               const StageInputs& inputs) const;

  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path final_path(const std::string& stage, const std::string& key) const;
  std::filesystem::path root_;
};

}  // namespace fdcosim::launcher
