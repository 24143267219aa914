// Neighbour search: a cell list with a Verlet skin, and the half pair list
// (each pair i < j once) that carries the per-contact history.
//
// At a rebuild (when some particle moved more than skin/2 since the last one):
//   1. a cell grid of side ≥ 2 r_max + skin is laid over the particles (a
//      third of that for a wide grading, r_max ≥ 4 r_min, each particle then
//      searching the cells within its own reach);
//   2. the particles are re-sorted into cell order (spatial sorting: the
//      longest box axis varies slowest, so neighbours of a slot are close in
//      memory and a contiguous range of slots is a slab of the domain);
//   3. the pair list is built from each cell and its 13 forward neighbours,
//      every pair closer than r_i + r_j + skin, rows sorted by partner;
//   4. the history of every contact that was active is carried into the new
//      list (renumbered with the permutation, merged row by row).
// Nothing is allocated once the arrays have reached their working size.
//
// A distributed run (domain_decomposition.hpp) passes its own grains and
// its ghosts: the two are sorted into two groups of the same cells (own
// slots [0, n_owned), ghosts after), an own grain's row lists its partners
// among the own grains as above and every ghost within reach (ghosts come
// after every own slot), and a ghost has no row. The history is then the
// one the exchange carried (by grain id), not the old list's.
//
// Threads: rows are split into contiguous ranges of about equal pair counts,
// one per thread. A thread adds the reactions of its pairs directly to the
// particles of its own range and, for partners beyond it, to a small private
// halo buffer that is added after all threads finished, in a fixed order:
// no atomics, no races, and the same sums for the same thread count.
#pragma once

#include <fdcosim/dem/engine/contact_history.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

namespace fdcosim::dem {

/// r_max / r_min from which the cell grid is finer than a coarse grain's
/// reach: a zoned packing (1:5) gets it, while the gradings the cases were
/// calibrated on (the triaxial's Fraser curve, 1:3.6; the paper-resolution
/// pull-out, 1:2.4) keep the classic grid and with it their slot order and
/// their numbers to the last digit (a 300-grain triaxial sample's macro
/// modulus moves by 10 % with the order of its floating-point sums).
inline constexpr double kWideGradingRatio = 4.0;

/// A uniform grid of cubic cells; after a rebuild the particles of cell c are
/// the slots [cell_start[c], cell_start[c+1]).
class CellGrid {
 public:
  Vec3 origin = Vec3::Zero();
  double cell_size = 0.0;
  std::array<int, 3> dims{0, 0, 0};
  /// axis order: order[0] varies slowest in the cell index
  std::array<int, 3> order{0, 1, 2};
  std::vector<std::uint32_t> cell_start;

  std::size_t n_cells() const {
    return static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  }
  /// Cell coordinates of a point, clamped into the grid.
  std::array<int, 3> coordinates(const Vec3& p) const;
  std::size_t index(const std::array<int, 3>& c) const {
    return (static_cast<std::size_t>(c[order[0]]) * dims[order[1]] + c[order[1]]) *
               dims[order[2]] +
           c[order[2]];
  }
  /// Calls f(slot) for every particle in the cells overlapping [lower, upper].
  template <class F>
  void for_each_slot_in_box(const Vec3& lower, const Vec3& upper, F&& f) const {
    const auto lo = coordinates(lower), hi = coordinates(upper);
    std::array<int, 3> c;
    for (c[0] = lo[0]; c[0] <= hi[0]; ++c[0])
      for (c[1] = lo[1]; c[1] <= hi[1]; ++c[1])
        for (c[2] = lo[2]; c[2] <= hi[2]; ++c[2]) {
          const std::size_t cell = index(c);
          for (std::uint32_t s = cell_start[cell]; s < cell_start[cell + 1]; ++s) f(s);
        }
  }
};

/// A contact's history between two slots i < j (body 1 = i).
struct CarriedPairHistory {
  std::uint32_t i, j;
  ContactHistory history;
};

/// Rows of partners j > i with one history per pair.
struct PairList {
  std::vector<std::uint32_t> row_start;  ///< size N + 1
  std::vector<std::uint32_t> partner;
  std::vector<ContactHistory> history;
  /// 1 while the pair touches (its history may be non-zero): a pair that does
  /// not touch is then checked without reading its 56-byte history.
  std::vector<std::uint8_t> touching;

  std::size_t n_pairs() const { return partner.size(); }
};

/// One thread's share of the rows and its halo.
struct RowRange {
  std::uint32_t begin = 0, end = 0;  ///< rows [begin, end)
  std::uint32_t halo_end = 0;        ///< partners lie in [begin, halo_end)
};

class NeighbourSearch {
 public:
  /// skin: Verlet distance, m (> 0).
  explicit NeighbourSearch(double skin);

  double skin() const { return skin_; }

  /// True when there was no rebuild yet or the particle count changed.
  bool list_stale(const ParticleStore& particles) const {
    return reference_position_.size() != particles.size();
  }

  /// Positions at the last rebuild, by slot (the displacement since then
  /// decides the next rebuild; integrate_leapfrog measures it).
  const std::vector<Vec3>& reference_positions() const { return reference_position_; }

  /// Re-sorts `particles` into cell order and rebuilds the pair list,
  /// carrying the history over; `keep` (optional, old slots) removes
  /// particles at the same time. Fills new_slot_of_old. `n_threads` sets the
  /// row partition.
  void rebuild(ParticleStore& particles, int n_threads, const std::vector<char>* keep = nullptr);
  /// The distributed rebuild: `particles` holds this rank's grains in
  /// [0, n_owned) and ghosts after; `carried` the histories in these slots.
  /// Afterwards own grains are again [0, n_owned) and ghosts after.
  void rebuild_distributed(ParticleStore& particles, int n_threads, std::size_t n_owned,
                           const std::vector<CarriedPairHistory>& carried);
  /// Slots [0, n_owned()) are own grains, the rest ghosts (all of them when
  /// not distributed).
  std::size_t n_owned() const { return n_owned_; }

  const CellGrid& grid() const { return grid_; }
  PairList& pairs() { return pairs_; }
  const PairList& pairs() const { return pairs_; }
  const std::vector<RowRange>& row_ranges() const { return ranges_; }
  const std::vector<std::uint32_t>& new_slot_of_old() const { return new_slot_of_old_; }
  double max_radius() const { return max_radius_; }
  std::int64_t n_rebuilds() const { return n_rebuilds_; }
  /// Wall time spent in rebuild() so far, s (the search's cost: a wide
  /// grading makes more cells and longer rows).
  double rebuild_seconds() const { return rebuild_seconds_; }
  std::size_t memory_bytes() const;

 private:
  void sort_into_cells(ParticleStore& particles, const std::vector<char>* keep, std::size_t n_owned);
  void collect_active_history();
  void finish_rebuild(ParticleStore& particles, int n_threads, std::chrono::steady_clock::time_point start);
  void build_rows(const ParticleStore& particles);
  void merge_history();
  void partition_rows(int n_threads);

  double skin_;
  int n_threads_ = 1;
  std::size_t n_owned_ = 0;
  bool distributed_ = false;  // the last rebuild had a ghost group (maybe empty)
  double max_radius_ = 0.0;
  std::int64_t n_rebuilds_ = 0;
  double rebuild_seconds_ = 0.0;
  /// Cells a coarse grain's reach spans: 1 (cells of 2 r_max + skin), or
  /// more for a wide grading (sort_into_cells).
  int reach_cells_ = 1;
  std::vector<std::vector<std::array<int, 3>>> forward_by_reach_;  ///< forward offsets, by half-width
  CellGrid grid_;
  PairList pairs_;
  std::vector<RowRange> ranges_;
  std::vector<Vec3> reference_position_;
  // rebuild scratch, kept to avoid reallocation
  std::vector<std::uint32_t> cell_of_slot_;
  std::vector<std::uint32_t> old_slot_of_new_;
  std::vector<std::uint32_t> new_slot_of_old_;
  std::vector<CarriedPairHistory> carried_;
  std::vector<CarriedPairHistory> carried_sorted_;
  std::vector<std::uint32_t> counts_;
};

}  // namespace fdcosim::dem
