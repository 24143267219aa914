#include "fdcosim/dem/engine/wall_membrane.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fdcosim::dem {

WallMembrane::WallMembrane(std::array<double, 2> lower, std::array<double, 2> upper, double spacing)
    : lower_(lower) {
  if (!(spacing > 0.0)) {
    throw std::invalid_argument("flexible wall: node spacing must be > 0, got " + std::to_string(spacing));
  }
  for (int a = 0; a < 2; ++a) {
    const double length = upper[a] - lower[a];
    if (!(length > 0.0)) throw std::invalid_argument("flexible wall: the wall has no extent");
    cells_[a] = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(length / spacing)));
    cell_size_[a] = length / static_cast<double>(cells_[a]);
  }
  const std::size_t n = (cells_[0] + 1) * (cells_[1] + 1);
  offset_.assign(n, 0.0);
  speed_.assign(n, 0.0);
  force_.assign(n, 0.0);
  stiffness_.assign(n, 0.0);
  weight_.assign(n, 0.0);
  speed_sum_.assign(n, 0.0);
  offset_at_rebuild_.assign(n, 0.0);
  // The hat function of a node integrates to the cell area times 1/4 per
  // cell it touches: 1 inside, 1/2 on an edge, 1/4 at a corner.
  area_fraction_.assign(n, 0.0);
  const double per_cell_corner = 0.25 / static_cast<double>(cells_[0] * cells_[1]);
  for (std::size_t j = 0; j < cells_[1]; ++j)
    for (std::size_t i = 0; i < cells_[0]; ++i)
      for (std::size_t dj = 0; dj < 2; ++dj)
        for (std::size_t di = 0; di < 2; ++di) area_fraction_[node_index(i + di, j + dj)] += per_cell_corner;
}

std::array<double, 2> WallMembrane::node_position(std::size_t k) const {
  const std::size_t i = k % (cells_[0] + 1), j = k / (cells_[0] + 1);
  return {lower_[0] + cell_size_[0] * double(i), lower_[1] + cell_size_[1] * double(j)};
}

WallMembrane::Weights WallMembrane::weights(double u, double v) const {
  std::array<std::size_t, 2> cell{};
  std::array<double, 2> xi{};
  const std::array<double, 2> point{u, v};
  for (int a = 0; a < 2; ++a) {
    const double s = std::clamp((point[a] - lower_[a]) / cell_size_[a], 0.0, double(cells_[a]));
    cell[a] = std::min(static_cast<std::size_t>(s), cells_[a] - 1);
    xi[a] = s - double(cell[a]);
  }
  Weights w;
  w.node = {static_cast<std::uint32_t>(node_index(cell[0], cell[1])),
            static_cast<std::uint32_t>(node_index(cell[0] + 1, cell[1])),
            static_cast<std::uint32_t>(node_index(cell[0], cell[1] + 1)),
            static_cast<std::uint32_t>(node_index(cell[0] + 1, cell[1] + 1))};
  w.weight = {(1 - xi[0]) * (1 - xi[1]), xi[0] * (1 - xi[1]), (1 - xi[0]) * xi[1], xi[0] * xi[1]};
  return w;
}

double WallMembrane::offset_at(const Weights& w) const {
  double h = 0.0;
  for (int c = 0; c < 4; ++c) h += w.weight[c] * offset_[w.node[c]];
  return h;
}

double WallMembrane::speed_at(const Weights& w) const {
  double s = 0.0;
  for (int c = 0; c < 4; ++c) s += w.weight[c] * speed_[w.node[c]];
  return s;
}

double WallMembrane::max_offset() const { return *std::max_element(offset_.begin(), offset_.end()); }

void WallMembrane::clear_loads() {
  std::fill(force_.begin(), force_.end(), 0.0);
  std::fill(stiffness_.begin(), stiffness_.end(), 0.0);
  std::fill(weight_.begin(), weight_.end(), 0.0);
  std::fill(speed_sum_.begin(), speed_sum_.end(), 0.0);
}

void WallMembrane::deposit(const Weights& w, double normal_force, double stiffness, double particle_speed) {
  for (int c = 0; c < 4; ++c) {
    force_[w.node[c]] += w.weight[c] * normal_force;
    stiffness_[w.node[c]] += w.weight[c] * stiffness;
    weight_[w.node[c]] += w.weight[c];
    speed_sum_[w.node[c]] += w.weight[c] * particle_speed;
  }
}

void WallMembrane::pack_loads(std::vector<double>& values) const {
  for (const auto* loads : {&force_, &stiffness_, &weight_, &speed_sum_}) values.insert(values.end(), loads->begin(), loads->end());
}

void WallMembrane::unpack_loads(const double*& cursor) {
  for (auto* loads : {&force_, &stiffness_, &weight_, &speed_sum_})
    for (double& value : *loads) value = *cursor++;
}

double WallMembrane::advance(double dt) {
  double mean = 0.0;
  for (std::size_t k = 0; k < offset_.size(); ++k) {
    offset_[k] += dt * speed_[k];
    mean += area_fraction_[k] * offset_[k];
  }
  for (std::size_t k = 0; k < offset_.size(); ++k) {
    offset_[k] -= mean;
  }
  return mean;
}

void WallMembrane::set_speeds_to_zero() { std::fill(speed_.begin(), speed_.end(), 0.0); }

void WallMembrane::restore(const std::vector<double>& offsets, const std::vector<double>& speeds) {
  if (offsets.size() != offset_.size() || speeds.size() != speed_.size()) {
    throw std::invalid_argument("flexible wall: " + std::to_string(offsets.size()) + " node offsets for " +
                                std::to_string(offset_.size()) + " nodes");
  }
  offset_ = offsets;
  speed_ = speeds;
  offset_at_rebuild_ = offsets;
}

double WallMembrane::max_node_motion(double plane_shift) const {
  double motion = 0.0;
  for (std::size_t k = 0; k < offset_.size(); ++k)
    motion = std::max(motion, std::abs(plane_shift + offset_[k] - offset_at_rebuild_[k]));
  return motion;
}

}  // namespace fdcosim::dem
