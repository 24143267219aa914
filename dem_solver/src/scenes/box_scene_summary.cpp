#include "box_scene_summary.hpp"

#include "fdcosim/dem/scenes/packing_generator.hpp"

#include <fstream>
#include <stdexcept>

namespace fdcosim::dem {

void summarise_box_state(nlohmann::ordered_json& summary, Simulation& simulation, BoxScene& box) {
  summary["particles"] = simulation.particles().size();
  summary["porosity"] = box.porosity(simulation);
  const Eigen::Matrix3d stress = contact_stress(simulation, box.container_volume());
  summary["mean_stress_pa"] = stress.trace() / 3.0;
  summary["vertical_stress_pa"] = stress(2, 2);
  summary["top_stress_pa"] = box.top_stress();
  summary["bottom_stress_pa"] = box.bottom_stress();
  summary["box_height_m"] = box.box().upper[2] - box.box().lower[2];
}

void write_summary(const nlohmann::ordered_json& summary, const std::filesystem::path& path) {
  std::ofstream out(path);
  out << summary.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace fdcosim::dem
