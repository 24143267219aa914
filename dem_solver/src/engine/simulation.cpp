#include <fdcosim/dem/engine/simulation.hpp>

#include "pair_lanes.hpp"
#include "prefetch.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <sstream>
#include <stdexcept>

#ifdef FDCOSIM_HAVE_OPENMP
#include <omp.h>
#endif

namespace fdcosim::dem {

namespace {

int thread_id() {
#ifdef FDCOSIM_HAVE_OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
int team_size() {
#ifdef FDCOSIM_HAVE_OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}
int default_threads() {
#ifdef FDCOSIM_HAVE_OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

double default_skin(const ParticleStore& particles) {
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : particles.radius) r_min = std::min(r_min, r);
  return std::isfinite(r_min) ? 0.1 * r_min : 1e-3;
}

}  // namespace

Simulation::Simulation(ParticleStore particles, MaterialTable materials,
                       const SimulationSettings& settings)
    : particles_(std::move(particles)),
      materials_(std::move(materials)),
      settings_(settings),
      neighbours_(settings.skin > 0.0 ? settings.skin : default_skin(particles_)) {
  threads_ = settings.threads > 0 ? settings.threads : default_threads();
  if (materials_.size() == 0) throw std::invalid_argument("Simulation: no materials");
  for (std::uint16_t m : particles_.material)
    if (m >= materials_.size()) throw std::invalid_argument("Simulation: unknown material index");
  scratch_.resize(static_cast<std::size_t>(threads_));
  dt_ = settings.timestep > 0.0 ? settings.timestep : stable_timestep();
  if (!(dt_ > 0.0) || !std::isfinite(dt_))
    throw std::invalid_argument("Simulation: no valid timestep (no particles and none given)");
  if (settings_.track_energy) reset_energy();
}

Simulation::~Simulation() = default;

Boundary& Simulation::add_boundary(std::unique_ptr<Boundary> boundary, bool external) {
  if (step_prepared_) throw std::logic_error("Simulation::add_boundary between prepare_step() and finish_step()");
  boundaries_.push_back(std::move(boundary));
  external_.push_back(external ? 1 : 0);
  rebuild_requested_ = true;
  return *boundaries_.back();
}

void Simulation::set_timestep(double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("Simulation::set_timestep: dt must be > 0");
  dt_ = dt;
}

// Distributed: the least over the ranks (collective), so that every rank
// takes and announces the same step.
double Simulation::p_wave_timestep() const {
  const double dt = dem::p_wave_timestep(particles_, materials_);
  return decomposition_ ? -decomposition_->communicator().max(-dt) : dt;
}
double Simulation::contact_timestep() const {
  const double dt = dem::contact_timestep(particles_, materials_);
  return decomposition_ ? -decomposition_->communicator().max(-dt) : dt;
}
double Simulation::stable_timestep() const {
  return settings_.timestep_safety * std::min(p_wave_timestep(), contact_timestep());
}

bool Simulation::rebuild_due() const {
  if (rebuild_requested_) return true;
  const double half_skin = 0.5 * neighbours_.skin();
  for (std::size_t k = 0; k < boundaries_.size(); ++k) {
    // An external boundary's next position is not known yet: its motion in
    // the coming step is counted ahead, with 5 % of skin/2 to spare for the
    // change of its velocity over the step.
    const double ahead = external_[k] ? boundaries_[k]->motion_bound(dt_) + 0.05 * half_skin : 0.0;
    if (boundaries_[k]->displacement_since_rebuild() + ahead > half_skin) return true;
  }
  if (neighbours_.list_stale(particles_)) return true;
  // distributed: the ranks' largest, agreed after the last step, so that
  // every rank rebuilds (and exchanges) at the same step
  double max2 = global_max_displacement2_;
  if (!decomposition_)
    for (const auto& s : scratch_) max2 = std::max(max2, s.max_displacement2);
  return max2 > 0.25 * neighbours_.skin() * neighbours_.skin();
}

void Simulation::rebuild_neighbours(const std::vector<char>* keep) {
  if (decomposition_) {
    rebuild_distributed(keep);
    return;
  }
  neighbours_.rebuild(particles_, threads_, keep);
  rebuild_requested_ = false;
  fit_scratch_to_ranges();
  const RebuildContext context{particles_, neighbours_.grid(), neighbours_.new_slot_of_old(),
                               neighbours_.skin(), neighbours_.max_radius()};
  for (auto& b : boundaries_) b->on_rebuild(context);
}

void Simulation::distribute(std::unique_ptr<DomainDecomposition> decomposition) {
  if (step_ != 0 || neighbours_.n_rebuilds() != 0 || step_prepared_)
    throw std::logic_error("Simulation::distribute: only before the first step");
  if (!decomposition) throw std::invalid_argument("Simulation::distribute: no decomposition");
  double r_max = 0.0;
  for (double r : particles_.radius) r_max = std::max(r_max, r);
  decomposition->distribute(particles_, 2.0 * r_max + neighbours_.skin());
  decomposition_ = std::move(decomposition);
  n_owned_ = particles_.size();
  rebuild_requested_ = true;
  global_max_displacement2_ = 0.0;
}

void Simulation::distribute_whole_scene() {
  if (!decomposition_) throw std::logic_error("Simulation::distribute_whole_scene: not distributed");
  double r_max = 0.0;
  for (double r : particles_.radius) r_max = std::max(r_max, r);
  decomposition_->distribute(particles_, 2.0 * r_max + neighbours_.skin());
  n_owned_ = particles_.size();
  histories_stale_ = true;
  rebuild_requested_ = true;
  global_max_displacement2_ = 0.0;
}

// The distributed rebuild: the contacts' histories by grain id, the
// exchange (migrants with their histories, new ghosts), the re-sort, the
// boundaries' candidates with the histories that came along.
void Simulation::rebuild_distributed(const std::vector<char>* keep) {
  const std::size_t n_own = n_owned_;
  std::vector<IdPairHistory> pair_history;
  const PairList& pairs = neighbours_.pairs();
  if (!histories_stale_ && pairs.row_start.size() == particles_.size() + 1) {
    for (std::uint32_t i = 0; i < n_own; ++i) {
      if (keep != nullptr && !(*keep)[i]) continue;
      for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k) {
        const ContactHistory& h = pairs.history[k];
        if (!h.active()) continue;
        const std::uint32_t j = pairs.partner[k];
        if (keep != nullptr && j < n_own && !(*keep)[j]) continue;
        const std::uint32_t a = particles_.id[i], b = particles_.id[j];
        if (a < b)
          pair_history.push_back({a, b, h});
        else
          pair_history.push_back({b, a, h.reversed()});
      }
    }
  }
  std::vector<std::vector<BoundaryHistoryEntry>> boundary_history(boundaries_.size());
  if (!histories_stale_)
    for (std::size_t b = 0; b < boundaries_.size(); ++b) boundaries_[b]->collect_history(boundary_history[b]);
  double r_max = 0.0;
  for (std::size_t i = 0; i < n_own; ++i) r_max = std::max(r_max, particles_.radius[i]);
  r_max = decomposition_->communicator().max(r_max);
  DomainDecomposition::Redistribution exchanged = decomposition_->redistribute(
      particles_, n_own, keep, std::move(pair_history), boundary_history, 2.0 * r_max + neighbours_.skin());
  n_owned_ = exchanged.n_owned;
  neighbours_.rebuild_distributed(particles_, threads_, n_owned_, exchanged.pair_history);
  const std::vector<std::uint32_t>& sorted = neighbours_.new_slot_of_old();
  decomposition_->renumber(sorted);
  rebuild_requested_ = false;
  fit_scratch_to_ranges();
  global_max_displacement2_ = 0.0;
  // old slot -> slot after the exchange -> slot after the sort
  std::vector<std::uint32_t> new_slot_of_old(exchanged.slot_of_old.size(), kRemovedSlot);
  for (std::size_t k = 0; k < new_slot_of_old.size(); ++k)
    if (!histories_stale_ && exchanged.slot_of_old[k] != kRemovedSlot) new_slot_of_old[k] = sorted[exchanged.slot_of_old[k]];
  histories_stale_ = false;
  for (std::size_t b = 0; b < boundaries_.size(); ++b) {
    std::vector<BoundaryHistoryEntry>& arrived = exchanged.arrived[b];
    for (auto& entry : arrived) entry.slot = sorted[entry.slot];
    std::sort(arrived.begin(), arrived.end(), [](const BoundaryHistoryEntry& x, const BoundaryHistoryEntry& y) {
      return x.slot != y.slot ? x.slot < y.slot : x.feature < y.feature;
    });
    const RebuildContext context{particles_, neighbours_.grid(), new_slot_of_old, neighbours_.skin(),
                                 neighbours_.max_radius(), n_owned_, &arrived};
    boundaries_[b]->on_rebuild(context);
  }
}

void Simulation::sum_over_ranks(EnergyLedger* energy) {
  sums_.clear();
  for (const auto& b : boundaries_) b->pack_sums(sums_);
  std::size_t tunnelled = 0;
  for (const auto& b : boundaries_) tunnelled += b->n_tunnelled();
  sums_.push_back(static_cast<double>(tunnelled));
  if (energy != nullptr)
    sums_.insert(sums_.end(), {energy->kinetic_translational, energy->kinetic_rotational, energy->elastic_normal,
                               energy->elastic_tangential, energy->elastic_rolling, energy->friction_dissipated,
                               energy->rolling_dissipated, energy->damping_dissipated, energy->gravity_work,
                               energy->boundary_work});
  decomposition_->communicator().sum(sums_.data(), static_cast<int>(sums_.size()));
  const double* cursor = sums_.data();
  for (auto& b : boundaries_) b->unpack_sums(cursor);
  tunnelled_total_ = static_cast<std::size_t>(*cursor++ + 0.5);
  if (energy != nullptr) {
    for (double* field : {&energy->kinetic_translational, &energy->kinetic_rotational, &energy->elastic_normal,
                          &energy->elastic_tangential, &energy->elastic_rolling, &energy->friction_dissipated,
                          &energy->rolling_dissipated, &energy->damping_dissipated, &energy->gravity_work,
                          &energy->boundary_work})
      *field = *cursor++;
  }
}

std::uint64_t Simulation::n_particles_total() {
  const std::uint64_t mine = n_owned();
  return decomposition_ ? decomposition_->communicator().sum(mine) : mine;
}

Simulation::ContactStatistics Simulation::contact_statistics() {
  // each contact once: a pair with a ghost is seen by two ranks, weight ½
  double pair_contacts = 0.0, overlap_sum = 0.0, contact_force_sum = 0.0, largest = 0.0;
  for_each_pair_contact([&](const PairContact& c) {
    pair_contacts += c.weight;
    overlap_sum += c.weight * c.overlap;
    contact_force_sum += c.weight * std::sqrt(c.normal_force * c.normal_force + c.shear_force.squaredNorm());
    largest = std::max(largest, c.overlap / std::min(particles_.radius[c.slot1], particles_.radius[c.slot2]));
  });
  double net_sum = 0.0, n_free = 0.0;
  for (std::size_t i = 0; i < n_owned(); ++i) {
    if (particles_.inverse_mass[i] <= 0.0) continue;
    net_sum += particles_.force[i].norm();
    n_free += 1.0;
  }
  double boundary_contacts = 0.0;  // already the whole run's when distributed (unpack_sums)
  for (const auto& b : boundaries_) boundary_contacts += static_cast<double>(b->n_contacts());
  double sums[5] = {pair_contacts, overlap_sum, contact_force_sum, net_sum, n_free};
  if (decomposition_) {
    decomposition_->communicator().sum(sums, 5);
    largest = decomposition_->communicator().max(largest);
  }
  ContactStatistics out;
  out.pair_contacts = static_cast<std::uint64_t>(sums[0] + 0.25);
  out.boundary_contacts = static_cast<std::uint64_t>(boundary_contacts + 0.5);
  out.mean_pair_overlap = sums[0] > 0.0 ? sums[1] / sums[0] : 0.0;
  out.unbalanced_force_ratio =
      (sums[0] > 0.0 && sums[4] > 0.0 && sums[2] > 0.0) ? (sums[3] / sums[4]) / (sums[2] / sums[0]) : 1.0;
  out.largest_overlap_ratio = largest;
  return out;
}

std::unique_ptr<Simulation> Simulation::gather_on_root() {
  if (!decomposition_) return nullptr;
  Communicator& comm = decomposition_->communicator();
  std::vector<char> mine;
  const std::uint64_t n_own = n_owned_;
  mine.resize(sizeof n_own);
  std::memcpy(mine.data(), &n_own, sizeof n_own);
  for (std::size_t i = 0; i < n_owned_; ++i) DomainDecomposition::pack_grain(mine, particles_, i);
  // the contacts once: a pair with a ghost from the rank of its lower id
  const PairList& pairs = neighbours_.pairs();
  std::vector<IdPairHistory> histories;
  if (pairs.row_start.size() == particles_.size() + 1)
    for (std::uint32_t i = 0; i < n_owned_; ++i)
      for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k) {
        const std::uint32_t j = pairs.partner[k], a = particles_.id[i], b = particles_.id[j];
        if (!pairs.history[k].active() || (j >= n_owned_ && b < a)) continue;
        histories.push_back(a < b ? IdPairHistory{a, b, pairs.history[k]} : IdPairHistory{b, a, pairs.history[k].reversed()});
      }
  const std::size_t at = mine.size();
  mine.resize(at + histories.size() * sizeof(IdPairHistory));
  if (!histories.empty()) std::memcpy(static_cast<void*>(mine.data() + at), histories.data(), histories.size() * sizeof(IdPairHistory));
  const std::vector<std::vector<char>> parts = comm.gather(mine, 0);
  if (comm.rank() != 0) return nullptr;
  ParticleStore gathered;
  std::vector<IdPairHistory> all_histories;
  for (const auto& part : parts) {
    std::uint64_t count = 0;
    std::memcpy(&count, part.data(), sizeof count);
    const std::size_t end = DomainDecomposition::unpack_grains(part, sizeof count, count, gathered);
    const std::size_t n_histories = (part.size() - end) / sizeof(IdPairHistory);
    const std::size_t first = all_histories.size();
    all_histories.resize(first + n_histories);
    if (n_histories > 0)
      std::memcpy(static_cast<void*>(all_histories.data() + first), part.data() + end, n_histories * sizeof(IdPairHistory));
  }
  // by id: the same order whatever the rank count
  std::vector<std::uint32_t> by_id(gathered.size());
  for (std::uint32_t i = 0; i < by_id.size(); ++i) by_id[i] = i;
  std::sort(by_id.begin(), by_id.end(), [&](std::uint32_t x, std::uint32_t y) { return gathered.id[x] < gathered.id[y]; });
  gathered.permute(by_id);
  SimulationSettings settings = settings_;
  settings.timestep = dt_;
  settings.threads = threads_;
  settings.skin = neighbours_.skin();
  auto copy = std::make_unique<Simulation>(std::move(gathered), materials_, settings);
  copy->set_clock(time_, step_);
  copy->rebuild_now();
  std::unordered_map<std::uint64_t, const ContactHistory*> history_of;
  for (const auto& h : all_histories) history_of[(std::uint64_t(h.id_a) << 32) | h.id_b] = &h.history;
  PairList& list = copy->pair_list();
  const ParticleStore& p = copy->particles();
  for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const std::uint32_t a = p.id[i], b = p.id[list.partner[k]];
      const auto it = history_of.find(a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a);
      if (it == history_of.end()) continue;
      list.history[k] = a < b ? *it->second : it->second->reversed();
      list.touching[k] = 1;
    }
  copy->restore_energy(energy_);
  copy->restore_monitor_state(monitor_state());
  return copy;
}

std::uint64_t Simulation::memory_bytes_total() {
  const std::uint64_t mine = memory_bytes();
  return decomposition_ ? decomposition_->communicator().sum(mine) : mine;
}

void Simulation::fit_scratch_to_ranges() {
  const auto& ranges = neighbours_.row_ranges();
  for (std::size_t t = 0; t < ranges.size(); ++t) {
    scratch_[t].max_displacement2 = 0.0;
    const std::size_t halo = ranges[t].halo_end - ranges[t].end;
    scratch_[t].halo_force.resize(halo);
    scratch_[t].halo_torque.resize(halo);
  }
}

void Simulation::remove_particles(const std::vector<char>& keep) {
  if (keep.size() != particles_.size())
    throw std::invalid_argument("Simulation::remove_particles: one flag per particle expected");
  rebuild_neighbours(&keep);
}

void Simulation::run(std::int64_t n_steps) {
  for (std::int64_t s = 0; s < n_steps; ++s) step();
}

void Simulation::reset_energy() {
  energy_ = EnergyLedger{};
  absolute_work_ = 0.0;
  double kinetic = 0.0;
  for (std::size_t i = 0; i < n_owned(); ++i)
    kinetic += 0.5 * particles_.mass(i) * particles_.velocity[i].squaredNorm() +
               0.5 * particles_.inertia(i) * particles_.angular_velocity[i].squaredNorm();
  if (decomposition_) kinetic = decomposition_->communicator().sum(kinetic);  // collective
  energy_.initial = kinetic;  // the elastic part is added by the next step's force pass
  energy_initial_pending_ = true;
}

void Simulation::set_energy_tracking(bool on) {
  if (step_prepared_) throw std::logic_error("Simulation::set_energy_tracking between prepare_step and finish_step");
  settings_.track_energy = on;
  if (on) reset_energy();
}

StepContext Simulation::step_context(EnergyLedger* energy) const {
  StepContext context;
  context.dt = dt_;
  context.time = time_;
  context.step = step_;
  context.materials = &materials_;
  context.energy = energy;
  return context;
}

void Simulation::prepare_step() {
  if (step_prepared_) throw std::logic_error("Simulation::prepare_step twice without finish_step()");
  if (rebuild_due()) {
    rebuild_neighbours(nullptr);
    check_overlaps();  // overlaps grow smoothly: at the rebuilds is soon enough
  } else if (overlap_check_pending_) {
    check_overlaps();
  }
  overlap_check_pending_ = false;
  step_energy_ = EnergyLedger{};
  EnergyLedger* energy = settings_.track_energy ? &step_energy_ : nullptr;
  compute_pair_forces(energy);
  StepContext context = step_context(energy);
  displacement_at_prepare_.assign(boundaries_.size(), 0.0);
  for (std::size_t k = 0; k < boundaries_.size(); ++k) {
    if (external_[k]) displacement_at_prepare_[k] = boundaries_[k]->displacement_since_rebuild();
    else boundaries_[k]->add_contact_forces(particles_, context);
  }
  step_prepared_ = true;
}

void Simulation::finish_step() {
  if (!step_prepared_) prepare_step();
  step_prepared_ = false;
  EnergyLedger* energy = settings_.track_energy ? &step_energy_ : nullptr;
  StepContext context = step_context(energy);
  const double half_skin = 0.5 * neighbours_.skin();
  for (std::size_t k = 0; k < boundaries_.size(); ++k) {
    if (!external_[k]) continue;
    // The rebuild was decided with motion_bound() for this step; a jump past
    // skin/2 could miss contacts, so it is an error, never silent.
    const double moved = boundaries_[k]->displacement_since_rebuild();
    if (moved > half_skin) {
      std::ostringstream message;
      message << "boundary " << boundaries_[k]->name() << " moved " << moved - displacement_at_prepare_[k]
              << " m in step " << step_ << " (t = " << time_ << " s; " << moved
              << " m since the last neighbour rebuild), past half the Verlet skin (" << half_skin
              << " m), which its velocity had not announced (" << boundaries_[k]->motion_bound(dt_)
              << " m): its contacts could be missed, so the step stops here. A surface jumping this far in one "
                 "step is unstable, not physical (check the coupling scheme and the timestep)";
      throw std::runtime_error(message.str());
    }
    boundaries_[k]->add_contact_forces(particles_, context);
  }
  integrate(energy);
  // the ranks' sums: the boundaries' reactions before any advance() reads
  // them, the step's energy (contacts and integration) before the balance
  if (decomposition_) sum_over_ranks(energy);
  if (energy != nullptr && energy_initial_pending_) {
    energy_.initial += step_energy_.elastic();  // elastic energy at the start, x(t0)
    energy_initial_pending_ = false;
  }
  if (!decomposition_) {
    stop_on_non_finite_state();
    stop_on_runaway_grain();
    stop_on_tunnelling();
  } else {
    // A rank that stops alone would leave the others waiting: every rank
    // stops with the first rank's reason. The same reduction brings the
    // ranks' largest displacement for the next step's rebuild decision.
    std::string error;
    try {
      stop_on_non_finite_state();
      stop_on_runaway_grain();
      stop_on_tunnelling();
    } catch (const std::exception& e) {
      error = e.what();
    }
    double max2 = 0.0;
    for (const auto& s : scratch_) max2 = std::max(max2, s.max_displacement2);
    Communicator& comm = decomposition_->communicator();
    double values[2] = {error.empty() ? -1.0 : static_cast<double>(comm.size() - comm.rank()), max2};
    comm.max(values, 2);
    global_max_displacement2_ = values[1];
    if (values[0] > 0.0) comm.throw_together(error);
  }
  time_ += dt_;
  ++step_;
  context.time = time_;
  for (auto& b : boundaries_) b->advance(particles_, context);
  if (energy != nullptr) {
    energy_.clear_held();
    energy_.add(step_energy_);
    absolute_work_ += std::abs(step_energy_.gravity_work) + std::abs(step_energy_.boundary_work);
    stop_on_kinetic_energy_growth();
    const std::int64_t interval = settings_.energy_sample_interval;
    if (interval > 0 && step_ % interval == 0) energy_series_.push_back({step_, time_, energy_});
  }
  if (decomposition_) decomposition_->forward(particles_);  // the ghosts at t + dt
}

void Simulation::stop_on_kinetic_energy_growth() const {
  const double paid = energy_.initial + absolute_work_;
  if (!(energy_.kinetic() > kinetic_energy_growth_limit * paid + 1e-300)) return;
  std::size_t fastest = 0;
  for (std::size_t i = 1; i < n_owned(); ++i)
    if (particles_.velocity[i].squaredNorm() > particles_.velocity[fastest].squaredNorm()) fastest = i;
  std::ostringstream message;
  message << "DEM: the grains' kinetic energy " << energy_.kinetic() << " J at step " << step_ << " (t = " << time_
          << " s) is more than " << kinetic_energy_growth_limit << " times what could have paid for it ("
          << paid << " J: " << energy_.initial << " J held at the start and " << absolute_work_
          << " J of work by gravity and the boundaries): the integration is unstable (timestep "
          << dt_ << " s against the stable " << stable_timestep() << " s, or contacts out of the linear law's range);"
          << " the fastest grain is " << particles_.id[fastest] << " at "
          << particles_.velocity[fastest].norm() << " m/s";
  throw std::runtime_error(message.str());
}

void Simulation::stop_on_non_finite_state() const {
  // integrate_leapfrog reports a non-finite new position as an infinite
  // displacement; the state is then searched for the first bad grain.
  double max2 = 0.0;
  for (const auto& s : scratch_) max2 = std::max(max2, s.max_displacement2);
  if (max2 < std::numeric_limits<double>::infinity()) return;
  const ParticleStore& p = particles_;
  for (std::size_t i = 0; i < n_owned(); ++i) {
    if (p.position[i].allFinite() && p.velocity[i].allFinite() && p.force[i].allFinite()) continue;
    std::ostringstream message;
    message << "DEM: grain " << p.id[i] << " (radius " << p.radius[i] << " m) became non-finite in step " << step_
            << " (t = " << time_ << " s): position (" << p.position[i].transpose() << "), velocity ("
            << p.velocity[i].transpose() << "), force (" << p.force[i].transpose()
            << "); the run is unstable (check the timestep against the stable step and the coupling), so it stops "
               "here";
    throw std::runtime_error(message.str());
  }
  // A finite jump beyond the largest double is no less a blow-up.
  throw std::runtime_error("DEM: a grain moved beyond any finite distance in step " + std::to_string(step_) +
                           "; the run is unstable");
}

void Simulation::set_overlap_limit(double fraction) {
  if (!(fraction >= 0.0)) throw std::invalid_argument("Simulation::set_overlap_limit: a fraction >= 0 expected");
  overlap_limit_ = fraction;
  runaway_speed2_ = std::numeric_limits<double>::infinity();
  if (fraction == 0.0) return;
  // v > f sqrt(3 / (2 pi)) c with c = sqrt(E / rho), for the slowest material (header)
  double c_min = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; m < materials_.size(); ++m) {
    const Material& material = materials_.material(static_cast<std::uint16_t>(m));
    c_min = std::min(c_min, std::sqrt(material.young_modulus / material.density));
  }
  const double speed = fraction * std::sqrt(3.0 / (2.0 * 3.14159265358979323846)) * c_min;
  runaway_speed2_ = speed * speed;
}

Simulation::LargestOverlap Simulation::largest_overlap() const {
  LargestOverlap largest;
  for_each_pair_contact([&](const PairContact& c) {
    const double ratio = c.overlap / std::min(particles_.radius[c.slot1], particles_.radius[c.slot2]);
    if (ratio > largest.ratio) {
      largest = {ratio, c.overlap, particles_.id[c.slot1], particles_.id[c.slot2]};
    }
  });
  return largest;
}

bool Simulation::any_overlap_beyond_limit() const {
  // The pair list, without a square root or a callback: a pair is too deep
  // when its distance is below r_i + r_j - f min(r_i, r_j).
  const PairList& pairs = neighbours_.pairs();
  if (pairs.row_start.size() != particles_.size() + 1) return false;
  const Vec3* x = particles_.position.data();
  const double* r = particles_.radius.data();
  for (std::uint32_t i = 0; i < particles_.size(); ++i)
    for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k) {
      const std::uint32_t j = pairs.partner[k];
      const double deepest = r[i] + r[j] - overlap_limit_ * std::min(r[i], r[j]);
      if ((x[j] - x[i]).squaredNorm() < deepest * deepest) return true;
    }
  return false;
}

void Simulation::check_overlaps() {
  if (decomposition_) {
    // the run's largest overlap, and its grains from the rank that has it
    if (overlap_warning_ <= 0.0 && overlap_limit_ <= 0.0) return;
    LargestOverlap now = largest_overlap();
    Communicator& comm = decomposition_->communicator();
    const double largest = comm.max(now.ratio);
    double holder = now.ratio == largest ? static_cast<double>(comm.size() - comm.rank()) : -1.0;
    comm.max(&holder, 1);
    comm.broadcast(&now, sizeof now, comm.size() - static_cast<int>(holder + 0.5));
    if (overlap_limit_ > 0.0 && now.ratio > overlap_limit_) {  // on every rank, the same grains
      try {
        stop_on_deep_overlap(now);
      } catch (const std::runtime_error& e) {
        throw CollectiveError(e.what());
      }
    }
    if (overlap_warning_ > 0.0) monitor_overlap(now);
    return;
  }
  // Without the monitor, the pair list is scanned without a square root;
  // with it, the one pass that finds the largest overlap serves both.
  if (overlap_warning_ <= 0.0) {
    if (overlap_limit_ > 0.0 && any_overlap_beyond_limit()) stop_on_deep_overlap(largest_overlap());
    return;
  }
  const LargestOverlap now = largest_overlap();
  if (overlap_limit_ > 0.0 && now.ratio > overlap_limit_) stop_on_deep_overlap(now);
  monitor_overlap(now);
}

void Simulation::stop_on_deep_overlap(const LargestOverlap& largest) const {
  std::ostringstream message;
  message << "DEM: grains " << largest.id1 << " and " << largest.id2 << " overlap by " << largest.overlap
          << " m, " << largest.ratio << " of the smaller radius, in step " << step_ << " (t = " << time_
          << " s), beyond the limit " << overlap_limit_
          << ": the linear contact law means nothing that deep (the stiffness is too low for the load, or the run "
             "is unstable), so it stops here";
  throw std::runtime_error(message.str());
}

void Simulation::set_overlap_warning(double fraction, std::function<void(const std::string&)> warn) {
  if (!(fraction >= 0.0)) throw std::invalid_argument("Simulation::set_overlap_warning: a fraction >= 0 expected");
  overlap_warning_ = fraction;
  overlap_warn_ = std::move(warn);
  overlap_warned_ = false;
}

void Simulation::monitor_overlap(const LargestOverlap& now) {
  if (largest_overlap_seen_.step < 0 || now.ratio > largest_overlap_seen_.overlap.ratio)
    largest_overlap_seen_ = {now, step_, time_};
  if (overlap_warned_ || now.ratio <= overlap_warning_) return;
  overlap_warned_ = true;
  if (!overlap_warn_) return;
  std::ostringstream message;
  message << "DEM: grains " << now.id1 << " and " << now.id2 << " overlap by " << now.overlap << " m, " << now.ratio
          << " of the smaller radius, in step " << step_ << " (t = " << time_ << " s), past the warning level "
          << overlap_warning_ << " (the run stops at " << overlap_limit_
          << "): the linear contact law is stretched (the grains too soft for the load: deep burial, a stiff "
             "surcharge)";
  overlap_warn_(message.str());
}

void Simulation::stop_on_runaway_grain() const {
  double max2 = 0.0;
  for (const auto& s : scratch_) max2 = std::max(max2, s.max_speed2);
  if (max2 <= runaway_speed2_) return;
  const ParticleStore& p = particles_;
  std::size_t fastest = 0;
  for (std::size_t i = 1; i < n_owned(); ++i)
    if (p.velocity[i].squaredNorm() > p.velocity[fastest].squaredNorm()) fastest = i;
  std::ostringstream message;
  message << "DEM: grain " << p.id[fastest] << " (radius " << p.radius[fastest] << " m) moves at "
          << p.velocity[fastest].norm() << " m/s in step " << step_ << " (t = " << time_ << " s), position ("
          << p.position[fastest].transpose() << "), above " << std::sqrt(runaway_speed2_)
          << " m/s, the speed at which its kinetic energy would press a contact " << overlap_limit_
          << " of its radius deep: the run is blowing up (check the timestep against the stable step, the "
             "stiffnesses and the coupling), so it stops here";
  throw std::runtime_error(message.str());
}

void Simulation::stop_on_tunnelling() const {
  if (tunnelled_limit_ == std::numeric_limits<std::size_t>::max()) return;
  std::size_t total = 0;
  for (const auto& b : boundaries_) total += b->n_tunnelled();
  if (decomposition_) total = tunnelled_total_;  // the ranks' sum, this step's
  if (total <= tunnelled_limit_) return;
  std::ostringstream message;
  message << "DEM: " << total << " grain(s) have tunnelled through a boundary by step " << step_ << " (t = "
          << time_ << " s), above the limit " << tunnelled_limit_ << ":";
  for (const auto& b : boundaries_)
    if (b->n_tunnelled() > 0) message << " " << b->name() << " " << b->n_tunnelled() << " (first: " << b->first_tunnelling() << ");";
  message << " each lost its contact with the surface it crossed (the surface or the grain moved too far in a "
             "step: check the timestep and the coupling), so the run stops here";
  throw std::runtime_error(message.str());
}

void Simulation::integrate(EnergyLedger* energy) {
  const auto& ranges = neighbours_.row_ranges();
  const int n_ranges = static_cast<int>(ranges.size());
  for (auto& s : scratch_) s.energy = EnergyLedger{};
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    for (int t = thread_id(); t < n_ranges; t += team_size()) {
      ThreadScratch& scratch = scratch_[static_cast<std::size_t>(t)];
      EnergyLedger* e = energy != nullptr ? &scratch.energy : nullptr;
      // with the displacement since the last rebuild (the Verlet criterion of
      // the next step) in the same pass over the positions
      const IntegrationExtremes extremes =
          integrate_leapfrog(particles_, ranges[t].begin, ranges[t].end, dt_, settings_.integrator, e,
                             neighbours_.reference_positions().data());
      scratch.max_displacement2 = extremes.max_displacement2;
      scratch.max_speed2 = extremes.max_speed2;
    }
  }
  if (energy != nullptr)
    for (const auto& s : scratch_) energy->add(s.energy);
}

void Simulation::compute_pair_forces(EnergyLedger* energy) {
  rolling_ = materials_.any_rolling();
  twisting_ = materials_.any_twisting();
  two_young_.resize(materials_.size());
  for (std::size_t m = 0; m < materials_.size(); ++m)
    two_young_[m] = 2.0 * materials_.material(static_cast<std::uint16_t>(m)).young_modulus;
  const std::size_t n_mat = materials_.size();
  pair_table_.resize(n_mat * n_mat);
  tan_table_.resize(n_mat * n_mat);
  for (std::size_t a = 0; a < n_mat; ++a)
    for (std::size_t b = 0; b < n_mat; ++b) {
      pair_table_[a * n_mat + b] =
          materials_.pair(static_cast<std::uint16_t>(a), static_cast<std::uint16_t>(b));
      tan_table_[a * n_mat + b] = std::tan(pair_table_[a * n_mat + b].friction_angle);
    }
  const bool e = energy != nullptr;
  if (rolling_ && twisting_)
    e ? pair_force_kernel<true, true, true>(energy) : pair_force_kernel<true, true, false>(energy);
  else if (rolling_)
    e ? pair_force_kernel<true, false, true>(energy) : pair_force_kernel<true, false, false>(energy);
  else if (twisting_)
    e ? pair_force_kernel<false, true, true>(energy) : pair_force_kernel<false, true, false>(energy);
  else
    e ? pair_force_kernel<false, false, true>(energy) : pair_force_kernel<false, false, false>(energy);
}

// The block arithmetic (pair_lanes.hpp) is compiled for three x86-64 levels
// and the best one the processor has is chosen when the program loads (GCC's
// target_clones), so that a portable build computes 4 (AVX2) or 8 (AVX-512)
// contacts per instruction where the processor can. The levels do the same
// operations; from x86-64-v3 on, a fused multiply-add rounds once where SSE2
// rounds twice, so the last bits of a run depend on the processor (as they do
// between a portable and a -march=native build).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__) && \
    !defined(__AVX512F__)
#define FDCOSIM_DEM_TARGET_CLONES \
  __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define FDCOSIM_DEM_TARGET_CLONES
#endif

FDCOSIM_DEM_TARGET_CLONES void lanes::compute_block(lanes::PairBlock& block, const lanes::PairParameters& parameters,
                                                   double dt, int variant) {
  switch (variant) {
    case 0: lanes::compute<false, false, false>(block, parameters, dt); break;
    case 1: lanes::compute<false, false, true>(block, parameters, dt); break;
    case 2: lanes::compute<false, true, false>(block, parameters, dt); break;
    case 3: lanes::compute<false, true, true>(block, parameters, dt); break;
    case 4: lanes::compute<true, false, false>(block, parameters, dt); break;
    case 5: lanes::compute<true, false, true>(block, parameters, dt); break;
    case 6: lanes::compute<true, true, false>(block, parameters, dt); break;
    default: lanes::compute<true, true, true>(block, parameters, dt); break;
  }
}

namespace {

#if defined(__GNUC__)
#define FDCOSIM_DEM_NOINLINE __attribute__((noinline))
#else
#define FDCOSIM_DEM_NOINLINE
#endif

// One thread's pass over its rows: the touching pairs are collected into a
// block of lanes::kLanes, the contact law runs on the whole block
// (pair_lanes.hpp), and the forces are added in pair order.
struct PairPass {
  // the scene (read) and the sums (written)
  const Vec3 *v, *w;
  const double* radius;
  const std::uint16_t* material;
  const double* two_young;
  const PairProperties* pair_table;
  const double* tan_table;
  std::size_t n_mat;
  bool one_material;
  double dt;
  ContactHistory* history;
  Vec3 *force, *torque, *halo_force, *halo_torque;
  std::uint32_t range_end;
  std::uint32_t n_owned;  ///< partners from here on are ghosts (distributed): the owners sum their forces
  EnergyLedger energy;
  // the block
  lanes::PairBlock block;
  lanes::PairParameters parameters;
  std::uint32_t lane_pair[lanes::kLanes], lane_row[lanes::kLanes], lane_partner[lanes::kLanes];

  // not inlined: the pair loop that calls it keeps its own state in registers
  template <bool Rolling, bool Twisting, bool Energy>
  FDCOSIM_DEM_NOINLINE void evaluate(int n_lanes) {
    for (int e = 0; e < n_lanes; ++e) {  // gather
      const std::uint32_t i = lane_row[e], j = lane_partner[e];
      const Vec3 dv = v[j] - v[i];
      block.dvx[e] = dv.x(), block.dvy[e] = dv.y(), block.dvz[e] = dv.z();
      block.w1x[e] = w[i].x(), block.w1y[e] = w[i].y(), block.w1z[e] = w[i].z();
      block.w2x[e] = w[j].x(), block.w2y[e] = w[j].y(), block.w2z[e] = w[j].z();
      block.r1[e] = radius[i], block.r2[e] = radius[j];
      block.k1[e] = two_young[material[i]] * radius[i];  // eq. 4
      block.k2[e] = two_young[material[j]] * radius[j];
      const ContactHistory& h = history[lane_pair[e]];
      block.ftx[e] = h.shear_force.x(), block.fty[e] = h.shear_force.y(),
      block.ftz[e] = h.shear_force.z();
      block.mrx[e] = h.rolling_moment.x(), block.mry[e] = h.rolling_moment.y(),
      block.mrz[e] = h.rolling_moment.z();
      block.mt[e] = h.twisting_moment;
      if (!one_material) {
        const std::size_t pair_index = material[i] * n_mat + material[j];
        parameters.set(e, pair_table[pair_index], tan_table[pair_index]);
      }
    }
    compute_block(block, parameters, dt, 4 * Rolling + 2 * Twisting + Energy);
    for (int e = 0; e < n_lanes; ++e) {  // scatter, in pair order
      ContactHistory& h = history[lane_pair[e]];
      h.shear_force = Vec3(block.ftx[e], block.fty[e], block.ftz[e]);
      h.rolling_moment = Vec3(block.mrx[e], block.mry[e], block.mrz[e]);
      h.twisting_moment = block.mt[e];
      const std::uint32_t i = lane_row[e], j = lane_partner[e];
      const Vec3 f1(block.f1x[e], block.f1y[e], block.f1z[e]);
      force[i] += f1;
      torque[i] += Vec3(block.t1x[e], block.t1y[e], block.t1z[e]);
      const Vec3 tj(block.t2x[e], block.t2y[e], block.t2z[e]);
      if (j < range_end) {
        force[j] -= f1;
        torque[j] += tj;
      } else if (j < n_owned) {
        halo_force[j - range_end] -= f1;
        halo_torque[j - range_end] += tj;
      }
      if constexpr (Energy) {
        // a contact with a ghost is counted by both ranks: half each
        const double share = j < n_owned ? 1.0 : 0.5;
        energy.elastic_normal += share * block.elastic_normal[e];
        energy.elastic_tangential += share * block.elastic_tangential[e];
        energy.elastic_rolling += share * block.elastic_rolling[e];
        energy.friction_dissipated += share * block.friction_dissipation[e];
        energy.rolling_dissipated += share * block.rolling_dissipation[e];
      }
    }
  }
};

}  // namespace

// Particle–particle forces over the half pair list. Thread t owns rows
// [begin, end): it zeroes and sums the forces of its own particles and puts
// the reactions on partners beyond `end` into its halo buffer, added after
// the parallel region in thread order (see neighbour_search.hpp).
template <bool Rolling, bool Twisting, bool Energy>
void Simulation::pair_force_kernel(EnergyLedger* energy) {
  const auto& ranges = neighbours_.row_ranges();
  const int n_ranges = static_cast<int>(ranges.size());
  PairList& pairs = neighbours_.pairs();
  const std::uint32_t* row_start = pairs.row_start.data();
  const std::uint32_t* partner = pairs.partner.data();
  ContactHistory* history = pairs.history.data();
  std::uint8_t* touching = pairs.touching.data();
  const Vec3* x = particles_.position.data();
  const Vec3* v = particles_.velocity.data();
  const Vec3* w = particles_.angular_velocity.data();
  const double* radius = particles_.radius.data();
  const std::uint16_t* material = particles_.material.data();
  Vec3* force = particles_.force.data();
  Vec3* torque = particles_.torque.data();
  const double* two_young = two_young_.data();
  const PairProperties* pair_table = pair_table_.data();
  const double* tan_table = tan_table_.data();
  const std::size_t n_mat = materials_.size();
  const double dt = dt_;
  // particles of one material (the usual soil): the pair properties of every
  // lane are set once instead of per contact
  const bool one_material =
      std::all_of(particles_.material.begin(), particles_.material.end(),
                  [&](std::uint16_t m) { return m == particles_.material.front(); });
  const auto n_owned = static_cast<std::uint32_t>(this->n_owned());

#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    PairPass pass_on_stack;  // a few KiB, per thread, no allocation
    PairPass* pass = &pass_on_stack;
    pass->v = v, pass->w = w, pass->radius = radius, pass->material = material;
    pass->two_young = two_young, pass->pair_table = pair_table, pass->tan_table = tan_table;
    pass->n_mat = n_mat, pass->one_material = one_material, pass->dt = dt;
    pass->history = history, pass->force = force, pass->torque = torque, pass->n_owned = n_owned;
    if (one_material && !particles_.empty()) {
      const std::size_t pair_index = particles_.material.front() * (n_mat + 1);
      for (int e = 0; e < lanes::kLanes; ++e)
        pass->parameters.set(e, pair_table[pair_index], tan_table[pair_index]);
    }
    lanes::PairBlock& block = pass->block;
    for (int t = thread_id(); t < n_ranges; t += team_size()) {
      const RowRange range = ranges[t];
      ThreadScratch& scratch = scratch_[static_cast<std::size_t>(t)];
      std::fill(scratch.halo_force.begin(), scratch.halo_force.end(), Vec3::Zero());
      std::fill(scratch.halo_torque.begin(), scratch.halo_torque.end(), Vec3::Zero());
      pass->halo_force = scratch.halo_force.data(), pass->halo_torque = scratch.halo_torque.data();
      pass->range_end = range.end;
      pass->energy = EnergyLedger{};
      std::size_t n_touching = 0;
      int n_lanes = 0;
      // Forces and torques of the range are zeroed just ahead of the rows
      // that add to them (slots [begin, zeroed) are): zeroing them all first
      // would push them out of the cache before they are used. They are
      // zeroed kZeroedPerPiece at a time (a loop of fixed length, entered
      // about once in that many rows) rather than the one or two slots each
      // row reaches further, a loop whose length the processor mispredicted.
      constexpr std::uint32_t kZeroedPerPiece = 8;
      std::uint32_t zeroed = range.begin;
      const std::uint32_t last_pair = row_start[range.end] > 0 ? row_start[range.end] - 1 : 0;
      for (std::uint32_t i = range.begin; i < range.end; ++i) {
        const Vec3 xi = x[i];
        const double ri = radius[i];
        const std::uint32_t k_end = row_start[i + 1];
        const std::uint32_t reached =
            std::min(range.end, std::max(i + 1, k_end > row_start[i] ? partner[k_end - 1] + 1 : 0u));
        if (reached > zeroed) {
          const std::uint32_t piece_end = std::min(range.end, zeroed + kZeroedPerPiece);
          for (; zeroed < std::max(reached, piece_end); ++zeroed) {
            force[zeroed].setZero();
            torque[zeroed].setZero();
          }
        }
        for (std::uint32_t k = row_start[i]; k < k_end; ++k) {
          const std::uint32_t j = partner[k];
          // what the block will read and write (gather and scatter come some
          // 2 kLanes pairs later): the partner's motion and this pair's
          // history, and the position and radius of a pair further on
          prefetch(&v[j]);
          prefetch(&w[j]);
          prefetch(&history[k]);
          const std::uint32_t ahead = partner[std::min(k + 2 * lanes::kLanes, last_pair)];
          prefetch(&x[ahead]);
          prefetch(&radius[ahead]);
          const Vec3 branch = x[j] - xi;
          const double rj = radius[j];
          const double reach = ri + rj;
          const double d2 = branch.squaredNorm();
          // no branch on `touches` (pairs near contact make it unpredictable):
          // every pair is written to the next lane, which only a touching
          // pair keeps
          const bool touches = d2 < reach * reach;
          // separated: the history ends (eq. 2). One compare, rarely true:
          // `touching[k] && !touches` compiled to a branch on touching[k]
          // alone, which is as often 0 as 1 and mispredicted.
          const bool separated = touching[k] > static_cast<std::uint8_t>(touches);
          if (separated) {
            ContactHistory& h = history[k];
            if constexpr (Energy) {
              const std::size_t mi = material[i], mj = material[j];
              const std::size_t pair_index = mi * n_mat + mj;
              const double kn = series_stiffness(two_young[mi] * ri, two_young[mj] * rj);  // eq. 3-4
              const ContactResponse released = release_on_separation(
                  sphere_sphere_kinematics(branch, std::sqrt(d2), ri, rj, v[i], v[j], w[i], w[j], dt),
                  contact_stiffness(pair_table[pair_index], kn, ri, rj, tan_table[pair_index]), h);
              const double share = j < n_owned ? 1.0 : 0.5;  // a ghost's contact: both ranks see it
              pass->energy.friction_dissipated += share * released.friction_dissipation;
              pass->energy.rolling_dissipated += share * released.rolling_dissipation;
            }
            h = ContactHistory{};
          }
          touching[k] = touches;
          n_touching += touches;
          pass->lane_pair[n_lanes] = k, pass->lane_row[n_lanes] = i, pass->lane_partner[n_lanes] = j;
          block.bx[n_lanes] = branch.x(), block.by[n_lanes] = branch.y(),
          block.bz[n_lanes] = branch.z(), block.d2[n_lanes] = d2;
          n_lanes += touches;
          if (n_lanes == lanes::kLanes) {
            pass->evaluate<Rolling, Twisting, Energy>(n_lanes);
            n_lanes = 0;
          }
        }
      }
      if (n_lanes > 0) pass->evaluate<Rolling, Twisting, Energy>(n_lanes);
      for (; zeroed < range.end; ++zeroed) {  // particles without contacts
        force[zeroed].setZero();
        torque[zeroed].setZero();
      }
      scratch.energy = pass->energy;
      scratch.n_contacts = n_touching;
    }
  }
  // halos, in thread order: deterministic for a given thread count
  n_pair_contacts_ = 0;
  for (int t = 0; t < n_ranges; ++t) {
    const ThreadScratch& scratch = scratch_[static_cast<std::size_t>(t)];
    const std::uint32_t end = ranges[t].end;
    for (std::size_t h = 0; h < scratch.halo_force.size(); ++h) {
      force[end + h] += scratch.halo_force[h];
      torque[end + h] += scratch.halo_torque[h];
    }
    n_pair_contacts_ += scratch.n_contacts;
    if constexpr (Energy) energy->add(scratch.energy);
  }
}

std::size_t Simulation::n_contacts() const {
  std::size_t n = n_pair_contacts_;
  for (const auto& b : boundaries_) n += b->n_contacts();
  return n;
}

void Simulation::for_each_pair_contact(const std::function<void(const PairContact&)>& f) const {
  const PairList& pairs = neighbours_.pairs();
  if (pairs.row_start.size() != particles_.size() + 1) return;
  for (std::uint32_t i = 0; i < particles_.size(); ++i) {
    for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k) {
      const std::uint32_t j = pairs.partner[k];
      const Vec3 branch = particles_.position[j] - particles_.position[i];
      const double reach = particles_.radius[i] + particles_.radius[j];
      const double distance = branch.norm();
      if (distance >= reach) continue;
      const double kn = series_stiffness(
          particle_normal_stiffness(materials_.material(particles_.material[i]).young_modulus,
                                    particles_.radius[i]),
          particle_normal_stiffness(materials_.material(particles_.material[j]).young_modulus,
                                    particles_.radius[j]));
      PairContact c{i, j, branch / distance, reach - distance, kn * (reach - distance),
                    pairs.history[k].shear_force, j < n_owned() ? 1.0 : 0.5};
      f(c);
    }
  }
}

double Simulation::mean_pair_overlap() const {
  double sum = 0.0;
  std::size_t n = 0;
  for_each_pair_contact([&](const PairContact& c) {
    sum += c.overlap;
    ++n;
  });
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

double Simulation::unbalanced_force_ratio() const {
  double contact_sum = 0.0;
  std::size_t n_contacts = 0;
  for_each_pair_contact([&](const PairContact& c) {
    contact_sum += std::sqrt(c.normal_force * c.normal_force + c.shear_force.squaredNorm());
    ++n_contacts;
  });
  double net_sum = 0.0;
  std::size_t n_free = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (particles_.inverse_mass[i] <= 0.0) continue;
    net_sum += particles_.force[i].norm();
    ++n_free;
  }
  if (n_contacts == 0 || n_free == 0 || contact_sum == 0.0) return 1.0;
  return (net_sum / static_cast<double>(n_free)) / (contact_sum / static_cast<double>(n_contacts));
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t total = bytes(particles_.position) + bytes(particles_.velocity) +
                      bytes(particles_.angular_velocity) + bytes(particles_.force) +
                      bytes(particles_.torque) + bytes(particles_.radius) +
                      bytes(particles_.inverse_mass) + bytes(particles_.inverse_inertia) +
                      bytes(particles_.material) + bytes(particles_.id);
  total += particles_.scratch_bytes();
  total += neighbours_.memory_bytes();
  for (const auto& s : scratch_) total += bytes(s.halo_force) + bytes(s.halo_torque);
  for (const auto& b : boundaries_) total += b->memory_bytes();
  return total;
}

}  // namespace fdcosim::dem
