// fdcosim-dem --bench: times the anchor scene (anchor_scene.hpp) and prints
// one line, the same fields as bench/anchor/yade_step_bench.py, plus memory
// and the physics figures compared with YADE by bench/dem/.
#include "modes.hpp"

#include <fdcosim/dem/scenes/anchor_scene.hpp>
#include <fdcosim/dem/io/particle_io.hpp>
#include <fdcosim/dem/engine/communicator.hpp>
#include <fdcosim/dem/engine/domain_decomposition.hpp>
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
  // Under an MPI launcher the box is cut into the ranks' subdomains (one
  // rank included: the distributed code path, against the plain run).
  Communicator& world = Communicator::world();
  const bool distributed = launched_by_mpi() && mpi_built();
  if (distributed) {
    const Vec3 lower(packing.box->lower[0], packing.box->lower[1], packing.box->lower[2]);
    const Vec3 upper(packing.box->upper[0], packing.box->upper[1], packing.box->upper[2]);
    sim->distribute(std::make_unique<DomainDecomposition>(world, lower, upper));
  }
  sim->run(warmup);
  const std::uint64_t contacts = [&] {
    const auto s = sim->contact_statistics();
    return s.pair_contacts + s.boundary_contacts;
  }();
  const std::int64_t rebuilds_before = sim->n_rebuilds();
  const DecompositionTraffic traffic_before = distributed ? sim->decomposition()->traffic() : DecompositionTraffic{};
  world.barrier();
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  sim->run(steps);
  world.barrier();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // CPU time of all threads (of all ranks): on a shared machine it shows the
  // cost when the wall time is inflated by other processes
  const double cpu_seconds = world.sum(static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC);
  const std::uint64_t n_total = sim->n_particles_total();
  const double n = static_cast<double>(n_total);
  double floor_force = 0.0;  // the ranks' sum (every rank holds it after the step)
  for (std::size_t b = 0; b < sim->n_boundaries(); ++b)
    if (sim->boundary(b).name() == "z_min") floor_force = -sim->boundary(b).force().z();
  const Simulation::ContactStatistics statistics = sim->contact_statistics();
  const std::uint64_t memory = sim->memory_bytes_total();
  // halo figures per step and rank (sums over the ranks / ranks / steps)
  double halo[4] = {0.0, 0.0, 0.0, 0.0};
  double imbalance = 1.0;
  if (distributed) {
    const DecompositionTraffic& t = sim->decomposition()->traffic();
    halo[0] = static_cast<double>(t.halo.bytes - traffic_before.halo.bytes);
    halo[1] = static_cast<double>(t.halo.messages - traffic_before.halo.messages);
    halo[2] = static_cast<double>(sim->decomposition()->n_ghosts());
    halo[3] = static_cast<double>(t.ghosts.bytes + t.migration.bytes - traffic_before.ghosts.bytes -
                                  traffic_before.migration.bytes);
    world.sum(halo, 4);
    imbalance = sim->decomposition()->imbalance();
  }
  if (world.rank() != 0) return 0;
  const double per = 1.0 / (static_cast<double>(world.size()) * static_cast<double>(steps));
  std::printf(
      "fdcosim-dem ranks=%d threads=%d particles=%llu contacts=%llu steps=%ld seconds=%.3f dt=%.4e "
      "rebuilds=%lld memory_per_particle=%.0f contacts_end=%llu mean_overlap=%.4e "
      "floor_force=%.4e unbalanced=%.3e cpu_seconds=%.3f halo_bytes_per_step=%.0f halo_messages_per_step=%.2f "
      "ghosts=%.0f rebuild_bytes_per_step=%.0f imbalance=%.3f particle_steps_per_s=%.4e\n",
      world.size(), sim->threads(), static_cast<unsigned long long>(n_total),
      static_cast<unsigned long long>(contacts), steps, seconds, sim->timestep(),
      static_cast<long long>(sim->n_rebuilds() - rebuilds_before), static_cast<double>(memory) / n,
      static_cast<unsigned long long>(statistics.pair_contacts + statistics.boundary_contacts),
      statistics.mean_pair_overlap, floor_force, statistics.unbalanced_force_ratio, cpu_seconds, halo[0] * per,
      halo[1] * per, halo[2], halo[3] * per, imbalance, n * static_cast<double>(steps) / seconds);
  return 0;
}

}  // namespace fdcosim::dem::app
