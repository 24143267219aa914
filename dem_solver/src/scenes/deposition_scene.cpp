// [dem] scene = "deposition": the packing of the pull-out box alone (paper
// §3.1): staged generation around a rigid pipe under the servo surcharge;
// writes packing.h5/.csv, state.h5, stages.csv, snapshots and summary.json
// (cases/deposition/README.md).
#include "alone_box_scene.hpp"
#include "box_scene_summary.hpp"
#include "scene_list.hpp"

#include "fdcosim/dem/io/output.hpp"
#include "fdcosim/dem/scenes/box_scenes.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <iostream>

namespace fdcosim::dem {
namespace {

int run(const SceneSettings& s, const std::filesystem::path& out) {
  const auto start = std::chrono::steady_clock::now();
  SceneModel model = generate_scene_packing(s, out, [](const std::string& line) { std::cout << line << std::endl; });
  if (s.snapshots) SnapshotWriter(out / "snapshots").write(*model.simulation);
  nlohmann::ordered_json summary;
  summary["scene"] = "deposition";
  summarise_box_state(summary, *model.simulation, *model.box);
  summary["wall_time_s"] = seconds_since(start);
  write_summary(summary, out / "summary.json");
  std::cout << "deposition done: " << model.simulation->particles().size() << " particles, porosity "
            << model.box->porosity(*model.simulation) << ", results in " << out.string() << std::endl;
  return 0;
}

}  // namespace

const Scene& scene_list::deposition() {
  static const AloneBoxScene scene("deposition",
                                   "the packing of the pull-out box (paper 3.1), alone: packing.h5/.csv, state.h5, stages.csv, snapshots",
                                   &run);
  return scene;
}

}  // namespace fdcosim::dem
