#include "fdcosim/dem/scenes/pullout_run.hpp"

#include "fdcosim/dem/io/state_io.hpp"

#include <algorithm>
#include <iostream>
#include <string>

namespace fdcosim::dem {

namespace {

std::vector<std::string> energy_series_columns() {
  std::vector<std::string> columns{"time"};
  for (const std::string& c : energy_columns()) columns.push_back(c);
  columns.push_back("interface_work");
  return columns;
}

}  // namespace

PulloutSoilRun::PulloutSoilRun(const SceneSettings& settings, CoupledSoil& soil,
                               const std::vector<double>& reference_coordinates,
                               const std::filesystem::path& results, double dt)
    : soil_(soil),
      results_(results),
      snapshots_on_(settings.snapshots),
      sides_by_stress_(settings.stress_controlled_sides),
      front_by_stress_(settings.stress_controlled_front),
      leading_end_(reference_coordinates),
      snapshot_schedule_(settings.snapshots_at),
      soil_stress_(interface_radius(reference_coordinates)) {
  if (Communicator::world().rank() == 0) {  // the files: rank 0's (one rank when not distributed)
    // Snapshots for the soil displacement field and the contact network of
    // paper Figures 15-16: after the first step, at the pull start, at each
    // [dem.output] snapshots_at leading-end displacement, and at the end.
    snapshots_.emplace(results / "snapshots");  // creates `results` too, before series_ opens its CSV
    series_.emplace(results / "dem_interface.csv", results / "dem_interface.h5",
                    std::vector<std::string>{"time", "force_x", "force_y", "force_z", "n_contacts",
                                             "normal_force_sum", "top_stress", "side_stress_y_min",
                                             "side_stress_y_max", "front_stress", "tunnelled",
                                             "leading_end_displacement", "largest_overlap_ratio"});
  }
  loop_.announced_step = soil.stable_timestep();
  loop_.record_every = std::max<std::uint64_t>(1, std::uint64_t(settings.record_interval / dt));
  // The soil's side of the coupled energy balance (tools/pullout_report.py):
  // its ledger (energy.hpp) from the run's start, and the work of the
  // pipe's motion on the grains, which the FE's work of the soil's forces
  // on the pipe should cancel.
  if (settings.energy_balance) {
    soil.simulation().set_energy_tracking(true);
    soil.interface().reset_work_on_particles();
    if (writes()) energy_series_.emplace(results / "dem_energy.csv", results / "dem_energy.h5", energy_series_columns());
  }
}

void PulloutSoilRun::snapshot(const std::string& reason) {
  Simulation& simulation = soil_.simulation();
  const std::unique_ptr<Simulation> whole = simulation.gather_on_root();  // distributed: the run on rank 0
  if (!writes()) return;
  const Simulation& scene = whole ? *whole : simulation;
  snapshots_->write(scene, {reason, loop_.leading_end_displacement}, &soil_.interface());
  soil_stress_.observe(scene, reason, loop_.leading_end_displacement);
}

void PulloutSoilRun::hold_walls_at_pull_start(double time) {
  if (!(sides_by_stress_ || front_by_stress_) || loop_.walls_held ||
      !(loop_.leading_end_displacement > SnapshotSchedule::kPullStartThreshold))
    return;
  loop_.walls_held = true;
  if (sides_by_stress_) {
    const std::array<double, 2> held = soil_.box().hold_side_stresses();
    std::cout << "pull started at t = " << time << " s: side walls now hold " << held[0] << " Pa (y-) and "
              << held[1] << " Pa (y+)" << std::endl;
  }
  if (front_by_stress_) {
    std::cout << "pull started at t = " << time << " s: the front wall now holds " << soil_.box().hold_front_stress()
              << " Pa" << std::endl;
  }
}

void PulloutSoilRun::record(double time) {
  if (!writes()) return;  // every number below is the whole run's on every rank
  TriangleSurface& interface = soil_.interface();
  const Vec3 f = interface.total_force();
  // The sum of the contact normal forces on the pipe: |force_x| / normal_force_sum is
  // the friction coefficient the interface mobilises (tan 40 deg = 0.84 at full slip).
  const double normal_sum = interface.normal_force_sum();
  BoxScene& box = soil_.box();
  const std::array<double, 2> sides = box.side_stresses();
  series_->record({time, f.x(), f.y(), f.z(), double(interface.n_contacts()), normal_sum, box.top_stress(), sides[0],
                  sides[1], box.front_stress(), double(interface.tunnelled_in_run()), loop_.leading_end_displacement,
                  soil_.simulation().largest_overlap_seen().overlap.ratio});
  if (energy_series_) {
    std::vector<double> row{time};
    for (const double v : energy_row(soil_.simulation())) row.push_back(v);
    row.push_back(interface.work_on_particles());
    energy_series_->record(row);
  }
}

void PulloutSoilRun::after_step(std::uint64_t n, double time, const double* positions, std::uint64_t n_steps) {
  loop_.leading_end_displacement = leading_end_.displacement(positions);
  hold_walls_at_pull_start(time);
  if (const std::string reason = snapshot_schedule_.after_step(loop_.leading_end_displacement);
      snapshots_on_ && !reason.empty())
    snapshot(reason);
  if (n % loop_.record_every == 0 || n + 1 == n_steps) record(time);
}

void PulloutSoilRun::finish() {
  if (series_) series_->close();
  if (energy_series_) energy_series_->close();
  if (snapshots_on_) {
    snapshot("end");
    if (writes()) soil_stress_.write(results_ / "dem_summary.json", results_ / "dem_interface.h5");
  }
  save_state(soil_.simulation(), results_ / "dem_state.h5");  // collective when distributed
}

}  // namespace fdcosim::dem
