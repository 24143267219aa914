// fdcosim-dem --bench: times the anchor scene (anchor_scene.hpp) and prints
// one line, the same fields as bench/anchor/yade_step_bench.py, plus memory
// and the physics figures compared with YADE by bench/dem/.
#include "modes.hpp"

#include <fdcosim/dem/scenes/anchor_scene.hpp>
#include <fdcosim/dem/io/particle_io.hpp>
#include <fdcosim/dem/engine/planar_wall.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace fdcosim::dem::app {

namespace {

long parse_count(const std::vector<std::string>& args, std::size_t& k, const char* name, long min) {
  if (k + 1 >= args.size()) throw std::invalid_argument(std::string(name) + " needs a value");
  const std::string& text = args[++k];
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value < min)
    throw std::invalid_argument(std::string(name) + " " + text + ": expected a whole number >= " +
                                std::to_string(min));
  return value;
}

}  // namespace

int run_bench(const std::vector<std::string>& args) {
  if (args.size() < 2) throw std::invalid_argument("--bench needs a packing file");
  const std::string packing_path = args[1];
  long steps = 1000, warmup = 200, threads = 0;
  AnchorSceneOptions options;
  for (std::size_t k = 2; k < args.size(); ++k) {
    if (args[k] == "--steps")
      steps = parse_count(args, k, "--steps", 1);
    else if (args[k] == "--warmup")
      warmup = parse_count(args, k, "--warmup", 0);
    else if (args[k] == "--threads")
      threads = parse_count(args, k, "--threads", 1);
    else if (args[k] == "--paper-law")
      options.paper_law = true;
    else
      throw std::invalid_argument("--bench: unknown option '" + args[k] + "'");
  }
  options.threads = static_cast<int>(threads);
  const Packing packing = read_packing_text(packing_path);
  auto sim = make_anchor_scene(packing, options);
  sim->run(warmup);
  const std::size_t contacts = sim->n_contacts();
  const std::int64_t rebuilds_before = sim->n_rebuilds();
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  sim->run(steps);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // CPU time of all threads: on a shared machine it shows the cost when the
  // wall time is inflated by other processes
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double n = static_cast<double>(sim->particles().size());
  double floor_force = 0.0;
  for (std::size_t b = 0; b < sim->n_boundaries(); ++b)
    if (sim->boundary(b).name() == "z_min") floor_force = -sim->boundary(b).force().z();
  std::printf(
      "fdcosim-dem threads=%d particles=%zu contacts=%zu steps=%ld seconds=%.3f dt=%.4e "
      "rebuilds=%lld memory_per_particle=%.0f contacts_end=%zu mean_overlap=%.4e "
      "floor_force=%.4e unbalanced=%.3e cpu_seconds=%.3f particle_steps_per_s=%.4e\n",
      sim->threads(), sim->particles().size(), contacts, steps, seconds, sim->timestep(),
      static_cast<long long>(sim->n_rebuilds() - rebuilds_before),
      static_cast<double>(sim->memory_bytes()) / n, sim->n_contacts(), sim->mean_pair_overlap(),
      floor_force, sim->unbalanced_force_ratio(), cpu_seconds,
      n * static_cast<double>(steps) / seconds);
  return 0;
}

}  // namespace fdcosim::dem::app
