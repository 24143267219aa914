// The table of DEM scenes: one line per scene, the one list of their names.
#include "scene_list.hpp"

#include <stdexcept>

namespace fdcosim::dem {

const std::vector<const Scene*>& scenes() {
  static const std::vector<const Scene*> table = {
      &scene_list::deposition(),
      &scene_list::rigid_pipe(),
      &scene_list::pullout(),
      &scene_list::triaxial(),
  };
  return table;
}

std::vector<std::string> scene_names() {
  std::vector<std::string> names;
  for (const Scene* scene : scenes()) names.push_back(scene->name());
  return names;
}

const Scene& scene_of(const casefile::CaseFile& file) {
  const std::string name = file.root().section("dem").text("scene", "deposition", scene_names(), "the DEM scene");
  for (const Scene* scene : scenes())
    if (scene->name() == name) return *scene;
  file.root().section("dem").fail("scene", "no such scene");  // unreachable: text() checked the name
}

int stage_version(const std::string& stage) {
  std::string known;
  for (const Scene* scene : scenes())
    for (const Scene::StageKind& kind : scene->stages()) {
      if (kind.name == stage) return kind.version;
      known += (known.empty() ? "\"" : ", \"") + kind.name + "\" (scene " + scene->name() + ")";
    }
  throw std::invalid_argument("fdcosim-dem makes no stage \"" + stage + "\"; it makes " + known);
}

int Scene::run_alone(const casefile::CaseFile&, const std::filesystem::path&) const {
  throw std::invalid_argument("scene '" + name() + "' runs coupled: run the case with fdcosim run, which gives " +
                              "fdcosim-dem its --endpoint");
}

void Scene::make_stage(const casefile::CaseFile&, const std::string& stage, const std::filesystem::path&) const {
  throw std::invalid_argument("scene '" + name() + "' makes no stage \"" + stage + "\"");
}

int Scene::run_coupled(const casefile::CaseFile&, const CoupledRunInputs&, const std::filesystem::path&) const {
  std::string coupled;
  for (const Scene* scene : scenes())
    if (scene->runs_coupled()) coupled += (coupled.empty() ? "\"" : " or \"") + scene->name() + "\"";
  throw std::invalid_argument("scene '" + name() + "' runs alone; a coupled run needs [dem] scene = " + coupled);
}

}  // namespace fdcosim::dem
