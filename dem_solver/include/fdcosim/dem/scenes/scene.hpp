// The DEM's scenes, chosen by a case's `[dem] scene`, as the FE's pipe
// materials are chosen by `[fe.material] law`: each scene reads and checks
// its own settings, and says what it can do (run alone, make a stage of the
// launcher's stage pipeline, take part in a coupled run). The table of
// scenes, the one list of their names, is in scene_registry.cpp.
//
//   deposition  the packing of the pull-out box (paper §3.1), alone
//   rigid_pipe  a rigid triangulated pipe pulled through the packing, alone
//   pullout     the soil of the coupled pull-out; makes the stage "packing"
//   triaxial    the drained triaxial test of the soil (paper §3.2), alone
#pragma once

#include "fdcosim/case/case_reader.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// What the executable hands a scene that runs coupled.
struct CoupledRunInputs {
  std::string endpoint;  ///< the coupler's address (ZeroMQ), from --endpoint
  /// Stages made before this run (the launcher's --stage-dir NAME=DIR).
  std::map<std::string, std::filesystem::path> stage_dirs;
};

class Scene {
 public:
  virtual ~Scene() = default;

  /// The value of `[dem] scene` that selects it.
  virtual std::string name() const = 0;
  /// One line: what it models and what it writes.
  virtual std::string summary() const = 0;

  /// Reads and checks every key of its [dem] sections (casefile::CaseError
  /// naming the key, the value and what was expected).
  virtual void check(const casefile::CaseFile& file) const = 0;

  /// Runs the scene alone, results in `out`; returns the exit code. A scene
  /// that only runs coupled refuses, saying how to run it.
  virtual int run_alone(const casefile::CaseFile& file, const std::filesystem::path& out) const;

  /// The stages it can make, with the declared format version of each (the
  /// launcher's stage cache is keyed on it, coupler/src/stage_pipeline.cpp).
  struct StageKind {
    std::string name;
    int version;
  };
  virtual std::vector<StageKind> stages() const { return {}; }
  /// The scene's stages run on several MPI ranks (the others run on rank 0
  /// alone, the other ranks waiting).
  virtual bool distributed_stages() const { return false; }
  /// Makes stage `stage` (one of stages()) into `out`.
  virtual void make_stage(const casefile::CaseFile& file, const std::string& stage,
                          const std::filesystem::path& out) const;

  /// True when it can take part in a coupled run.
  virtual bool runs_coupled() const { return false; }
  /// Takes part in a coupled run through the coupler at inputs.endpoint;
  /// returns the exit code.
  virtual int run_coupled(const casefile::CaseFile& file, const CoupledRunInputs& inputs,
                          const std::filesystem::path& out) const;
};

/// Every scene, in registry order.
const std::vector<const Scene*>& scenes();

/// The names of every scene, in registry order: the choices of `[dem] scene`.
std::vector<std::string> scene_names();

/// The scene that `[dem] scene` names (default "deposition"); an unknown
/// name is a CaseError listing the choices.
const Scene& scene_of(const casefile::CaseFile& file);

/// The declared format version of stage `stage`, made by whichever scene
/// makes it (std::invalid_argument naming the stages there are).
int stage_version(const std::string& stage);

}  // namespace fdcosim::dem
