#include "fdcosim/dem/scenes/triaxial_scene.hpp"

#include "fdcosim/dem/engine/contact_law.hpp"
#include "fdcosim/dem/engine/material.hpp"
#include "fdcosim/dem/scenes/box_scene.hpp"
#include "fdcosim/dem/scenes/packing.hpp"
#include "fdcosim/dem/engine/simulation.hpp"
#include "fdcosim/dem/scenes/triaxial_cell.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fdcosim::dem {
namespace {

constexpr double pi = 3.14159265358979323846;
double radians(double degrees) { return degrees * pi / 180.0; }

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string format(const char* pattern, double a, double b = 0, double c = 0, double d = 0, double e = 0) {
  char text[256];
  std::snprintf(text, sizeof text, pattern, a, b, c, d, e);
  return text;
}

/// Width of a cell of the given aspect ratio that `n_particles` spheres of
/// the sieve curve fill at `porosity`: one draw measures the mean particle
/// volume of the curve.
double cell_width_for(const ParticleSizeDistribution& psd, std::int64_t n_particles, double porosity,
                      double aspect_ratio, std::uint64_t seed) {
  const double d50 = psd.diameter_at_fraction(0.5);
  const double trial_volume = static_cast<double>(n_particles) * pi / 6.0 * d50 * d50 * d50;
  const std::size_t n_trial = psd.sample_diameters(trial_volume, seed).size();
  const double solid = trial_volume * static_cast<double>(n_particles) / static_cast<double>(n_trial);
  return std::cbrt(solid / ((1.0 - porosity) * aspect_ratio));
}

PairProperties soil_pair(const SoilMicroParameters& soil, double friction_deg, bool rolling) {
  PairProperties pair;
  pair.stiffness_ratio = soil.stiffness_ratio;
  pair.friction_angle = radians(friction_deg);
  pair.rolling = rolling && soil.rolling_coefficient > 0.0;
  pair.rolling_stiffness = soil.rolling_coefficient;
  pair.rolling_limit = soil.rolling_limit;
  return pair;
}

/// The walls of the cell: frictionless (the paper's walls, §3.3), no rolling
/// resistance, rigid (K_N = 2 E r of the particle, eq. 4).
PairProperties wall_pair(const SoilMicroParameters& soil) {
  PairProperties pair;
  pair.stiffness_ratio = soil.stiffness_ratio;
  pair.friction_angle = 0.0;
  pair.rolling = false;
  pair.wall_stiffness = WallStiffness::rigid;
  return pair;
}

class TriaxialRun {
 public:
  TriaxialRun(const TriaxialSettings& settings, const TriaxialLog& log) : s_(settings), log_(log) {}

  TriaxialResult run() {
    const auto start = Clock::now();
    prepare_sample();
    expand_radii();
    compact();
    consolidate();
    shear();
    result_.wall_time = seconds_since(start);
    return std::move(result_);
  }

  PreparedTriaxialSample prepare() {
    const auto start = Clock::now();
    prepare_sample();
    expand_radii();
    compact();
    PreparedTriaxialSample sample;
    sample.packing = packing_of(simulation_->particles(), std::nullopt);
    const Vec3 lower = cell_->lower(), upper = cell_->upper();
    sample.packing.box = Box{{lower.x(), lower.y(), lower.z()}, {upper.x(), upper.y(), upper.z()}};
    sample.d50 = result_.d50;
    sample.compaction_friction_deg = result_.compaction_friction_deg;
    sample.particle_modulus = s_.soil.particle_modulus;
    sample.stages = result_.stages;
    sample.wall_time = seconds_since(start);
    return sample;
  }

  TriaxialResult run_from(const PreparedTriaxialSample& sample) {
    const auto start = Clock::now();
    result_.d50 = sample.d50;
    result_.compaction_friction_deg = sample.compaction_friction_deg;
    result_.stages = sample.stages;
    change_modulus(sample);
    consolidate();
    shear();
    result_.wall_time = seconds_since(start);
    return std::move(result_);
  }

 private:
  /// The prepared sample in the cell, at the run's particle modulus. Its
  /// contacts hold 25 kPa with the overlaps of the modulus it was prepared
  /// at; rebuilt at a stiffer one at the same positions, every force jumps by
  /// the ratio and the sample springs apart: at 3 × and 9 × the modulus the
  /// coordination number after consolidation fell from 2.03 to 1.03 and 0.61
  /// and the calibration's E stopped following the particle modulus
  /// (cases/triaxial_frs/README.md). So the modulus goes there in steps of at
  /// most `modulus_ramp`, the sample brought to rest at the confining stress
  /// after each (a force jump of 25 %, which the servo absorbs), at the
  /// test's friction and rolling resistance so that the fabric holds.
  void change_modulus(const PreparedTriaxialSample& sample) {
    constexpr double modulus_ramp = 1.25;
    const auto start = Clock::now();
    Packing packing = sample.packing;
    const double target = s_.soil.particle_modulus;
    double modulus = sample.particle_modulus > 0.0 ? sample.particle_modulus : target;
    std::int64_t steps = 0;
    int n_changes = 0;
    while (true) {
      const Box& box = *packing.box;
      build(packing, 1.0, Vec3(box.lower[0], box.lower[1], box.lower[2]), Vec3(box.upper[0], box.upper[1], box.upper[2]),
            soil_pair(s_.soil, s_.soil.friction_angle_deg, true), modulus);
      if (modulus == target) break;
      modulus = std::clamp(target, modulus / modulus_ramp, modulus * modulus_ramp);
      if (!servo_to_rest(steps, s_.max_consolidation_steps)) fail_consolidation("modulus change", steps);
      packing = packing_of(simulation_->particles(), std::nullopt);
      const Vec3 lower = cell_->lower(), upper = cell_->upper();
      packing.box = Box{{lower.x(), lower.y(), lower.z()}, {upper.x(), upper.y(), upper.z()}};
      ++n_changes;
    }
    if (n_changes > 0)
      finish_stage(format("modulus change %.0f -> %.0f MPa", sample.particle_modulus / 1e6, target / 1e6), steps, start);
  }

  void say(const std::string& line) const {
    if (log_) log_(line);
  }

  void prepare_sample() {
    const ParticleSizeDistribution psd(s_.psd);
    const double width = cell_width_for(psd, s_.n_particles, s_.initial_porosity, s_.aspect_ratio, s_.seed);
    const Vec3 upper(width, width, s_.aspect_ratio * width);
    result_.d50 = psd.diameter_at_fraction(0.5);
    // The cloud's final radii fill the cell at the loose initial porosity.
    CloudSettings cloud;
    cloud.box.upper = {upper.x(), upper.y(), upper.z()};
    cloud.porosity = s_.initial_porosity;
    cloud.radius_scale = s_.initial_size_fraction;
    cloud.seed = s_.seed;
    const Packing packing = make_cloud(psd, cloud);

    build(packing, s_.initial_size_fraction, Vec3::Zero(), upper, soil_pair(s_.soil, s_.soil.friction_angle_deg, false));
  }

  /// The simulation of `packing` (final radii, by id) at `radius_fraction` of
  /// its size in the cell [lower, upper], with the soil pair `soil_soil`.
  void build(const Packing& packing, double radius_fraction, const Vec3& lower, const Vec3& upper,
             const PairProperties& soil_soil, double particle_modulus = 0.0) {
    if (particle_modulus <= 0.0) particle_modulus = s_.soil.particle_modulus;
    MaterialTable materials;
    soil_ = materials.add(Material{"soil", particle_modulus, s_.soil.density});
    wall_ = materials.add(Material{"wall", particle_modulus, s_.soil.density});
    materials.set_pair(soil_, soil_, soil_soil);
    materials.set_pair(soil_, wall_, wall_pair(s_.soil));
    materials.set_pair(wall_, wall_, wall_pair(s_.soil));

    final_radius_ = packing.radii;
    double solid = 0.0;
    for (double r : final_radius_) solid += 4.0 / 3.0 * pi * r * r * r;
    ParticleStore particles;
    particles.reserve(packing.size());
    for (std::size_t i = 0; i < packing.size(); ++i)  // id = i
      particles.add_sphere(Vec3(packing.positions[i][0], packing.positions[i][1], packing.positions[i][2]),
                           radius_fraction * final_radius_[i], soil_, materials);

    SimulationSettings settings;
    settings.integrator.gravity = Vec3::Zero();  // a triaxial cell: the 25 kPa dwarf the self-weight
    settings.integrator.local_damping = s_.local_damping;
    settings.timestep_safety = s_.timestep_safety;
    settings.threads = s_.threads;
    simulation_ = std::make_unique<Simulation>(std::move(particles), std::move(materials), settings);
    cell_ = std::make_unique<TriaxialCell>(*simulation_, lower, upper, wall_);
    result_.n_particles = packing.size();
    result_.timestep = simulation_->timestep();
    solid_volume_ = solid;
    mean_wall_stiffness_ = 0.0;
    for (double r : final_radius_) mean_wall_stiffness_ += particle_normal_stiffness(particle_modulus, r);
    mean_wall_stiffness_ /= final_radius_.size();
    const Vec3 size = upper - lower;
    say(format("triaxial: %.0f particles, d50 = %.2f mm, cell %.1f x %.1f x %.1f mm", packing.size(),
               1e3 * result_.d50, 1e3 * size.x(), 1e3 * size.y(), 1e3 * size.z()));
  }

  double porosity() const { return 1.0 - solid_volume_ / cell_->volume(); }

  /// Porosity of the cell shrunk by the wall margin: the solid inside it is
  /// each sphere's volume less the caps cut off by the region's faces (exact
  /// for a sphere crossing one face; near an edge or a corner the caps
  /// overlap, a small excess for margins of several radii).
  double inner_porosity() const {
    if (s_.porosity_wall_margin <= 0.0) return porosity();
    const double margin = s_.porosity_wall_margin * result_.d50;
    const Vec3 lower = cell_->lower() + Vec3::Constant(margin);
    const Vec3 upper = cell_->upper() - Vec3::Constant(margin);
    if ((upper - lower).minCoeff() <= 0.0) return porosity();
    const ParticleStore& particles = simulation_->particles();
    double solid = 0.0;
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double r = particles.radius[i];
      const Vec3& x = particles.position[i];
      double volume = 4.0 / 3.0 * pi * r * r * r;
      for (int axis = 0; axis < 3 && volume > 0.0; ++axis)
        for (const double depth : {x[axis] - lower[axis], upper[axis] - x[axis]}) {
          if (depth <= -r) volume = 0.0;
          else if (depth < r) volume -= pi * (r - depth) * (r - depth) * (2.0 * r + depth) / 3.0;  // cap of height r − depth
        }
      solid += std::max(volume, 0.0);
    }
    return 1.0 - solid / (upper - lower).prod();
  }

  TriaxialSample sample(double axial_strain, double volumetric_strain) const {
    TriaxialSample out;
    out.time = simulation_->time();
    out.axial_strain = axial_strain;
    out.volumetric_strain = volumetric_strain;
    const TriaxialCell::StressBalance balance = cell_->stress_balance();
    out.wall_stress = balance.wall;
    out.contact_stress = balance.contact;
    out.unbalanced_stress = balance.unbalanced;
    out.porosity = porosity();
    out.unbalanced_force = simulation_->unbalanced_force_ratio();
    out.coordination_number = 2.0 * simulation_->n_pair_contacts() / result_.n_particles;
    return out;
  }

  void finish_stage(const std::string& name, std::int64_t steps, Clock::time_point start) {
    TriaxialStageReport report{name, steps, porosity(), cell_->axis_wall_stresses().mean(), seconds_since(start)};
    result_.stages.push_back(report);
    say("triaxial: " + name + format(": porosity %.4f, mean wall stress %.2f kPa, %.0f steps, %.1f s",
                                     report.porosity, report.mean_stress / 1e3, static_cast<double>(steps),
                                     report.wall_time));
  }

  /// Stage 2: grow the radii from the cloud to full size in the fixed cell,
  /// a little every few steps (each growth under 1e-3 r: small against the
  /// particles' spacing in the loose cell).
  void expand_radii() {
    const auto start = Clock::now();
    constexpr int steps_per_growth = 10;
    const std::int64_t n_growths = std::max<std::int64_t>(1, s_.expansion_steps / steps_per_growth);
    ParticleStore& particles = simulation_->particles();
    std::int64_t steps = 0;
    for (std::int64_t g = 1; g <= n_growths; ++g) {
      const double fraction =
          s_.initial_size_fraction + (1.0 - s_.initial_size_fraction) * static_cast<double>(g) / n_growths;
      for (std::size_t slot = 0; slot < particles.size(); ++slot) {
        particles.radius[slot] = fraction * final_radius_[particles.id[slot]];
        particles.update_mass(slot, simulation_->materials());
      }
      simulation_->particles_changed();
      // The stable step grows with the radii (dt ∝ r): keep it current.
      simulation_->set_timestep(simulation_->stable_timestep());
      simulation_->run(steps_per_growth);
      steps += steps_per_growth;
      if (g % (n_growths / 10 + 1) == 0) result_.consolidation.push_back(sample(0.0, 0.0));
    }
    result_.timestep = simulation_->timestep();
    finish_stage("radius expansion", steps, start);
  }

  /// Largest relative miss of the confining stress over the faces
  /// [0, n_faces): all six, or the four lateral ones (n_faces = 4).
  double max_wall_error(int n_faces = TriaxialCell::n_faces) const {
    double error = 0.0;
    for (int face = 0; face < n_faces; ++face)
      error = std::max(error, std::abs(cell_->wall_stress(face) / s_.confining_stress - 1.0));
    return error;
  }

  /// Speed of each platen for an engineering axial strain rate.
  double platen_speed(double strain_rate) const { return 0.5 * strain_rate * cell_->dimensions().z(); }

  /// Servo the walls to the confining stress until they hold it and the
  /// sample is at rest (checked over three successive windows, so that a
  /// passing instant does not count), or the step budget is spent. Returns
  /// whether it got there. All six walls, or (`hold_platens`) the four
  /// lateral ones with the platens held where they are; samples go to
  /// `record` (none if null).
  bool servo_to_rest(std::int64_t& steps, std::int64_t budget, bool hold_platens = false,
                     std::vector<TriaxialSample>* record = nullptr) {
    const StressServoSettings servo{s_.confining_stress, s_.servo_gain,
                                    s_.servo_speed_factor * platen_speed(s_.preparation_strain_rate)};
    const int n_servo = hold_platens ? TriaxialCell::z_min : TriaxialCell::n_faces;
    for (int face = n_servo; face < TriaxialCell::n_faces; ++face) cell_->drive(face, 0.0);
    constexpr int check_every = 200;
    int n_good_checks = 0;
    const std::int64_t end = steps + budget;
    while (steps < end) {
      for (int face = 0; face < n_servo; ++face)
        cell_->servo(face, servo, mean_wall_stiffness_, s_.servo_integral_time, s_.servo_follow_boundary);
      simulation_->step();
      if (++steps % check_every != 0) continue;
      const bool good = max_wall_error(n_servo) < s_.consolidation_tolerance &&
                        simulation_->unbalanced_force_ratio() < s_.rest_unbalanced_force;
      n_good_checks = good ? n_good_checks + 1 : 0;
      if (record != nullptr && steps % (10 * check_every) == 0) record->push_back(sample(0.0, 0.0));
      if (n_good_checks >= 3) break;
    }
    for (int face = 0; face < TriaxialCell::n_faces; ++face) cell_->drive(face, 0.0);
    return n_good_checks >= 3;
  }

  [[noreturn]] void fail_consolidation(const std::string& stage, std::int64_t steps) const {
    throw std::runtime_error("triaxial: " + stage +
                             format(" did not reach rest at the confining stress in %.0f steps (wall "
                                    "error %.3f, unbalanced force %.3f); raise "
                                    "dem.triaxial.max_consolidation_steps",
                                    static_cast<double>(steps), max_wall_error(),
                                    simulation_->unbalanced_force_ratio()));
  }

  /// Stage 3: compaction to the target porosity by lowering the micro
  /// friction (YADE's triaxial procedure): the walls hold the confining
  /// stress; a sample at rest looser than the target is given a lower
  /// friction and rearranges into a denser state. The first round is at
  /// `compaction_friction` with the rolling resistance on if
  /// `compaction_rolling` (a looser start than the test's sliding friction
  /// alone), so that the sample approaches the target from above and the
  /// criterion binds for every sample size: a first round that already lands
  /// below the target leaves the porosity to the sample, not to the criterion.
  /// Porosity only ever decreases, so each next friction is the secant
  /// estimate (in ln μ) of the friction that lands at `target + tolerance / 2` (a
  /// little above the target, so that the scatter of the estimate seldom
  /// overshoots below `target − tolerance`). The slope steepens as μ falls
  /// (the secant of the last two rounds underestimates the next step's
  /// densification by up to 60 %), so a round plans half the remaining
  /// densification, but not less than one tolerance, and the friction moves
  /// by a factor within [friction_reduction², 0.98], within [0.95, 0.98]
  /// once the porosity is within three tolerances of the aim.
  void compact() {
    const auto start = Clock::now();
    double friction = s_.compaction_friction_deg > 0.0 ? s_.compaction_friction_deg : s_.soil.friction_angle_deg;
    const double aim = s_.porosity + 0.5 * s_.porosity_tolerance;
    std::int64_t steps = 0;
    double previous_friction = 0.0, previous_porosity = 0.0;
    int round = 0;
    double n_inner = 0.0;
    while (true) {
      simulation_->materials().set_pair(soil_, soil_, soil_pair(s_.soil, friction, s_.compaction_rolling));
      if (!servo_to_rest(steps, s_.max_consolidation_steps, false, &result_.consolidation))
        fail_consolidation("compaction", steps);
      n_inner = inner_porosity();
      ++round;
      say(format("triaxial: compaction at micro friction %.2f deg: porosity %.4f (interior %.4f)", friction,
                 porosity(), n_inner));
      if (n_inner <= s_.porosity + s_.porosity_tolerance || friction < 0.01) break;
      double next = friction * s_.friction_reduction;
      if (round > 1 && previous_porosity - n_inner > 1e-4) {
        // dn/d(ln μ) from the last two rounds (n falls with μ; nearer linear
        // in ln μ than in μ, which steepens at low friction)
        const double slope = (previous_porosity - n_inner) / std::log(previous_friction / friction);
        const double excess = n_inner - aim;
        const double planned = std::min(excess, std::max(0.5 * excess, s_.porosity_tolerance));
        next = friction * std::exp(-planned / slope);
      }
      // Near the target, small steps: the densification comes in avalanches
      // (up to 0.013 in one round at 3000 particles), which a large step
      // triggers in full.
      const double smallest_factor =
          n_inner - aim > 3.0 * s_.porosity_tolerance ? s_.friction_reduction * s_.friction_reduction : 0.95;
      next = std::clamp(next, smallest_factor * friction, 0.98 * friction);
      previous_friction = friction;
      previous_porosity = n_inner;
      friction = next;
    }
    result_.compaction_friction_deg = friction;
    result_.compaction_rounds = round;
    if (n_inner < s_.porosity - s_.porosity_tolerance)
      say(format("triaxial: warning: compaction landed at interior porosity %.4f, below the target %.3f - %.3f",
                 n_inner, s_.porosity, s_.porosity_tolerance) +
          (round == 1 ? " in its first round (start looser: raise compaction_friction)" : ""));
    finish_stage("compaction", steps, start);
  }

  /// Stage 4: restore the test's friction and rolling resistance and let the
  /// servo hold the confining stress until the sample is at rest again.
  void consolidate() {
    const auto start = Clock::now();
    simulation_->materials().set_pair(soil_, soil_, soil_pair(s_.soil, s_.soil.friction_angle_deg, true));
    std::int64_t steps = 0;
    const bool reached = servo_to_rest(steps, s_.max_consolidation_steps, false, &result_.consolidation);
    result_.isotropic_error = max_wall_error();
    result_.initial_porosity = porosity();
    result_.initial_inner_porosity = inner_porosity();
    result_.consolidation.push_back(sample(0.0, 0.0));
    finish_stage("isotropic consolidation", steps, start);
    if (!reached) fail_consolidation("isotropic consolidation", steps);
  }

  /// Stage 5: strain-controlled axial compression at constant lateral stress.
  void shear() {
    const auto start = Clock::now();
    const double height0 = cell_->dimensions().z();
    const double volume0 = cell_->volume();
    result_.initial_cell_size = cell_->dimensions();
    const double speed = platen_speed(s_.axial_strain_rate);
    // The cap is not lowered for a slower shear: the walls follow slip
    // events, whose speed is the sample's, not the platens' (at half the rate
    // a cap of 4 × the platen speed let σ3 miss by 3 %).
    const double cap_speed = platen_speed(std::max(s_.axial_strain_rate, s_.preparation_strain_rate));
    StressServoSettings servo{s_.confining_stress, s_.servo_gain, s_.servo_speed_factor * cap_speed};
    double next_record = 0.0, next_report = 0.1 * s_.final_axial_strain;
    std::int64_t steps = 0;
    double axial_strain = 0.0;
    while (axial_strain < s_.final_axial_strain) {
      cell_->drive(TriaxialCell::z_min, speed);
      cell_->drive(TriaxialCell::z_max, speed);
      for (int face = TriaxialCell::x_min; face <= TriaxialCell::y_max; ++face)
        cell_->servo(face, servo, mean_wall_stiffness_, s_.servo_integral_time, s_.servo_follow_boundary);
      simulation_->step();
      ++steps;
      axial_strain = 1.0 - cell_->dimensions().z() / height0;
      if (axial_strain >= next_record || axial_strain >= s_.final_axial_strain) {
        const double volumetric_strain = 1.0 - cell_->volume() / volume0;
        result_.shear.push_back(sample(axial_strain, volumetric_strain));
        next_record += s_.record_strain_interval;
      }
      if (axial_strain >= next_report) {
        const TriaxialSample& last = result_.shear.back();
        say(format("triaxial: shear eps_a = %.1f %%, q = %.1f kPa, eps_v = %.2f %%", 100 * axial_strain,
                   (last.wall_stress.tail<2>().mean() - last.wall_stress.head<4>().mean()) / 1e3,
                   100 * last.volumetric_strain));
        next_report += 0.1 * s_.final_axial_strain;
      }
    }
    finish_stage("drained compression", steps, start);
    collect_curves();
    if (s_.rest_after_shear) rest_after_shear(height0, volume0);
  }

  /// After the compression: the platens held, the lateral walls still at the
  /// confining stress, until the sample is at rest. The only state in which
  /// the wall stresses must equal the contacts' Love–Weber stress (no
  /// unbalanced forces, TriaxialCell::StressBalance), here with the sheared
  /// sample's anisotropic stress (σ1/σ3 of about 4), which the isotropic
  /// state at the end of consolidation cannot test.
  void rest_after_shear(double height0, double volume0) {
    const auto start = Clock::now();
    std::int64_t steps = 0;
    result_.rest_reached = servo_to_rest(steps, s_.max_consolidation_steps, true);
    const double strain = 1.0 - cell_->dimensions().z() / height0;
    result_.rest = sample(strain, 1.0 - cell_->volume() / volume0);
    finish_stage("rest after compression", steps, start);
    if (!result_.rest_reached)
      say(format("triaxial: warning: the sample did not come to rest after the compression in %.0f steps "
                 "(unbalanced force %.3f)",
                 static_cast<double>(steps), simulation_->unbalanced_force_ratio()));
  }

  void collect_curves() {
    TriaxialCurves& c = result_.curves;
    for (const TriaxialSample& x : result_.shear) {
      c.axial_strain.push_back(x.axial_strain);
      c.volumetric_strain.push_back(x.volumetric_strain);
      c.axial_stress.push_back(x.wall_stress.tail<2>().mean());
      c.lateral_stress.push_back(x.wall_stress.head<4>().mean());
      if (x.axial_strain <= 1e-3) continue;
      result_.lateral_stress_error = std::max(result_.lateral_stress_error,
                                              std::abs(c.lateral_stress.back() / s_.confining_stress - 1.0));
      for (int face = 0; face < 4; ++face)
        result_.lateral_wall_error =
            std::max(result_.lateral_wall_error, std::abs(x.wall_stress[face] / s_.confining_stress - 1.0));
    }
    result_.properties = extract_macro_properties(c);
  }

  const TriaxialSettings& s_;
  const TriaxialLog& log_;
  TriaxialResult result_;
  std::unique_ptr<Simulation> simulation_;
  std::unique_ptr<TriaxialCell> cell_;
  std::vector<double> final_radius_;  // by particle id
  std::uint16_t soil_ = 0, wall_ = 0;
  double solid_volume_ = 0.0;
  double mean_wall_stiffness_ = 0.0;
};

}  // namespace

std::vector<ParticleSizeDistribution::Row> fraser_river_sand_scaled_psd() {
  return {{0.0035, 0.0}, {0.0045, 10.0}, {0.0060, 30.0}, {0.0075, 50.0},
          {0.0085, 65.0}, {0.0100, 85.0}, {0.0125, 100.0}};
}

TriaxialResult run_triaxial(const TriaxialSettings& settings, const TriaxialLog& log) {
  return TriaxialRun(settings, log).run();
}

PreparedTriaxialSample prepare_triaxial_sample(const TriaxialSettings& settings, const TriaxialLog& log) {
  return TriaxialRun(settings, log).prepare();
}

TriaxialResult run_triaxial_on(const PreparedTriaxialSample& sample, const TriaxialSettings& settings,
                               const TriaxialLog& log) {
  if (!sample.packing.box) throw std::invalid_argument("triaxial: a prepared sample needs its cell");
  return TriaxialRun(settings, log).run_from(sample);
}

}  // namespace fdcosim::dem
