// [dem] scene = "rigid_pipe": a rigid (steel) triangulated pipe pulled
// axially at constant speed through the packing, alone (Meidani, Meguid &
// Chouinard 2017); writes pull.csv/.h5 (force against displacement), the
// packing's files and summary.json (cases/rigid_pipe/README.md).
#include "alone_box_scene.hpp"
#include "box_scene_summary.hpp"
#include "scene_list.hpp"

#include "fdcosim/dem/io/output.hpp"
#include "fdcosim/dem/scenes/box_scenes.hpp"

#include <nlohmann/json.hpp>

#include "fdcosim/dem/io/particle_io.hpp"
#include "fdcosim/protocol/progress_line.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>

namespace fdcosim::dem {
namespace {

int run(const SceneSettings& s, const std::filesystem::path& out) {
  const auto start = std::chrono::steady_clock::now();
  if (!s.has_pipe) throw std::invalid_argument("the rigid_pipe scene needs [dem.pipe] enabled = true");
  SceneModel model;
  if (s.packing_file.empty()) {
    model = generate_scene_packing(s, out, [](const std::string& line) { std::cout << line << std::endl; });
  } else {
    const Packing packing = read_packing(s.packing_file);
    model = make_scene_model(s, packing, true, packing.box);
    std::cout << "packing " << s.packing_file.string() << ": " << packing.size() << " particles; settling"
              << std::endl;
    settle(*model.simulation, s.generation.unbalanced_threshold, s.generation.min_settle_time,
           s.generation.max_settle_time, s.generation.check_interval);
  }
  Simulation& simulation = *model.simulation;
  apply_pull_guards(s, simulation);
  TriangleSurface& pipe = *model.box->pipe();
  pipe.set_vertical_freedom(std::nullopt);  // the pull prescribes its motion
  const Vec3 axis = Vec3::UnitX();
  pipe.set_vertices(pipe.positions(), std::vector<Vec3>(pipe.n_vertices(), s.pull_speed * axis));
  pipe.set_advance_with_velocities(true);
  SnapshotWriter snapshots(out / "snapshots");
  if (s.snapshots) snapshots.write(simulation);

  const double t0 = simulation.time();
  const double duration = s.pull_displacement / s.pull_speed;
  const auto n_steps = static_cast<std::int64_t>(std::ceil(duration / simulation.timestep()));
  const auto record_every = std::max<std::int64_t>(1, std::int64_t(s.record_interval / simulation.timestep()));
  TimeSeries series(out / "pull.csv", out / "pull.h5",
                    {"time", "displacement", "pull_force", "normal_force_sum", "top_stress", "n_contacts",
                     "tunnelled"});
  double peak = 0.0, peak_displacement = 0.0;
  for (std::int64_t n = 1; n <= n_steps; ++n) {
    simulation.step();
    if (n % record_every != 0 && n != n_steps) continue;
    const double displacement = s.pull_speed * (simulation.time() - t0);
    // The pull force is what holds the pipe against the soil's drag: minus
    // the axial force the particles exert on it.
    const double pull_force = -pipe.total_force().dot(axis);
    series.record({simulation.time() - t0, displacement, pull_force, pipe.normal_force_sum(), model.box->top_stress(),
                   double(pipe.n_contacts()), double(pipe.n_tunnelled())});
    if (pull_force > peak) {
      peak = pull_force;
      peak_displacement = displacement;
    }
    std::cout << protocol::progress_line(n, n_steps, simulation.time() - t0, duration,
                                         {{"pull_mm", 1e3 * displacement}, {"pull_force_n", pull_force}})
              << std::endl;
  }
  series.close();
  if (s.snapshots) snapshots.write(simulation);
  nlohmann::ordered_json summary;
  summary["scene"] = "rigid_pipe";
  summary["peak_pull_force_n"] = peak;
  summary["displacement_at_peak_m"] = peak_displacement;
  summary["pull_speed_m_per_s"] = s.pull_speed;
  summary["pipe_contacts"] = pipe.n_contacts();
  summary["tunnelled"] = pipe.n_tunnelled();
  summarise_box_state(summary, simulation, *model.box);
  summary["wall_time_s"] = seconds_since(start);
  write_summary(summary, out / "summary.json");
  std::cout << "rigid pipe done: peak pull force " << peak << " N at " << peak_displacement * 1e3
            << " mm; results in " << out.string() << std::endl;
  return 0;
}

}  // namespace

const Scene& scene_list::rigid_pipe() {
  static const AloneBoxScene scene("rigid_pipe",
                                   "a rigid pipe pulled axially through the packing, alone: pull.csv/.h5, the packing's files",
                                   &run);
  return scene;
}

}  // namespace fdcosim::dem
