// A box scene that runs alone (deposition, rigid_pipe): its keys are the box
// scenes' (read_scene_settings), and running it is one function of them.
#pragma once

#include "fdcosim/dem/scenes/scene.hpp"
#include "fdcosim/dem/scenes/box_scenes.hpp"

#include <utility>

namespace fdcosim::dem {

class AloneBoxScene final : public Scene {
 public:
  using Run = int (*)(const SceneSettings& settings, const std::filesystem::path& out);
  AloneBoxScene(std::string name, std::string summary, Run run)
      : name_(std::move(name)), summary_(std::move(summary)), run_(run) {}

  std::string name() const override { return name_; }
  std::string summary() const override { return summary_; }
  void check(const casefile::CaseFile& file) const override { read_scene_settings(file); }
  int run_alone(const casefile::CaseFile& file, const std::filesystem::path& out) const override {
    const SceneSettings settings = read_scene_settings(file);
    std::filesystem::create_directories(out);
    return run_(settings, out);
  }

 private:
  std::string name_, summary_;
  Run run_;
};

}  // namespace fdcosim::dem
