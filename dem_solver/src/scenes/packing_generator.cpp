#include "fdcosim/dem/scenes/packing_generator.hpp"

#include "fdcosim/dem/engine/communicator.hpp"
#include "fdcosim/dem/engine/stress_measure.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdcosim::dem {

namespace {

// Number of radius increments of the growth stage: each is a small fraction
// of the skin, so no contact is missed between two neighbour-list rebuilds.
constexpr int kGrowthIncrements = 50;

// YADE's unbalanced force with the weight included: mean |Σ contact forces +
// m g| over the free particles over the mean contact force. (The weight must
// be in: a bed at rest under gravity carries it through its contacts, so the
// contact forces alone never balance.)
// Distributed: own grains, each contact once (a ghost's with weight ½), the
// sums over the ranks (collective).
double unbalanced_ratio(const Simulation& simulation) {
  const ParticleStore& p = simulation.particles();
  const Vec3 gravity = simulation.settings().integrator.gravity;
  double sums[4] = {0.0, 0.0, 0.0, 0.0};  // contact forces, contacts, net forces, free grains
  simulation.for_each_pair_contact([&](const PairContact& c) {
    sums[0] += c.weight * std::sqrt(c.normal_force * c.normal_force + c.shear_force.squaredNorm());
    sums[1] += c.weight;
  });
  for (std::size_t i = 0; i < simulation.n_owned(); ++i) {
    if (p.inverse_mass[i] <= 0.0) continue;
    sums[2] += (p.force[i] + p.mass(i) * gravity).norm();
    sums[3] += 1.0;
  }
  if (simulation.distributed()) Communicator::world().sum(sums, 4);
  if (sums[1] == 0.0 || sums[3] == 0.0 || sums[0] == 0.0) return 1.0;
  return (sums[2] / sums[3]) / (sums[0] / sums[1]);
}

void set_soil_friction(Simulation& simulation, std::uint16_t soil, double friction_angle,
                       bool rolling) {
  PairProperties pair = simulation.materials().pair(soil, soil);
  pair.friction_angle = friction_angle;
  pair.rolling = rolling;
  simulation.materials().set_pair(soil, soil, pair);
  simulation.particles_changed();  // the kernel choice (rolling or not) is redone
}

StageReport report(const std::string& stage, Simulation& simulation, const BoxScene& scene,
                   double friction_angle, double unbalanced) {
  StageReport r;
  r.stage = stage;
  r.step = simulation.step_index();
  r.time = simulation.time();
  r.porosity = scene.porosity(simulation);
  const Eigen::Matrix3d stress = contact_stress(simulation, scene.container_volume());
  r.mean_stress = stress.trace() / 3.0;
  r.vertical_stress = stress(2, 2);
  r.top_stress = scene.top_stress();
  r.bottom_stress = scene.bottom_stress();
  r.unbalanced = unbalanced;
  r.friction_angle = friction_angle;
  if (const TriangleSurface* pipe = scene.pipe()) {
    r.pipe_settlement = -pipe->vertical_offset();
    const double soil_load = std::abs(pipe->total_force().z());
    r.pipe_unbalanced = soil_load > 0.0 ? std::abs(pipe->net_vertical_force()) / soil_load : 0.0;
  }
  return r;
}

}  // namespace

double DensificationTrace::recent_drop(double window) const {
  if (samples_.size() < 2) return 0.0;
  const Sample& last = samples_.back();
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it)
    if (last.time - it->time >= window) return it->porosity - last.porosity;
  return samples_.front().porosity - last.porosity;  // a stage shorter than the window
}

Eigen::Matrix3d contact_stress(const Simulation& simulation, double volume) {
  AverageStressAccumulator accumulator;
  // Force on 2 is F_N n + F_T (contact_law.hpp); branch 1 -> 2 is n (r1 + r2 − Δ).
  // Distributed: a contact with a ghost with weight ½ on each rank, the sums
  // over the ranks (collective).
  const ParticleStore& p = simulation.particles();
  simulation.for_each_pair_contact([&](const PairContact& c) {
    const double distance = p.radius[c.slot1] + p.radius[c.slot2] - c.overlap;
    accumulator.add_contact(c.weight * (c.normal_force * c.normal + c.shear_force), distance * c.normal);
  });
  if (simulation.distributed()) accumulator.sum_over(Communicator::world());
  return accumulator.stress(volume);
}

double settle(Simulation& simulation, double threshold, double min_time, double max_time,
              std::int64_t check_interval) {
  return settle_until(simulation, threshold, min_time, max_time, check_interval, [](double) { return false; });
}

double settle_until(Simulation& simulation, double threshold, double min_time, double max_time,
                    std::int64_t check_interval, const std::function<bool(double)>& done) {
  const double start = simulation.time();
  double ratio = 1.0;
  while (simulation.time() - start < max_time) {
    simulation.run(check_interval);
    ratio = unbalanced_ratio(simulation);
    if (done(ratio)) break;
    if (simulation.time() - start >= min_time && ratio < threshold) break;
  }
  return ratio;
}

std::vector<StageReport> generate_packing(Simulation& simulation, BoxScene& scene,
                                          std::uint16_t soil,
                                          const std::vector<double>& final_radii,
                                          const GenerationSettings& settings,
                                          const std::function<void(const StageReport&)>& on_stage,
                                          const std::function<void(const GenerationProgress&)>& on_progress) {
  if (scene.servo_top() == nullptr) {
    throw std::invalid_argument("packing generation needs a servo-controlled top wall");
  }
  const PairProperties soil_pair = simulation.materials().pair(soil, soil);
  std::vector<StageReport> reports;
  auto record = [&](StageReport r) {
    reports.push_back(r);
    if (on_stage) on_stage(r);
  };
  // A stage's progress: its steps from `first_step`, against its budget, at
  // the porosity the caller has measured.
  auto tell = [&](const std::string& stage, std::int64_t first_step, std::int64_t budget, double porosity,
                  double unbalanced) {
    GenerationProgress p;
    p.stage = stage;
    p.stage_step = simulation.step_index() - first_step;
    p.stage_step_budget = budget;
    p.time = simulation.time();
    p.porosity = porosity;
    p.unbalanced = unbalanced;
    on_progress(p);
  };
  // A settle runs whole check intervals until max_settle_time has passed:
  // its last interval may end past it (one interval more than the quotient,
  // so that the time summed step by step cannot fall a step short of it).
  auto settle_budget = [&] {
    const auto steps = std::int64_t(settings.max_settle_time / simulation.timestep());
    const std::int64_t check = std::max<std::int64_t>(1, settings.check_interval);
    return (steps / check + 1) * check;
  };
  auto settle_now = [&](const std::string& stage, double threshold) {
    const std::int64_t first = simulation.step_index(), budget = settle_budget();
    return settle_until(simulation, threshold, settings.min_settle_time, settings.max_settle_time,
                        settings.check_interval, [&](double ratio) {
                          if (on_progress) tell(stage, first, budget, scene.porosity(simulation), ratio);
                          return false;
                        });
  };

  // 1. grow, at the deposition friction and without rolling resistance.
  double friction = settings.deposition_friction_angle;
  set_soil_friction(simulation, soil, friction, false);
  ParticleStore& particles = simulation.particles();
  std::vector<double> start_radius(final_radii.size(), 0.0);
  for (std::size_t i = 0; i < simulation.n_owned(); ++i) {
    if (particles.id[i] >= final_radii.size()) {
      throw std::invalid_argument("packing generation: no final radius for particle " +
                                  std::to_string(particles.id[i]));
    }
    start_radius[particles.id[i]] = particles.radius[i];
  }
  // distributed: every rank needs every grain's start (grains migrate)
  if (simulation.distributed())
    Communicator::world().sum(start_radius.data(), static_cast<int>(start_radius.size()));
  const auto steps_per_increment = std::max<std::int64_t>(
      1, std::int64_t(settings.growth_time / simulation.timestep() / kGrowthIncrements));
  const std::int64_t growth_start = simulation.step_index();
  for (int k = 1; k <= kGrowthIncrements; ++k) {
    const double t = double(k) / kGrowthIncrements;
    ParticleStore& store = simulation.particles();  // slots re-sorted by rebuilds
    for (std::size_t i = 0; i < store.size(); ++i) {
      const std::uint32_t id = store.id[i];
      store.radius[i] = start_radius[id] + t * (final_radii[id] - start_radius[id]);
      store.update_mass(i, simulation.materials());
    }
    simulation.particles_changed();
    simulation.run(steps_per_increment);
    if (on_progress && (k % 10 == 0 || k == kGrowthIncrements))
      tell("grow", growth_start, kGrowthIncrements * steps_per_increment, scene.porosity(simulation),
           unbalanced_ratio(simulation));
  }
  // The stable step grows with the radii (p-wave criterion, r / sqrt(E/ρ)).
  simulation.set_timestep(simulation.stable_timestep());
  // The porosity at each check of a settle, to tell a bed still densifying
  // at its friction from one that has stopped.
  DensificationTrace trace;
  auto densifying = [&](StageReport r) {
    r.porosity_drop = trace.recent_drop(settings.densification_window);
    r.still_densifying = r.unbalanced >= settings.stage_unbalanced_threshold &&
                         r.porosity_drop > settings.densification_limit;
    return r;
  };
  // Settles as settle_now does, recording the porosity at each check; stops
  // as well once the porosity is at or below `stop_at` (0: never).
  auto settle_traced = [&](const std::string& stage, double stop_at) {
    trace.clear();
    const std::int64_t first = simulation.step_index(), budget = settle_budget();
    return settle_until(simulation, settings.stage_unbalanced_threshold, settings.min_settle_time,
                        settings.max_settle_time, settings.check_interval, [&](double ratio) {
                          trace.add(simulation.time(), scene.porosity(simulation));
                          if (on_progress) tell(stage, first, budget, trace.last_porosity(), ratio);
                          return trace.last_porosity() <= stop_at;
                        });
  };
  // A cloud grown near its porosity under a surcharge reaches the target in
  // this first settle (the paper-resolution box grown at 0.44: 0.399 by its
  // end, past the tolerance): it stops there, as the rounds below do.
  const double upper = settings.target_porosity + 0.5 * settings.porosity_tolerance;
  record(densifying(report("grow", simulation, scene, friction, settle_traced("settle", upper))));

  // 2. compact: lower the friction until the porosity reaches the target.
  // A bed still densifying at the end of a round would go on densifying at
  // the friction it has: lowering the friction then overshoots the target (a
  // 348 000-grain bed went from 0.414, still compacting, to 0.394 in one
  // round). So the friction is lowered only after a round that ended with
  // the bed no longer densifying (at rest, or the porosity has stopped
  // falling), and a round stops as soon as the porosity is reached (step 3
  // then locks it in).
  for (int round = 1; round <= settings.max_compaction_rounds; ++round) {
    if (scene.porosity(simulation) <= upper) break;
    if (!reports.back().still_densifying) {
      friction = std::atan(std::tan(friction) * settings.friction_reduction);
      set_soil_friction(simulation, soil, friction, false);
    }
    const std::string stage = "compact " + std::to_string(round);
    const double ratio = settle_traced(stage, upper);
    record(densifying(report(stage, simulation, scene, friction, ratio)));
  }

  // 3. restore the soil's friction and rolling resistance, settle.
  simulation.materials().set_pair(soil, soil, soil_pair);
  simulation.particles_changed();
  record(report("restore", simulation, scene, soil_pair.friction_angle,
                settle_now("restore", settings.unbalanced_threshold)));
  return reports;
}

}  // namespace fdcosim::dem
