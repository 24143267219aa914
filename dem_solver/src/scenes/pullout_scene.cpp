// [dem] scene = "pullout": the soil of the coupled pull-out (paper §3.3).
// The packing comes from [dem.packing] file, from the stage "packing" the
// launcher made (--stage-dir packing=DIR), or is generated first (with a
// rigid pipe standing in for the FE pipe) into DIR/packing. The interface
// triangles come from the coupler (coupled.hpp); each coupling step the
// soil receives the pipe's surface positions and sends back its forces
// (eq. 12-13). Writes dem_interface.csv/.h5, dem_energy.csv/.h5, snapshots,
// dem_summary.json (the soil stress per slab) and dem_state.h5
// (cases/pullout_quick/README.md; pullout_run.hpp). At the coupler's request
// it writes its part of a checkpoint at the top of a step, and a resumed run
// continues from one (pullout_checkpoint.hpp).
#include "scene_list.hpp"

#include "fdcosim/dem/scenes/coupled.hpp"
#include "fdcosim/dem/io/particle_io.hpp"
#include "fdcosim/dem/scenes/box_scenes.hpp"
#include "fdcosim/dem/scenes/pullout_checkpoint.hpp"
#include "fdcosim/dem/scenes/pullout_run.hpp"
#include "fdcosim/dem/scenes/rank_link.hpp"
#include "fdcosim/dem/io/state_io.hpp"
#include "fdcosim/protocol/participant_link.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

#ifndef FDCOSIM_VERSION
#define FDCOSIM_VERSION "unknown"
#endif

namespace fdcosim::dem {
namespace {

/// Stage "packing": the grains generated around the pipe's stand-in,
/// compacted and settled under the surcharge (DIR/packing.h5). Bump when
/// the packing's algorithm or file format changes: the launcher's stage
/// cache is keyed on it, not on this program's bytes.
constexpr const char* kPackingStage = "packing";
constexpr int kPackingStageVersion = 2;  // 2: a zoned packing's graded transition ring ([dem.shell] transition)

// How far past the interface's stable step a run may start (the coupled
// loop below): below it the coupler's lowering of the step saves the run.
constexpr double kInterfaceStepMargin = 10.0;

// The run's step against its stable step, and what the neighbour search
// cost (a wide grading shortens the step and lengthens the search: the hard
// case `wide-grading`, docs/stability.md).
void report_run_cost(Simulation& simulation, std::uint64_t n_steps, std::chrono::duration<double> elapsed) {
  const auto& radius = simulation.particles().radius;
  const auto [smallest, largest] = std::minmax_element(radius.begin(), radius.end());
  const std::uint64_t n_grains = simulation.n_particles_total();  // collective when distributed
  const double stable = simulation.stable_timestep(), p_wave = simulation.p_wave_timestep(),
               contact = simulation.contact_timestep();
  const NeighbourSearch& search = simulation.neighbours();
  std::cout << "fdcosim-dem: " << n_steps << " steps of " << simulation.timestep() << " s in " << elapsed.count()
            << " s; stable step " << stable << " s ([dem] timestep_safety x the smaller of the "
            << "p-wave step " << p_wave << " s and the contact step " << contact << " s); grains " << n_grains
            << ", radii "
            << *smallest << " to " << *largest << " m (1:" << *largest / *smallest << "); neighbour search "
            << search.n_rebuilds() << " rebuilds in " << search.rebuild_seconds() << " s ("
            << 100.0 * search.rebuild_seconds() / std::max(elapsed.count(), 1e-12) << " % of the run), "
            << search.pairs().n_pairs() << " pairs listed (" << 2.0 * double(search.pairs().n_pairs()) / double(radius.size())
            << " per grain)";
  if (const DomainDecomposition* d = simulation.decomposition()) {
    const double steps = std::max<double>(1.0, double(n_steps));
    std::cout << "; " << Communicator::world().size() << " MPI ranks (" << d->dims()[0] << " x " << d->dims()[1]
              << " x " << d->dims()[2] << "), imbalance " << d->imbalance() << " after the last rebuild, "
              << d->traffic().rebalances << " rebalances, rank 0's halo " << double(d->traffic().halo.bytes) / steps
              << " bytes a step";
  }
  if (const Simulation::OverlapRecord& deepest = simulation.largest_overlap_seen(); deepest.step >= 0)
    std::cout << "; largest overlap " << deepest.overlap.ratio << " of the smaller radius (grains "
              << deepest.overlap.id1 << " and " << deepest.overlap.id2 << ", step " << deepest.step << ", t = "
              << deepest.time << " s)";
  std::cout << std::endl;
}

int run_coupled_pullout(const SceneSettings& settings, const std::string& endpoint,
                        const protocol::LinkOptions& link_options, const std::filesystem::path& out) {
  std::filesystem::create_directories(out);
  Packing packing;
  if (!settings.packing_file.empty()) {
    packing = read_packing(settings.packing_file);
    std::cout << "packing " << settings.packing_file.string() << ": " << packing.size() << " particles" << std::endl;
  } else {
    if (Communicator::world().distributed())  // the packing's generation runs on one rank (README)
      throw std::invalid_argument("a coupled DEM on " + std::to_string(Communicator::world().size()) +
                                  " MPI ranks needs its packing made first: the launcher's stage \"packing\" "
                                  "(fdcosim run), or [dem.packing] file");
    std::cout << "no [dem.packing] file: generating the packing first" << std::endl;
    SceneModel generated = generate_scene_packing(settings, out / "packing",
                                                  [](const std::string& line) { std::cout << line << std::endl; });
    packing = packing_of(generated);
  }
  CoupledSoil soil(settings, packing);
  // Rank 0 speaks to the coupler for all ranks (rank_link.hpp).
  Communicator& world = Communicator::world();
  RankLink link(world, world.rank() == 0 ? std::make_unique<protocol::ParticipantLink>(
                                               protocol::Role::dem, endpoint, "fdcosim-dem", FDCOSIM_VERSION,
                                               link_options)
                                         : nullptr);
  if (soil.simulation().distributed())
    std::cout << "fdcosim-dem: " << world.size() << " ranks, subdomains "
              << soil.simulation().decomposition()->dims()[0] << " x " << soil.simulation().decomposition()->dims()[1]
              << " x " << soil.simulation().decomposition()->dims()[2] << " (x, y, z)" << std::endl;
  try {
    const protocol::StartInfo start = link.hello(soil.stable_timestep());
    soil.attach_interface(start.triangles, start.vertex_coordinates);
    if (!start.vertex_masses.empty() && settings.interface_step_limit) soil.set_vertex_masses(start.vertex_masses);
    soil.set_timestep(link.dt());
    const std::filesystem::path results = start.output_dir.empty() ? out : std::filesystem::path(start.output_dir);
    std::filesystem::create_directories(results);
    if (settings.front_opening_radius > 0.0)  // cut by attach_interface about the FE pipe's axis
      std::cout << "front wall: an opening of radius " << settings.front_opening_radius
                << " m about the pipe's axis" << std::endl;
    PulloutSoilRun run(settings, soil, start.vertex_coordinates, results, link.dt());
    PulloutLoopState& loop = run.loop();
    // A resumed run continues from the start of its checkpoint's step, with
    // the soil, this loop's numbers and the outputs as they were there.
    std::uint64_t first_step = 0;
    double t = 0.0;
    if (start.resumed()) {
      read_pullout_checkpoint(start.resume_file, start.resume_step, start.resume_time, run);
      first_step = start.resume_step;
      t = start.resume_time;
      std::cout << "fdcosim-dem: resumed at step " << first_step << " (t = " << t << " s) from "
                << start.resume_file << std::endl;
    }
    const auto run_start = std::chrono::steady_clock::now();
    for (std::uint64_t n = first_step; n < link.n_steps(); ++n) {
      // The state at the start of step n, before any of its work.
      if (const auto request = link.checkpoint_due(n))  // collective when distributed: rank 0 writes
        link.report_checkpoint(n, t, write_pullout_checkpoint(request->directory, n, t, run));
      // The grains' own forces of step n while the FE computes the positions
      // of t_n (coupler/README.md, "overlap"); a timestep change reaches the
      // DEM a step early for this.
      soil.set_timestep(link.dt_at(n));
      soil.prepare_step();
      const RankLink::Positions p = link.receive_positions(n, t);
      if (p.positions.size() != 3 * soil.interface().n_vertices() || p.velocities.size() != p.positions.size()) {
        throw std::runtime_error("positions of " + std::to_string(p.positions.size() / 3) + " vertices for an interface of " +
                                 std::to_string(soil.interface().n_vertices()));
      }
      const std::vector<double>& forces = soil.step(p.positions.data(), p.velocities.data());
      const CoupledSoil::InterfaceStep limit = soil.interface_stable_step();
      // The coupler lowers the step two steps after it is told: at 10 times
      // the limit the pipe's surface grows by (omega dt)^2 ~ 400 a step
      // meanwhile (the tiny case's pipe survived 11.5 x, not 17 x).
      if (n == 0 && link.dt() > kInterfaceStepMargin * limit.dt) {
        std::ostringstream message;
        message << "the interface springs at vertex " << limit.vertex << " (" << limit.stiffness
                << " N/m against its " << limit.mass << " kg of pipe) allow a coupling step of at most "
                << limit.dt << " s, and the coupling step is " << link.dt() << " s, " << link.dt() / limit.dt
                << " times longer (the limit " << kInterfaceStepMargin
                << "): the first steps, before the coupler can lower it, would blow the pipe's surface up. Lower "
                   "[coupling] safety by that factor, or make the pipe heavier or the grains softer";
        throw std::runtime_error(message.str());
      }
      link.send_forces(n, t, forces);
      loop.shortest_interface_step = std::min(loop.shortest_interface_step, limit.dt);
      // Only a step in use past the bound is lowered (the bound, Gershgorin's,
      // is conservative; the runs below it are left as they are).
      if (limit.dt < link.dt() && limit.dt < 0.99 * loop.announced_step) {
        std::cout << "fdcosim-dem: step " << n << ": the interface springs at vertex " << limit.vertex << " ("
                  << limit.stiffness << " N/m against its " << limit.mass
                  << " kg of pipe) allow a coupling step of at most 2 sqrt(m/S) = " << limit.dt
                  << " s, below the " << loop.announced_step << " s announced: the coupler is told" << std::endl;
        loop.announced_step = limit.dt;
        link.send_timestep_update(n, t + link.dt(), loop.announced_step);
      }
      t += link.dt();
      run.after_step(n, t, p.positions.data(), link.n_steps());
    }
    link.send_done(link.n_steps(), t);
    report_run_cost(soil.simulation(), link.n_steps() - first_step, std::chrono::steady_clock::now() - run_start);
    if (!start.vertex_masses.empty() && settings.interface_step_limit)
      std::cout << "fdcosim-dem: the interface springs against the pipe's masses allowed a coupling step of "
                << loop.shortest_interface_step << " s at the least (the last coupling step " << link.dt() << " s)"
                << std::endl;
    run.finish();
    return 0;
  } catch (const protocol::PeerStopped& stopped) {
    save_state(soil.simulation(), out / "dem_state.h5");  // keep what was computed (every rank is here)
    if (world.rank() == 0) std::cerr << "fdcosim-dem: error: " << stopped.what() << "\n";
    return 1;
  } catch (const protocol::CouplingError&) {
    throw;
  } catch (const std::exception& error) {
    link.send_error(error.what());
    throw;
  }
}

class PulloutScene final : public Scene {
 public:
  std::string name() const override { return "pullout"; }
  std::string summary() const override {
    return "the soil of the coupled pull-out: the pipe's surface from the coupler; makes the stage \"packing\"";
  }
  void check(const casefile::CaseFile& file) const override { read_scene_settings(file); }
  std::vector<StageKind> stages() const override { return {{kPackingStage, kPackingStageVersion}}; }
  bool distributed_stages() const override { return true; }
  void make_stage(const casefile::CaseFile& file, const std::string& stage,
                  const std::filesystem::path& out) const override {
    if (stage != kPackingStage) Scene::make_stage(file, stage, out);
    const SceneSettings settings = read_scene_settings(file);
    std::filesystem::create_directories(out);
    generate_scene_packing(settings, out, [](const std::string& line) { std::cout << line << std::endl; });
  }
  bool runs_coupled() const override { return true; }
  int run_coupled(const casefile::CaseFile& file, const CoupledRunInputs& inputs,
                  const std::filesystem::path& out) const override {
    SceneSettings settings = read_scene_settings(file);
    const protocol::LinkOptions link_options = protocol::link_options_of_case(file, protocol::Role::dem);  // keys first
    if (const auto packing = inputs.stage_dirs.find(kPackingStage); packing != inputs.stage_dirs.end())
      settings.packing_file = packing->second / "packing.h5";
    return run_coupled_pullout(settings, inputs.endpoint, link_options, out);
  }
};

}  // namespace

const Scene& scene_list::pullout() {
  static const PulloutScene scene;
  return scene;
}

}  // namespace fdcosim::dem
