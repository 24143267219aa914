// A DEM simulation: particles, materials, boundaries and the time loop.
//
//   ParticleStore particles; MaterialTable materials; ...
//   Simulation sim(std::move(particles), std::move(materials), settings);
//   sim.add_boundary(std::make_unique<PlanarWall>(...));
//   sim.run(1000);
//
// One step (t → t + dt): rebuild the neighbour list if due; particle–particle
// forces (OpenMP over row ranges, see neighbour_search.hpp); boundary forces;
// leapfrog integration with gravity and local damping (integrator.hpp);
// boundaries advance. The contact kernel is chosen once per step from the
// scene's physics (rolling, twisting, energy tracking compiled in or out).
#pragma once

#include <fdcosim/dem/engine/boundary.hpp>
#include <fdcosim/dem/engine/contact_law.hpp>
#include <fdcosim/dem/engine/domain_decomposition.hpp>
#include <fdcosim/dem/engine/energy.hpp>
#include <fdcosim/dem/engine/integrator.hpp>
#include <fdcosim/dem/engine/material.hpp>
#include <fdcosim/dem/engine/neighbour_search.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace fdcosim::dem {

struct SimulationSettings {
  IntegratorSettings integrator;
  /// Step, s; 0: timestep_safety × min(p-wave step, contact step).
  double timestep = 0.0;
  double timestep_safety = 0.5;
  /// Verlet skin, m; 0: 0.1 × the smallest radius (YADE's verletDist of the bench).
  double skin = 0.0;
  bool track_energy = false;
  /// With track_energy: append an EnergySample every this many steps (0: none).
  std::int64_t energy_sample_interval = 0;
  /// OpenMP threads; 0: the OpenMP default.
  int threads = 0;
};

/// One sphere–sphere contact, for output of the contact network.
struct PairContact {
  std::uint32_t slot1, slot2;
  Vec3 normal;          ///< from 1 to 2
  double overlap;
  double normal_force;  ///< F_N ≥ 0
  Vec3 shear_force;     ///< F_T (force on 2 is F_N n − ... see contact_law.hpp)
  /// 1, or ½ for a pair with a ghost (distributed: both ranks see it), so
  /// that sums of weight × quantity over the ranks count each contact once.
  double weight = 1.0;
};

class Simulation {
 public:
  Simulation(ParticleStore particles, MaterialTable materials, const SimulationSettings& settings);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Adds a boundary. An `external` one has its geometry set from outside
  /// between prepare_step() and finish_step() (the coupled pipe surface): its
  /// contact forces are the last of the step, and the rebuild decision, taken
  /// before its new geometry is known, allows for its motion_bound().
  Boundary& add_boundary(std::unique_ptr<Boundary> boundary, bool external = false);
  std::size_t n_boundaries() const { return boundaries_.size(); }
  Boundary& boundary(std::size_t index) { return *boundaries_.at(index); }

  /// One step: prepare_step(), then finish_step().
  void step() {
    prepare_step();
    finish_step();
  }
  /// The part of a step that needs nothing from outside: the neighbour
  /// rebuild if due, the particle–particle forces and the forces of every
  /// boundary that is not external. A coupled run does it while the pipe
  /// solver computes the positions the step needs (coupler/README.md).
  void prepare_step();
  /// The rest: the external boundaries' forces, the integration to t + dt and
  /// the boundaries' advance(). Throws if an external boundary moved further
  /// since prepare_step() than its motion_bound() promised.
  void finish_step();
  void run(std::int64_t n_steps);

  double time() const { return time_; }
  std::int64_t step_index() const { return step_; }
  double timestep() const { return dt_; }
  void set_timestep(double dt);
  int threads() const { return threads_; }

  // ---- a distributed run (domain_decomposition.hpp) ----
  /// Makes the run distributed: keeps this rank's grains of the whole scene
  /// (the same on every rank when called) and from the next step exchanges
  /// ghosts and migrants at every rebuild. Every rank then calls every
  /// step and every query that says "collective" at the same point.
  void distribute(std::unique_ptr<DomainDecomposition> decomposition);
  bool distributed() const { return decomposition_ != nullptr; }
  const DomainDecomposition* decomposition() const { return decomposition_.get(); }
  /// The particles were replaced by a whole scene, the same on every rank (a
  /// state file read by all): the cuts are placed anew, each rank keeps its
  /// own grains, no contact history is carried (collective; the state's
  /// reader puts the saved ones in after the rebuild).
  void distribute_whole_scene();
  /// Own grains are slots [0, n_owned()), ghosts after (all slots when not distributed).
  std::size_t n_owned() const { return decomposition_ ? n_owned_ : particles_.size(); }
  /// Grains of the whole run (collective when distributed).
  std::uint64_t n_particles_total();
  /// The whole run's figures of the bench and the reports, each contact
  /// once (collective when distributed).
  struct ContactStatistics {
    std::uint64_t pair_contacts = 0;      ///< touching sphere–sphere pairs
    std::uint64_t boundary_contacts = 0;  ///< sphere–boundary contacts
    double mean_pair_overlap = 0.0;       ///< m
    double unbalanced_force_ratio = 1.0;  ///< as unbalanced_force_ratio()
    double largest_overlap_ratio = 0.0;
  };
  ContactStatistics contact_statistics();
  /// Bytes held by all ranks (collective when distributed).
  std::uint64_t memory_bytes_total();
  /// The whole run as one undistributed simulation on rank 0 (nullptr on the
  /// others; collective): every rank's grains in the order of their ids,
  /// their contacts' histories, the clock, the energy ledger and the
  /// monitors, without the boundaries. The outputs that read a whole scene
  /// (snapshots, the soil stress) read it, so a distributed run writes what
  /// one rank would. Not distributed: nullptr (read this simulation itself).
  std::unique_ptr<Simulation> gather_on_root();

  const ParticleStore& particles() const { return particles_; }
  /// For edits between steps (positions, radii, velocities). Call
  /// particles_changed() after moving particles or changing radii.
  ParticleStore& particles() { return particles_; }
  void particles_changed() { rebuild_requested_ = true; }

  // For restart files (state_io.hpp): the clock, an immediate neighbour
  // rebuild, and write access to the pair histories and the energy ledger.
  void set_clock(double time, std::int64_t step) {
    time_ = time;
    step_ = step;
  }
  /// The restart's rebuild. The overlap check that a rebuild in a step makes
  /// (set_overlap_limit, set_overlap_warning) is made at the next
  /// prepare_step(), as in the run that saved, which rebuilt there.
  void rebuild_now() {
    rebuild_neighbours(nullptr);
    overlap_check_pending_ = true;
  }
  PairList& pair_list() { return neighbours_.pairs(); }
  void restore_energy(const EnergyLedger& ledger) {
    energy_ = ledger;
    energy_initial_pending_ = false;
  }
  /// Removes the particles with keep[slot] == false; histories of the
  /// surviving contacts are kept.
  void remove_particles(const std::vector<char>& keep);

  const MaterialTable& materials() const { return materials_; }
  MaterialTable& materials() { return materials_; }
  const SimulationSettings& settings() const { return settings_; }
  void set_gravity(const Vec3& gravity) { settings_.integrator.gravity = gravity; }

  // ---- guards: a run that goes wrong stops with a diagnosis (docs/stability.md) ----
  /// With a limit f > 0 the step stops (std::runtime_error naming the grains)
  /// when, at a neighbour rebuild, two grains overlap by more than f times
  /// the smaller radius, or when a grain moves fast enough that meeting a
  /// rigid wall it would overlap by more than f r: ½ m v² > ½ (2 E r)(f r)²,
  /// i.e. v > f sqrt(3 / (2π)) sqrt(E / ρ) (eq. 4's K_N = 2 E r,
  /// m = 4/3 π r³ ρ). A linear contact that deep has lost its meaning: sand
  /// at 10-100 kPa overlaps by 4 σ / E ≈ 1e-4-1e-3 of the radius. 0: off
  /// (the default; the coupled and rigid-pipe pulls set 0.1).
  void set_overlap_limit(double fraction);
  double overlap_limit() const { return overlap_limit_; }
  /// With the energy bookkeeping on (track_energy, set_energy_tracking), the
  /// step stops when the grains' kinetic energy exceeds `kinetic_energy_growth_limit`
  /// times everything that could have paid for it: the energy held at the
  /// start plus the work of gravity and of the boundaries, each step's in
  /// absolute value. A stable leapfrog cannot do that (the balance closes to
  /// its discretisation error, energy.hpp); a step above the stable one, or
  /// a contact law out of its range, grows the energy of many grains at once
  /// before any one of them is fast enough for the speed guard.
  static constexpr double kinetic_energy_growth_limit = 10.0;  // as the FE's (explicit_solver.hpp)
  /// The run stops when more grains than `limit` have tunnelled through a
  /// boundary (Boundary::n_tunnelled: a grain found behind a wall or across
  /// the pipe surface, whose contact is lost). Default: no limit.
  void set_tunnelled_limit(std::size_t limit) { tunnelled_limit_ = limit; }
  /// The largest sphere–sphere overlap over the smaller radius now, and the two grain ids.
  struct LargestOverlap {
    double ratio = 0.0, overlap = 0.0;
    std::uint64_t id1 = 0, id2 = 0;
  };
  LargestOverlap largest_overlap() const;
  /// The overlap monitor (the pulls, deep burial): at every neighbour rebuild
  /// the largest overlap over the smaller radius is taken and the run's
  /// largest kept (largest_overlap_seen); the first time it passes
  /// `fraction` (below the limit that stops the run) `warn` is called once
  /// with a message naming the grains. 0: off (the default).
  void set_overlap_warning(double fraction, std::function<void(const std::string&)> warn);
  struct OverlapRecord {
    LargestOverlap overlap;
    std::int64_t step = -1;  ///< -1: never measured
    double time = 0.0;
  };
  const OverlapRecord& largest_overlap_seen() const { return largest_overlap_seen_; }
  /// What the guards and the energy bookkeeping carry from step to step
  /// besides the particles and boundaries, for restart files (state_io.hpp):
  /// a restarted run stops, warns and balances its energy as the saved one.
  struct MonitorState {
    OverlapRecord largest_overlap_seen;
    bool overlap_warned = false;
    double absolute_work = 0.0;           ///< J, the kinetic energy guard's
    bool energy_initial_pending = false;  ///< the next step adds the initial elastic energy
  };
  MonitorState monitor_state() const {
    return {largest_overlap_seen_, overlap_warned_, absolute_work_, energy_initial_pending_};
  }
  void restore_monitor_state(const MonitorState& state) {
    largest_overlap_seen_ = state.largest_overlap_seen;
    overlap_warned_ = state.overlap_warned;
    absolute_work_ = state.absolute_work;
    energy_initial_pending_ = state.energy_initial_pending;
  }
  void set_local_damping(double damping) { settings_.integrator.local_damping = damping; }

  /// Energy bookkeeping (only when settings.track_energy).
  const EnergyLedger& energy() const { return energy_; }
  /// The energy time series (settings.energy_sample_interval).
  const std::vector<EnergySample>& energy_series() const { return energy_series_; }
  /// Starts the energy bookkeeping now: the balance's initial value is the
  /// current kinetic + elastic energy, dissipation and work restart at 0.
  void reset_energy();
  /// Turns the energy bookkeeping on from now (reset_energy()) or off.
  void set_energy_tracking(bool on);

  /// Touching sphere–sphere pairs in the last step.
  std::size_t n_pair_contacts() const { return n_pair_contacts_; }
  /// Sphere–sphere plus sphere–boundary contacts.
  std::size_t n_contacts() const;
  /// Calls f(PairContact) for every touching sphere–sphere pair.
  void for_each_pair_contact(const std::function<void(const PairContact&)>& f) const;
  /// Mean overlap of the touching sphere–sphere pairs, m.
  double mean_pair_overlap() const;
  /// YADE's unbalanced force: mean |net contact force| on free particles over
  /// the mean |contact force| of the sphere–sphere contacts.
  double unbalanced_force_ratio() const;

  double p_wave_timestep() const;
  double contact_timestep() const;
  double stable_timestep() const;  ///< safety × min of the two

  const NeighbourSearch& neighbours() const { return neighbours_; }
  std::int64_t n_rebuilds() const { return neighbours_.n_rebuilds(); }
  /// Bytes held by particles, pair list with history, boundaries.
  std::size_t memory_bytes() const;

 private:
  void rebuild_neighbours(const std::vector<char>* keep);
  void rebuild_distributed(const std::vector<char>* keep);
  /// The threads' halo buffers to the new row ranges, their displacements zeroed.
  void fit_scratch_to_ranges();
  /// Distributed: the boundaries' reactions, the step's energy and the
  /// tunnelling count summed over the ranks.
  void sum_over_ranks(EnergyLedger* energy);
  bool rebuild_due() const;
  void compute_pair_forces(EnergyLedger* energy);
  template <bool Rolling, bool Twisting, bool Energy>
  void pair_force_kernel(EnergyLedger* energy);
  /// Throws, naming the grain, when the step left a grain's position,
  /// velocity or force non-finite (within the step that did it).
  void stop_on_non_finite_state() const;
  /// The guards of set_overlap_limit and set_tunnelled_limit.
  void stop_on_runaway_grain() const;
  void check_overlaps();  ///< the overlap limit and the monitor, at a rebuild
  [[noreturn]] void stop_on_deep_overlap(const LargestOverlap& largest) const;
  void monitor_overlap(const LargestOverlap& now);
  bool any_overlap_beyond_limit() const;
  void stop_on_tunnelling() const;
  void stop_on_kinetic_energy_growth() const;
  void integrate(EnergyLedger* energy);

  ParticleStore particles_;
  std::unique_ptr<DomainDecomposition> decomposition_;
  std::size_t n_owned_ = 0;
  double global_max_displacement2_ = 0.0;  // distributed: the ranks' max, after each step
  bool histories_stale_ = false;           // distributed: the next rebuild carries no history
  std::size_t tunnelled_total_ = 0;          // distributed: over the ranks, after each step
  std::vector<double> sums_;                 // scratch of sum_over_ranks
  MaterialTable materials_;
  SimulationSettings settings_;
  NeighbourSearch neighbours_;
  StepContext step_context(EnergyLedger* energy) const;

  std::vector<std::unique_ptr<Boundary>> boundaries_;
  std::vector<char> external_;  // per boundary: geometry set between prepare_step() and finish_step()
  std::vector<double> displacement_at_prepare_;  // per external boundary, at prepare_step()
  bool step_prepared_ = false;
  EnergyLedger step_energy_;
  double absolute_work_ = 0.0;  // Σ |work of gravity and boundaries| per step since reset_energy()
  double dt_ = 0.0;
  double time_ = 0.0;
  std::int64_t step_ = 0;
  int threads_ = 1;
  bool rebuild_requested_ = true;
  bool rolling_ = false, twisting_ = false;
  std::size_t n_pair_contacts_ = 0;
  EnergyLedger energy_;
  std::vector<EnergySample> energy_series_;
  // per-thread scratch: halo force/torque buffers and energy partial sums
  struct ThreadScratch {
    std::vector<Vec3> halo_force, halo_torque;
    EnergyLedger energy;
    std::size_t n_contacts = 0;
    double max_displacement2 = 0.0;  ///< since the last rebuild, this range
    double max_speed2 = 0.0;         ///< after the last step, this range
  };
  double overlap_limit_ = 0.0;
  double overlap_warning_ = 0.0;
  bool overlap_warned_ = false;
  std::function<void(const std::string&)> overlap_warn_;
  OverlapRecord largest_overlap_seen_;
  bool overlap_check_pending_ = false;  // rebuild_now() rebuilt without it
  double runaway_speed2_ = std::numeric_limits<double>::infinity();  // from overlap_limit_ and the materials
  std::size_t tunnelled_limit_ = std::numeric_limits<std::size_t>::max();
  std::vector<ThreadScratch> scratch_;
  bool energy_initial_pending_ = false;
  // per material: 2E (eq. 4); per material pair: properties and tan μ, for the kernel
  std::vector<double> two_young_;
  std::vector<PairProperties> pair_table_;
  std::vector<double> tan_table_;
};

}  // namespace fdcosim::dem
