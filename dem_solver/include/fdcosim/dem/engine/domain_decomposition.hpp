// The spatial domain decomposition of a distributed DEM run (MPI): the box
// is cut into a grid of rank subdomains, each rank integrates the grains
// inside its own and holds copies ("ghosts") of the grains of its
// neighbours within reach of its faces, as LAMMPS and LIGGGHTS do.
//
//   - Cuts: dims[a] subdomains along axis a; the grid is chosen to cut the
//     least area (the halo's volume) among those whose subdomains are at
//     least the ghost reach wide: slabs along the pipe's axis for the
//     pull-out box, a second direction for the wide chamber. The cut
//     positions along each axis divide the grains' count equally (the
//     marginal counts); they are moved when the busiest rank holds more than
//     `rebalance_threshold` times the mean.
//   - Ghosts: at every neighbour rebuild, the grains within
//     reach = 2 r_max + skin of a face are sent to the neighbour behind it,
//     axis by axis, the ghosts already received included (so that a corner
//     neighbour's grains arrive in two hops, LAMMPS's swaps). Every step
//     after the integration their positions and velocities are sent again
//     along the same lists (forward()).
//   - A pair of an own grain and a ghost is computed on both ranks, each
//     keeping the force on its own grain (LIGGGHTS's `newton off`, its
//     default for granular pairs): one message per neighbour and step, no
//     reverse sum. Each rank holds the history of such a pair.
//   - Migration, at a rebuild: a grain that left the subdomain is sent to
//     its new owner with the histories of its contacts, with grains and with
//     the boundaries, keyed by the grains' ids.
//
// Ghosts are slots [n_owned, size) of the rank's ParticleStore after the
// rebuild (NeighbourSearch sorts own grains and ghosts into two groups).
#pragma once

#include <fdcosim/dem/engine/boundary.hpp>
#include <fdcosim/dem/engine/communicator.hpp>
#include <fdcosim/dem/engine/contact_history.hpp>
#include <fdcosim/dem/engine/neighbour_search.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace fdcosim::dem {

struct DecompositionSettings {
  /// Subdomains along x, y, z; all 0: chosen (the least cut area).
  std::array<int, 3> ranks_per_axis{0, 0, 0};
  /// The cuts move at a rebuild when the busiest rank holds more than this
  /// times the mean count of grains.
  double rebalance_threshold = 1.05;
};

/// A contact's history keyed by the two grains' ids, body 1 = id_a < id_b.
struct IdPairHistory {
  std::uint32_t id_a, id_b;
  ContactHistory history;
};

/// What a rebuild's migration and ghost exchange did (the bench's figures).
struct DecompositionTraffic {
  TrafficCounter halo;       ///< the per-step forward() of ghost motion
  TrafficCounter ghosts;     ///< the ghosts' full records at the rebuilds
  TrafficCounter migration;  ///< grains and their histories moving to another rank
  std::uint64_t migrated = 0;
  std::uint64_t rebalances = 0;
};

class DomainDecomposition {
 public:
  /// lower/upper: the box the grains stay in (grains beyond it belong to the
  /// subdomains at its faces).
  DomainDecomposition(Communicator& communicator, const Vec3& lower, const Vec3& upper,
                      const DecompositionSettings& settings = {});

  Communicator& communicator() { return communicator_; }
  int rank() const { return communicator_.rank(); }
  int size() const { return communicator_.size(); }
  const std::array<int, 3>& dims() const { return dims_; }
  const std::array<int, 3>& coordinates() const { return coordinates_; }
  /// The cut positions along axis a: dims[a] + 1 of them, the outer two ±∞.
  const std::vector<double>& cuts(int axis) const { return cuts_[static_cast<std::size_t>(axis)]; }
  /// The grid for a box of `extent` on `n_ranks` (`given`, if not all 0,
  /// checked); throws std::invalid_argument naming the numbers when no grid
  /// has subdomains the reach wide.
  static std::array<int, 3> grid_for(const Vec3& extent, int n_ranks, double reach, const std::array<int, 3>& given);
  /// The rank whose subdomain holds `position`.
  int owner_of(const Vec3& position) const;

  /// Chooses the grid of subdomains for a ghost reach (throws naming the
  /// box, the rank count and the reach when no grid has subdomains that
  /// wide), places the cuts by the count of `all` (the whole scene, the same
  /// on every rank) and keeps this rank's grains of it.
  void distribute(ParticleStore& all, double reach);

  struct Redistribution {
    std::size_t n_owned = 0;
    /// old slot -> slot after the exchange (kRemovedSlot: left, or a ghost)
    std::vector<std::uint32_t> slot_of_old;
    /// the pair histories, in slots after the exchange (i < j, i own)
    std::vector<CarriedPairHistory> pair_history;
    /// per boundary, the histories that arrived with grains (slots after the exchange)
    std::vector<std::vector<BoundaryHistoryEntry>> arrived;
  };
  /// The rebuild's exchange: rebalances if due, removes the grains with
  /// keep[slot] == 0 (own slots), sends grains that left to their owners with
  /// their histories, drops the old ghosts and receives the new ones (slots
  /// [n_owned, size) afterwards). `pair_history`: the active contacts of own
  /// grains; `boundary_history[b]`: boundary b's, in the old slots.
  Redistribution redistribute(ParticleStore& particles, std::size_t n_owned, const std::vector<char>* keep,
                              std::vector<IdPairHistory> pair_history,
                              const std::vector<std::vector<BoundaryHistoryEntry>>& boundary_history, double reach);
  /// Renumbers the ghost lists after the neighbour search's re-sort
  /// (new_slot_of_old of the exchanged store).
  void renumber(const std::vector<std::uint32_t>& new_slot_of_old);
  /// Sends the own grains' positions and velocities to the ranks holding
  /// them as ghosts and updates this rank's ghosts (every step).
  void forward(ParticleStore& particles);

  /// A grain as it travels between ranks (id, material, radius, inverse
  /// mass and inertia, position, velocity, angular velocity), appended...
  static void pack_grain(std::vector<char>& buffer, const ParticleStore& particles, std::size_t slot);
  /// ...and `count` of them read from `at` onwards into `particles`; returns
  /// where they end.
  static std::size_t unpack_grains(const std::vector<char>& buffer, std::size_t at, std::size_t count,
                                   ParticleStore& particles);

  std::size_t n_ghosts() const { return n_ghosts_; }
  /// Busiest rank's grain count over the mean after the last rebuild (after
  /// its rebalance, if it made one).
  double imbalance() const { return imbalance_; }
  const DecompositionTraffic& traffic() const { return traffic_; }

 private:
  void choose_grid(double reach);
  void balance_cuts(const ParticleStore& particles, std::size_t n_counted, bool reduce, double reach);
  void exchange_ghosts(ParticleStore& particles, double reach);
  /// The busiest rank's count over the mean, for this rank's `n_own` (collective).
  double imbalance_of(std::size_t n_own);

  Communicator& communicator_;
  Vec3 lower_, upper_;
  DecompositionSettings settings_;
  std::array<int, 3> dims_{1, 1, 1};
  std::array<int, 3> coordinates_{0, 0, 0};
  std::array<std::vector<double>, 3> cuts_;
  struct Swap {
    int to = Communicator::kNoRank, from = Communicator::kNoRank;
    std::vector<std::uint32_t> send_slots, receive_slots;
  };
  std::vector<Swap> swaps_;
  std::vector<char> send_buffer_, receive_buffer_;
  std::size_t n_ghosts_ = 0;
  double imbalance_ = 1.0;
  DecompositionTraffic traffic_;
};

}  // namespace fdcosim::dem
