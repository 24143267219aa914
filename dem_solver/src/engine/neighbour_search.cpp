#include <fdcosim/dem/engine/neighbour_search.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#ifdef FDCOSIM_HAVE_OPENMP
#include <omp.h>
#endif

namespace fdcosim::dem {

std::array<int, 3> CellGrid::coordinates(const Vec3& p) const {
  std::array<int, 3> c;
  for (int a = 0; a < 3; ++a) {
    const double u = std::floor((p[a] - origin[a]) / cell_size);
    c[a] = static_cast<int>(std::clamp(u, 0.0, static_cast<double>(dims[a] - 1)));
  }
  return c;
}

NeighbourSearch::NeighbourSearch(double skin) : skin_(skin) {
  if (!(skin > 0.0)) throw std::invalid_argument("NeighbourSearch: the Verlet skin must be > 0");
}

void NeighbourSearch::rebuild(ParticleStore& particles, int n_threads, const std::vector<char>* keep) {
  const auto start = std::chrono::steady_clock::now();
  n_threads_ = std::max(1, n_threads);
  distributed_ = false;
  sort_into_cells(particles, keep, static_cast<std::size_t>(-1));
  collect_active_history();
  finish_rebuild(particles, n_threads, start);
}

// The rows of the re-sorted particles, the carried history put in, the
// threads' ranges.
void NeighbourSearch::finish_rebuild(ParticleStore& particles, int n_threads,
                                     std::chrono::steady_clock::time_point start) {
  particles.permute(old_slot_of_new_);
  build_rows(particles);
  merge_history();
  partition_rows(n_threads);
  reference_position_ = particles.position;
  ++n_rebuilds_;
  rebuild_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void NeighbourSearch::rebuild_distributed(ParticleStore& particles, int n_threads, std::size_t n_owned,
                                          const std::vector<CarriedPairHistory>& carried) {
  const auto start = std::chrono::steady_clock::now();
  n_threads_ = std::max(1, n_threads);
  distributed_ = true;
  if (n_owned > particles.size()) throw std::logic_error("NeighbourSearch::rebuild_distributed: n_owned > size");
  sort_into_cells(particles, nullptr, n_owned);
  carried_.clear();
  for (const auto& c : carried) {  // renumbered, oriented i < j
    const std::uint32_t a = new_slot_of_old_[c.i], b = new_slot_of_old_[c.j];
    if (a < b)
      carried_.push_back({a, b, c.history});
    else
      carried_.push_back({b, a, c.history.reversed()});
  }
  finish_rebuild(particles, n_threads, start);
}

// Lays the grid over the (kept) particles and re-sorts them into cell order
// (slots from n_owned on, the ghosts, into a second group of the same cells,
// after the first). Fills old_slot_of_new_ and new_slot_of_old_; the caller
// carries the history and permutes.
void NeighbourSearch::sort_into_cells(ParticleStore& particles, const std::vector<char>* keep,
                                      std::size_t n_owned) {
  const std::size_t n_old = particles.size();
  auto kept = [&](std::size_t i) { return keep == nullptr || (*keep)[i]; };
  Vec3 lower = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 upper = -lower;
  max_radius_ = 0.0;
  double min_radius = std::numeric_limits<double>::infinity();
  std::size_t n_new = 0;
  for (std::size_t i = 0; i < n_old; ++i) {
    if (!kept(i)) continue;
    const Vec3& p = particles.position[i];
    if (!p.allFinite())
      throw std::runtime_error("DEM: particle " + std::to_string(particles.id[i]) +
                               " has a non-finite position (the run became unstable)");
    lower = lower.cwiseMin(p);
    upper = upper.cwiseMax(p);
    max_radius_ = std::max(max_radius_, particles.radius[i]);
    min_radius = std::min(min_radius, particles.radius[i]);
    ++n_new;
  }
  if (n_new == 0) {
    lower.setZero();
    upper.setZero();
  }
  // Cells of side >= 2 r_max + skin, at most ~2 cells per particle (a particle
  // far away must not make the grid huge): grow the side until they fit.
  // A wide grading (r_max >= kWideGradingRatio r_min, a zoned packing's fine
  // shell and coarse bulk) gets cells a third of that, up to 16 per
  // particle: a small grain then searches only the cells within its own
  // reach r_i + r_max + skin, not the 27 cells a coarse grain needs.
  const bool wide = n_new > 0 && max_radius_ >= kWideGradingRatio * min_radius;
  grid_.cell_size = (2.0 * max_radius_ + skin_) / (wide ? 3.0 : 1.0);
  const Vec3 extent = (upper - lower).cwiseMax(Vec3::Constant(1e-12));
  const double max_cells = std::max<double>((wide ? 16.0 : 2.0) * static_cast<double>(n_new), 64.0);
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::floor(extent[a] / grid_.cell_size) + 1.0;
    if (cells <= max_cells) break;
    grid_.cell_size *= 1.25;
  }
  reach_cells_ = wide ? static_cast<int>(std::ceil((2.0 * max_radius_ + skin_) / grid_.cell_size - 1e-12)) : 1;
  grid_.origin = lower;
  for (int a = 0; a < 3; ++a)
    grid_.dims[a] = static_cast<int>(std::floor(extent[a] / grid_.cell_size)) + 1;
  // longest extent varies slowest: slabs of slots along it for the threads
  grid_.order = {0, 1, 2};
  std::stable_sort(grid_.order.begin(), grid_.order.end(),
                   [&](int a, int b) { return extent[a] > extent[b]; });

  const std::size_t n_cells = grid_.n_cells();
  const std::size_t n_groups = distributed_ ? 2 : 1;
  cell_of_slot_.resize(n_old);
  counts_.assign(n_groups * n_cells + 1, 0);
  for (std::size_t i = 0; i < n_old; ++i) {
    if (!kept(i)) continue;
    const auto cell = static_cast<std::uint32_t>(grid_.index(grid_.coordinates(particles.position[i])) +
                                                 (i >= n_owned ? n_cells : 0));
    cell_of_slot_[i] = cell;
    ++counts_[cell + 1];
  }
  grid_.cell_start.resize(n_groups * n_cells + 1);
  std::partial_sum(counts_.begin(), counts_.end(), grid_.cell_start.begin());
  old_slot_of_new_.resize(n_new);
  new_slot_of_old_.assign(n_old, kRemovedSlot);
  std::copy(grid_.cell_start.begin(), grid_.cell_start.end() - 1, counts_.begin());
  for (std::size_t i = 0; i < n_old; ++i) {  // stable: a cell keeps the old order
    if (!kept(i)) continue;
    const std::uint32_t slot = counts_[cell_of_slot_[i]]++;
    old_slot_of_new_[slot] = static_cast<std::uint32_t>(i);
    new_slot_of_old_[i] = slot;
  }
  n_owned_ = distributed_ ? std::min(n_owned, n_new) : n_new;
}

// Active histories of the old list, renumbered, oriented i < j.
void NeighbourSearch::collect_active_history() {
  carried_.clear();
  const std::size_t n_rows = pairs_.row_start.empty() ? 0 : pairs_.row_start.size() - 1;
  if (n_rows > new_slot_of_old_.size()) return;  // the particle set was replaced
  for (std::size_t i = 0; i < n_rows; ++i) {
    for (std::uint32_t k = pairs_.row_start[i]; k < pairs_.row_start[i + 1]; ++k) {
      const ContactHistory& h = pairs_.history[k];
      if (!h.active()) continue;
      const std::uint32_t a = new_slot_of_old_[i], b = new_slot_of_old_[pairs_.partner[k]];
      if (a == kRemovedSlot || b == kRemovedSlot) continue;
      if (a < b)
        carried_.push_back({a, b, h});
      else
        carried_.push_back({b, a, h.reversed()});
    }
  }
}

void NeighbourSearch::build_rows(const ParticleStore& particles) {
  const std::size_t n = particles.size();
  const auto& pos = particles.position;
  const auto& rad = particles.radius;
  const double skin = skin_;
  const double max_radius = max_radius_;
  const CellGrid& g = grid_;
  const int o0 = g.order[0], o1 = g.order[1], o2 = g.order[2];
  // The forward offsets (the half of the cube of half-width m whose cells
  // come later in the index) for each m: with m = 1 the 13 of the classic
  // cell list, in (slow, middle, fast) axis order.
  if (forward_by_reach_.size() < static_cast<std::size_t>(reach_cells_) + 1) {
    forward_by_reach_.assign(reach_cells_ + 1, {});
    for (int m = 1; m <= reach_cells_; ++m)
      for (int a = 0; a <= m; ++a)
        for (int b = -m; b <= m; ++b)
          for (int c = -m; c <= m; ++c)
            if (a > 0 || (a == 0 && (b > 0 || (b == 0 && c > 0)))) forward_by_reach_[m].push_back({a, b, c});
  }
  // Visits the candidate partners j > i of slot i (own cell, then the forward
  // cells); `emit(j)` for each one closer than r_i + r_j + skin. Cells of
  // 2 r_max + skin: the 13 forward cells. Smaller cells (a wide grading):
  // the forward cells within m_i = ceil((r_i + r_max + skin) / h) of its
  // own. A pair is found once either way, from its lower slot: the partner
  // of a small grain lies within the small grain's reach, and a pair whose
  // partner sits in a backward cell is that partner's forward pair.
  auto visit = [&](std::size_t i, auto&& emit) {
    const auto c = g.coordinates(pos[i]);
    const std::size_t own = g.index(c);
    for (std::uint32_t j = static_cast<std::uint32_t>(i) + 1; j < g.cell_start[own + 1]; ++j) {
      const double reach = rad[i] + rad[j] + skin;
      if ((pos[j] - pos[i]).squaredNorm() < reach * reach) emit(j);
    }
    const int m = reach_cells_ == 1 ? 1
                                    : std::clamp(static_cast<int>(std::ceil((rad[i] + max_radius + skin) /
                                                                            g.cell_size - 1e-12)),
                                                 1, reach_cells_);
    for (const auto& off : forward_by_reach_[m]) {
      std::array<int, 3> nc = c;
      nc[o0] += off[0];
      nc[o1] += off[1];
      nc[o2] += off[2];
      if (nc[o0] < 0 || nc[o0] >= g.dims[o0] || nc[o1] < 0 || nc[o1] >= g.dims[o1] || nc[o2] < 0 ||
          nc[o2] >= g.dims[o2])
        continue;
      const std::size_t cell = g.index(nc);
      for (std::uint32_t j = g.cell_start[cell]; j < g.cell_start[cell + 1]; ++j) {
        const double reach = rad[i] + rad[j] + skin;
        if ((pos[j] - pos[i]).squaredNorm() < reach * reach) emit(j);
      }
    }
  };
  // A distributed rebuild: an own grain's ghost partners, in every cell
  // within its reach (all directions: a ghost has no row of its own).
  const std::size_t n_owned = n_owned_;
  const std::size_t ghost_group = g.n_cells();
  auto visit_ghosts = [&](std::size_t i, auto&& emit) {
    const auto c = g.coordinates(pos[i]);
    const int m = reach_cells_ == 1 ? 1
                                    : std::clamp(static_cast<int>(std::ceil((rad[i] + max_radius + skin) /
                                                                            g.cell_size - 1e-12)),
                                                 1, reach_cells_);
    std::array<int, 3> nc;
    for (nc[0] = std::max(0, c[0] - m); nc[0] <= std::min(g.dims[0] - 1, c[0] + m); ++nc[0])
      for (nc[1] = std::max(0, c[1] - m); nc[1] <= std::min(g.dims[1] - 1, c[1] + m); ++nc[1])
        for (nc[2] = std::max(0, c[2] - m); nc[2] <= std::min(g.dims[2] - 1, c[2] + m); ++nc[2]) {
          const std::size_t cell = ghost_group + g.index(nc);
          for (std::uint32_t j = g.cell_start[cell]; j < g.cell_start[cell + 1]; ++j) {
            const double reach = rad[i] + rad[j] + skin;
            if ((pos[j] - pos[i]).squaredNorm() < reach * reach) emit(j);
          }
        }
  };
  const bool ghosts = n_owned < n;
  pairs_.row_start.assign(n + 1, 0);
#pragma omp parallel for schedule(static) num_threads(n_threads_) if (n > 4096)
  for (std::size_t i = 0; i < n_owned; ++i) {
    std::uint32_t count = 0;
    visit(i, [&](std::uint32_t) { ++count; });
    if (ghosts) visit_ghosts(i, [&](std::uint32_t) { ++count; });
    pairs_.row_start[i + 1] = count;
  }
  std::partial_sum(pairs_.row_start.begin(), pairs_.row_start.end(), pairs_.row_start.begin());
  pairs_.partner.resize(pairs_.row_start[n]);
#pragma omp parallel for schedule(static) num_threads(n_threads_) if (n > 4096)
  for (std::size_t i = 0; i < n_owned; ++i) {
    std::uint32_t k = pairs_.row_start[i];
    visit(i, [&](std::uint32_t j) { pairs_.partner[k++] = j; });
    if (ghosts) visit_ghosts(i, [&](std::uint32_t j) { pairs_.partner[k++] = j; });
    std::sort(pairs_.partner.begin() + pairs_.row_start[i], pairs_.partner.begin() + k);
  }
}

// Puts each carried history at its pair in the new rows (both sorted by j).
void NeighbourSearch::merge_history() {
  const std::size_t n = pairs_.row_start.size() - 1;
  pairs_.history.assign(pairs_.partner.size(), ContactHistory{});
  pairs_.touching.assign(pairs_.partner.size(), 0);
  // bucket the carried entries by row, then sort each row by j
  counts_.assign(n + 1, 0);
  for (const auto& c : carried_) ++counts_[c.i + 1];
  std::partial_sum(counts_.begin(), counts_.end(), counts_.begin());
  carried_sorted_.resize(carried_.size());
  {
    std::vector<std::uint32_t>& next = cell_of_slot_;  // reuse as a cursor array
    next.assign(counts_.begin(), counts_.end() - 1);
    for (const auto& c : carried_) carried_sorted_[next[c.i]++] = c;
  }
  for (std::size_t i = 0; i < n; ++i) {
    auto first = carried_sorted_.begin() + counts_[i], last = carried_sorted_.begin() + counts_[i + 1];
    if (last - first > 1)
      std::sort(first, last, [](const CarriedPairHistory& a, const CarriedPairHistory& b) { return a.j < b.j; });
    std::uint32_t k = pairs_.row_start[i];
    const std::uint32_t k_end = pairs_.row_start[i + 1];
    for (auto it = first; it != last; ++it) {
      while (k < k_end && pairs_.partner[k] < it->j) ++k;
      if (k < k_end && pairs_.partner[k] == it->j) {
        pairs_.history[k] = it->history;
        pairs_.touching[k] = 1;
      }
      // else: the pair is out of reach (cannot touch any more): history dropped
    }
  }
}

// Only own rows are partitioned (a ghost is neither integrated nor summed);
// the halo of a range reaches the own partners beyond it, not the ghosts
// (their forces are their owners').
void NeighbourSearch::partition_rows(int n_threads) {
  const std::size_t n = n_owned_;
  n_threads = std::max(1, n_threads);
  ranges_.assign(static_cast<std::size_t>(n_threads), RowRange{});
  const double total = static_cast<double>(pairs_.partner.size()) + static_cast<double>(n);
  std::size_t row = 0;
  for (int t = 0; t < n_threads; ++t) {
    RowRange& r = ranges_[static_cast<std::size_t>(t)];
    r.begin = static_cast<std::uint32_t>(row);
    // rows until this thread's share of (pairs + rows) is reached
    const double target = total * (t + 1) / n_threads;
    while (row < n && (t == n_threads - 1 ||
                       static_cast<double>(pairs_.row_start[row + 1]) + static_cast<double>(row + 1) <= target))
      ++row;
    r.end = static_cast<std::uint32_t>(row);
    r.halo_end = r.end;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      std::uint32_t last = pairs_.row_start[i + 1];
      while (last > pairs_.row_start[i] && pairs_.partner[last - 1] >= n) --last;  // ghosts
      if (last > pairs_.row_start[i]) r.halo_end = std::max(r.halo_end, pairs_.partner[last - 1] + 1);
    }
  }
}

std::size_t NeighbourSearch::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(grid_.cell_start) + bytes(pairs_.row_start) + bytes(pairs_.partner) +
         bytes(pairs_.history) + bytes(pairs_.touching) + bytes(ranges_) + bytes(reference_position_) +
         bytes(cell_of_slot_) + bytes(old_slot_of_new_) + bytes(new_slot_of_old_) +
         bytes(carried_) + bytes(carried_sorted_) + bytes(counts_);
}

}  // namespace fdcosim::dem
