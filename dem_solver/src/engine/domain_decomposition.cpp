#include <fdcosim/dem/engine/domain_decomposition.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace fdcosim::dem {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A grain as it travels: to its new owner (migration) or as a ghost.
struct GrainRecord {
  std::uint32_t id;
  std::uint16_t material;
  double radius, inverse_mass, inverse_inertia;
  double position[3], velocity[3], angular_velocity[3];
};

// A boundary's history of a migrating grain, keyed by the grain's id.
struct BoundaryRecord {
  std::uint32_t boundary, id, feature;
  double history[7];
  double normal[3];
};

// The motion a ghost needs every step: x(t), v and ω at the half step.
constexpr std::size_t kMotionDoubles = 9;

template <class T>
void put(std::vector<char>& buffer, const T& value) {
  const std::size_t at = buffer.size();
  buffer.resize(at + sizeof(T));
  std::memcpy(buffer.data() + at, static_cast<const void*>(&value), sizeof(T));
}

template <class T>
T take(const std::vector<char>& buffer, std::size_t& at) {
  if (at + sizeof(T) > buffer.size()) throw std::runtime_error("DEM decomposition: a truncated message");
  T value;
  std::memcpy(static_cast<void*>(&value), buffer.data() + at, sizeof(T));  // T: plain data (doubles, ids)
  at += sizeof(T);
  return value;
}

GrainRecord record_of(const ParticleStore& p, std::size_t i) {
  GrainRecord r;
  r.id = p.id[i];
  r.material = p.material[i];
  r.radius = p.radius[i];
  r.inverse_mass = p.inverse_mass[i];
  r.inverse_inertia = p.inverse_inertia[i];
  for (int a = 0; a < 3; ++a) {
    r.position[a] = p.position[i][a];
    r.velocity[a] = p.velocity[i][a];
    r.angular_velocity[a] = p.angular_velocity[i][a];
  }
  return r;
}

void append(ParticleStore& p, const GrainRecord& r) {
  p.position.emplace_back(r.position[0], r.position[1], r.position[2]);
  p.velocity.emplace_back(r.velocity[0], r.velocity[1], r.velocity[2]);
  p.angular_velocity.emplace_back(r.angular_velocity[0], r.angular_velocity[1], r.angular_velocity[2]);
  p.force.emplace_back(Vec3::Zero());
  p.torque.emplace_back(Vec3::Zero());
  p.radius.push_back(r.radius);
  p.inverse_mass.push_back(r.inverse_mass);
  p.inverse_inertia.push_back(r.inverse_inertia);
  p.material.push_back(r.material);
  p.id.push_back(r.id);
}

}  // namespace

DomainDecomposition::DomainDecomposition(Communicator& communicator, const Vec3& lower, const Vec3& upper,
                                         const DecompositionSettings& settings)
    : communicator_(communicator), lower_(lower), upper_(upper), settings_(settings) {
  for (int a = 0; a < 3; ++a)
    if (!(upper[a] > lower[a]))
      throw std::invalid_argument("DomainDecomposition: the box's upper corner must lie above its lower one");
  if (!(settings.rebalance_threshold >= 1.0))
    throw std::invalid_argument("DomainDecomposition: rebalance_threshold must be >= 1");
}

void DomainDecomposition::pack_grain(std::vector<char>& buffer, const ParticleStore& particles, std::size_t slot) {
  put(buffer, record_of(particles, slot));
}

std::size_t DomainDecomposition::unpack_grains(const std::vector<char>& buffer, std::size_t at, std::size_t count,
                                               ParticleStore& particles) {
  for (std::size_t k = 0; k < count; ++k) append(particles, take<GrainRecord>(buffer, at));
  return at;
}

int DomainDecomposition::owner_of(const Vec3& position) const {
  int linear = 0;
  for (int a = 0; a < 3; ++a) {
    const auto& c = cuts_[static_cast<std::size_t>(a)];
    // the interior cuts at or below the coordinate
    const int coordinate = static_cast<int>(std::upper_bound(c.begin() + 1, c.end() - 1, position[a]) - (c.begin() + 1));
    linear = linear * dims_[a] + coordinate;
  }
  return linear;
}

// The grid of ranks: among the factorisations nx ny nz = N whose subdomains
// are at least the ghost reach wide (a ghost comes from the next rank, never
// from the one beyond), the one cutting the least area: the halo's volume,
// so the bytes each step sends. Ties go to cuts across the longer axis.
std::array<int, 3> DomainDecomposition::grid_for(const Vec3& extent, int n, double reach,
                                                 const std::array<int, 3>& given) {
  if (given != std::array<int, 3>{0, 0, 0}) {
    if (given[0] < 1 || given[1] < 1 || given[2] < 1 || given[0] * given[1] * given[2] != n) {
      std::ostringstream message;
      message << "ranks_per_axis = [" << given[0] << ", " << given[1] << ", " << given[2]
              << "]: expected three counts >= 1 whose product is the " << n << " ranks of the run";
      throw std::invalid_argument(message.str());
    }
    for (int a = 0; a < 3; ++a)
      if (given[a] > 2 && extent[a] / given[a] < reach) {
        std::ostringstream message;
        message << "ranks_per_axis = [" << given[0] << ", " << given[1] << ", " << given[2] << "]: " << given[a]
                << " subdomains across " << extent[a] << " m are narrower than the ghost reach (2 r_max + skin = "
                << reach << " m)";
        throw std::invalid_argument(message.str());
      }
    return given;
  }
  std::array<int, 3> best{0, 0, 0};
  double best_area = kInfinity;
  for (int nx = 1; nx <= n; ++nx) {
    if (n % nx) continue;
    for (int ny = 1; ny <= n / nx; ++ny) {
      if ((n / nx) % ny) continue;
      const int nz = n / nx / ny;
      const std::array<int, 3> d{nx, ny, nz};
      bool wide_enough = true;  // the inner subdomains (the outer two reach to the walls)
      for (int a = 0; a < 3; ++a)
        if (d[a] > 2 && extent[a] / d[a] < reach) wide_enough = false;
      if (!wide_enough) continue;
      const double area = (nx - 1) * extent.y() * extent.z() + (ny - 1) * extent.x() * extent.z() +
                          (nz - 1) * extent.x() * extent.y();
      if (area < best_area * (1.0 - 1e-9)) {
        best_area = area;
        best = d;
      }
    }
  }
  if (best[0] == 0) {
    std::ostringstream message;
    message << "DEM decomposition: the box " << extent.x() << " x " << extent.y() << " x " << extent.z()
            << " m cannot be cut into " << n << " subdomains each at least the ghost reach wide (2 r_max + skin = "
            << reach << " m): run on fewer ranks";
    throw std::invalid_argument(message.str());
  }
  return best;
}

void DomainDecomposition::choose_grid(double reach) {
  const std::array<int, 3> best = grid_for(upper_ - lower_, communicator_.size(), reach, settings_.ranks_per_axis);
  dims_ = best;
  int r = communicator_.rank();
  for (int a = 2; a >= 0; --a) {
    coordinates_[a] = r % dims_[a];
    r /= dims_[a];
  }
}

// Cuts at equal counts of the grains' marginal distribution along each cut
// axis (a histogram of 64 bins per subdomain over the box), then moved apart
// where an inner subdomain would be narrower than the reach.
void DomainDecomposition::balance_cuts(const ParticleStore& particles, std::size_t n_counted, bool reduce,
                                       double reach) {
  for (int a = 0; a < 3; ++a) {
    auto& cut = cuts_[static_cast<std::size_t>(a)];
    const int d = dims_[a];
    cut.assign(static_cast<std::size_t>(d) + 1, 0.0);
    cut.front() = -kInfinity;
    cut.back() = kInfinity;
    if (d == 1) continue;
    const std::size_t bins = 64 * static_cast<std::size_t>(d);
    const double lo = lower_[a], width = (upper_[a] - lower_[a]) / static_cast<double>(bins);
    std::vector<double> histogram(bins, 0.0);
    for (std::size_t i = 0; i < n_counted; ++i) {
      const double u = std::floor((particles.position[i][a] - lo) / width);
      histogram[static_cast<std::size_t>(std::clamp(u, 0.0, static_cast<double>(bins - 1)))] += 1.0;
    }
    if (reduce) communicator_.sum(histogram.data(), static_cast<int>(bins));
    double total = 0.0;
    for (double h : histogram) total += h;
    std::size_t bin = 0;
    double below = 0.0;  // grains in the bins before `bin`
    for (int k = 1; k < d; ++k) {
      const double target = total * k / d;
      while (bin + 1 < bins && below + histogram[bin] < target) below += histogram[bin++];
      const double inside = histogram[bin] > 0.0 ? std::clamp((target - below) / histogram[bin], 0.0, 1.0) : 0.5;
      cut[static_cast<std::size_t>(k)] = lo + (static_cast<double>(bin) + inside) * width;
    }
    for (int k = 2; k < d; ++k)  // inner subdomains at least the reach wide
      cut[static_cast<std::size_t>(k)] = std::max(cut[static_cast<std::size_t>(k)], cut[static_cast<std::size_t>(k) - 1] + reach);
  }
}

double DomainDecomposition::imbalance_of(std::size_t n_own) {
  double sum = static_cast<double>(n_own), max = sum;
  communicator_.sum(&sum, 1);
  communicator_.max(&max, 1);
  return sum > 0.0 ? max / (sum / size()) : 1.0;
}

void DomainDecomposition::distribute(ParticleStore& all, double reach) {
  choose_grid(reach);
  balance_cuts(all, all.size(), false, reach);  // every rank holds the whole scene: no reduction
  std::vector<char> mine(all.size(), 0);
  std::size_t n_mine = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    mine[i] = owner_of(all.position[i]) == rank();
    n_mine += mine[i];
  }
  all.compact(mine);
  imbalance_ = imbalance_of(n_mine);
  swaps_.clear();
  n_ghosts_ = 0;
}

DomainDecomposition::Redistribution DomainDecomposition::redistribute(
    ParticleStore& particles, std::size_t n_owned, const std::vector<char>* keep,
    std::vector<IdPairHistory> pair_history, const std::vector<std::vector<BoundaryHistoryEntry>>& boundary_history,
    double reach) {
  const int n_ranks = size(), me = rank();
  const std::size_t n_old = particles.size();
  // rebalance when the busiest rank is above the threshold
  bool rebalancing = false;
  {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n_owned; ++i) kept += keep == nullptr || (*keep)[i];
    imbalance_ = imbalance_of(kept);
    rebalancing = imbalance_ > settings_.rebalance_threshold;
    if (rebalancing) {
      balance_cuts(particles, n_owned, true, reach);
      ++traffic_.rebalances;
    }
  }
  // where every own grain goes
  std::vector<int> destination(n_owned, me);
  std::unordered_map<std::uint32_t, int> leaving;  // id -> rank
  for (std::size_t i = 0; i < n_owned; ++i) {
    if (keep != nullptr && !(*keep)[i]) {
      destination[i] = -1;
      continue;
    }
    destination[i] = owner_of(particles.position[i]);
    if (destination[i] != me) leaving.emplace(particles.id[i], destination[i]);
  }
  // the migrants, their contacts with grains and with the boundaries
  std::vector<std::vector<char>> send(static_cast<std::size_t>(n_ranks));
  std::vector<std::vector<GrainRecord>> grains_to(static_cast<std::size_t>(n_ranks));
  std::vector<std::vector<IdPairHistory>> pairs_to(static_cast<std::size_t>(n_ranks));
  std::vector<std::vector<BoundaryRecord>> boundary_to(static_cast<std::size_t>(n_ranks));
  for (std::size_t i = 0; i < n_owned; ++i)
    if (destination[i] >= 0 && destination[i] != me) grains_to[destination[i]].push_back(record_of(particles, i));
  if (!leaving.empty()) {
    for (const auto& entry : pair_history) {
      const auto a = leaving.find(entry.id_a), b = leaving.find(entry.id_b);
      if (a != leaving.end()) pairs_to[a->second].push_back(entry);
      if (b != leaving.end() && (a == leaving.end() || b->second != a->second)) pairs_to[b->second].push_back(entry);
    }
    for (std::size_t k = 0; k < boundary_history.size(); ++k)
      for (const auto& entry : boundary_history[k]) {
        if (entry.slot >= n_owned || destination[entry.slot] < 0 || destination[entry.slot] == me) continue;
        BoundaryRecord r;
        r.boundary = static_cast<std::uint32_t>(k);
        r.id = particles.id[entry.slot];
        r.feature = entry.feature;
        const ContactHistory& h = entry.history;
        const double values[7] = {h.shear_force.x(), h.shear_force.y(), h.shear_force.z(), h.rolling_moment.x(),
                                  h.rolling_moment.y(), h.rolling_moment.z(), h.twisting_moment};
        std::copy(values, values + 7, r.history);
        for (int a = 0; a < 3; ++a) r.normal[a] = entry.normal[a];
        boundary_to[destination[entry.slot]].push_back(r);
      }
  }
  for (int r = 0; r < n_ranks; ++r) {
    auto& buffer = send[static_cast<std::size_t>(r)];
    if (grains_to[r].empty()) continue;
    put(buffer, static_cast<std::uint64_t>(grains_to[r].size()));
    for (const auto& g : grains_to[r]) put(buffer, g);
    put(buffer, static_cast<std::uint64_t>(pairs_to[r].size()));
    for (const auto& h : pairs_to[r]) put(buffer, h);
    put(buffer, static_cast<std::uint64_t>(boundary_to[r].size()));
    for (const auto& b : boundary_to[r]) put(buffer, b);
  }
  std::vector<std::vector<char>> received;
  communicator_.all_to_all(send, received, traffic_.migration);

  // this rank's grains: those that stay, in their order, then the arrivals
  Redistribution out;
  out.slot_of_old.assign(n_old, kRemovedSlot);
  std::vector<char> stays(n_old, 0);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n_owned; ++i)
    if (destination[i] == me) {
      stays[i] = 1;
      out.slot_of_old[i] = next++;
    }
  particles.compact(stays);
  out.arrived.assign(boundary_history.size(), {});
  std::vector<BoundaryRecord> arrived_boundary;
  for (int r = 0; r < n_ranks; ++r) {
    const auto& buffer = received[static_cast<std::size_t>(r)];
    if (r == me || buffer.empty()) continue;
    std::size_t at = 0;
    const auto n_grains = take<std::uint64_t>(buffer, at);
    for (std::uint64_t g = 0; g < n_grains; ++g) append(particles, take<GrainRecord>(buffer, at));
    const auto n_pairs = take<std::uint64_t>(buffer, at);
    for (std::uint64_t k = 0; k < n_pairs; ++k) pair_history.push_back(take<IdPairHistory>(buffer, at));
    const auto n_boundary = take<std::uint64_t>(buffer, at);
    for (std::uint64_t k = 0; k < n_boundary; ++k) arrived_boundary.push_back(take<BoundaryRecord>(buffer, at));
    traffic_.migrated += n_grains;
  }
  out.n_owned = particles.size();
  if (rebalancing) {  // the imbalance the new cuts left
    imbalance_ = imbalance_of(out.n_owned);
  }

  exchange_ghosts(particles, reach);

  // ids -> slots of the new store
  std::unordered_map<std::uint32_t, std::uint32_t> slot_of_id;
  slot_of_id.reserve(particles.size() * 2);
  for (std::uint32_t i = 0; i < particles.size(); ++i) slot_of_id.emplace(particles.id[i], i);
  std::sort(pair_history.begin(), pair_history.end(), [](const IdPairHistory& x, const IdPairHistory& y) {
    return x.id_a != y.id_a ? x.id_a < y.id_a : x.id_b < y.id_b;
  });
  for (std::size_t k = 0; k < pair_history.size(); ++k) {
    const auto& entry = pair_history[k];
    if (k > 0 && pair_history[k - 1].id_a == entry.id_a && pair_history[k - 1].id_b == entry.id_b) continue;
    const auto a = slot_of_id.find(entry.id_a), b = slot_of_id.find(entry.id_b);
    if (a == slot_of_id.end() || b == slot_of_id.end()) continue;  // out of reach of every own grain
    if (a->second >= out.n_owned && b->second >= out.n_owned) continue;  // two ghosts: their owners' contact
    if (a->second < b->second)
      out.pair_history.push_back({a->second, b->second, entry.history});
    else
      out.pair_history.push_back({b->second, a->second, entry.history.reversed()});
  }
  for (const auto& r : arrived_boundary) {
    if (r.boundary >= out.arrived.size()) throw std::runtime_error("DEM decomposition: a history of an unknown boundary");
    BoundaryHistoryEntry entry;
    entry.slot = slot_of_id.at(r.id);
    entry.feature = r.feature;
    entry.history.shear_force = Vec3(r.history[0], r.history[1], r.history[2]);
    entry.history.rolling_moment = Vec3(r.history[3], r.history[4], r.history[5]);
    entry.history.twisting_moment = r.history[6];
    entry.normal = Vec3(r.normal[0], r.normal[1], r.normal[2]);
    out.arrived[r.boundary].push_back(entry);
  }
  return out;
}

// Axis by axis, each rank sends the grains within `reach` of its lower face
// to the rank below and those within reach of its upper face to the rank
// above, the ghosts of the axes before included (a corner's grains come in
// two hops); both lists of an axis are chosen before either exchange.
void DomainDecomposition::exchange_ghosts(ParticleStore& particles, double reach) {
  swaps_.clear();
  const std::size_t n_own = particles.size();
  for (int a = 0; a < 3; ++a) {
    if (dims_[a] == 1) continue;
    const auto& cut = cuts_[static_cast<std::size_t>(a)];
    const int c = coordinates_[a];
    const double lo = cut[static_cast<std::size_t>(c)], hi = cut[static_cast<std::size_t>(c) + 1];
    auto neighbour = [&](int offset) {
      if (c + offset < 0 || c + offset >= dims_[a]) return Communicator::kNoRank;
      std::array<int, 3> coordinates = coordinates_;
      coordinates[a] += offset;
      return (coordinates[0] * dims_[1] + coordinates[1]) * dims_[2] + coordinates[2];
    };
    Swap down, up;
    down.to = neighbour(-1), down.from = neighbour(+1);
    up.to = neighbour(+1), up.from = neighbour(-1);
    const std::size_t n_present = particles.size();
    for (std::uint32_t i = 0; i < n_present; ++i) {
      const double x = particles.position[i][a];
      if (down.to != Communicator::kNoRank && x < lo + reach) down.send_slots.push_back(i);
      if (up.to != Communicator::kNoRank && x >= hi - reach) up.send_slots.push_back(i);
    }
    for (Swap* swap : {&down, &up}) {
      send_buffer_.clear();
      for (std::uint32_t i : swap->send_slots) put(send_buffer_, record_of(particles, i));
      std::vector<char> received;
      communicator_.exchange(swap->to, send_buffer_, swap->from, received, traffic_.ghosts);
      if (received.size() % sizeof(GrainRecord) != 0) throw std::runtime_error("DEM decomposition: a torn ghost message");
      std::size_t at = 0;
      while (at < received.size()) {
        swap->receive_slots.push_back(static_cast<std::uint32_t>(particles.size()));
        append(particles, take<GrainRecord>(received, at));
      }
      swaps_.push_back(std::move(*swap));
    }
  }
  n_ghosts_ = particles.size() - n_own;
}

void DomainDecomposition::renumber(const std::vector<std::uint32_t>& new_slot_of_old) {
  for (auto& swap : swaps_) {
    for (auto& s : swap.send_slots) s = new_slot_of_old[s];
    for (auto& s : swap.receive_slots) s = new_slot_of_old[s];
  }
}

void DomainDecomposition::forward(ParticleStore& particles) {
  for (const auto& swap : swaps_) {
    send_buffer_.resize(swap.send_slots.size() * kMotionDoubles * sizeof(double));
    double* out = reinterpret_cast<double*>(send_buffer_.data());
    for (std::uint32_t i : swap.send_slots) {
      const Vec3 &x = particles.position[i], &v = particles.velocity[i], &w = particles.angular_velocity[i];
      out[0] = x.x(), out[1] = x.y(), out[2] = x.z();
      out[3] = v.x(), out[4] = v.y(), out[5] = v.z();
      out[6] = w.x(), out[7] = w.y(), out[8] = w.z();
      out += kMotionDoubles;
    }
    receive_buffer_.resize(swap.receive_slots.size() * kMotionDoubles * sizeof(double));
    communicator_.exchange_known(swap.to, send_buffer_.data(), send_buffer_.size(), swap.from, receive_buffer_.data(),
                                 receive_buffer_.size(), traffic_.halo);
    const double* in = reinterpret_cast<const double*>(receive_buffer_.data());
    for (std::uint32_t i : swap.receive_slots) {
      particles.position[i] = Vec3(in[0], in[1], in[2]);
      particles.velocity[i] = Vec3(in[3], in[4], in[5]);
      particles.angular_velocity[i] = Vec3(in[6], in[7], in[8]);
      in += kMotionDoubles;
    }
  }
}

}  // namespace fdcosim::dem
