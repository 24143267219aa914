#include <fdcosim/dem/engine/material.hpp>

#include <stdexcept>

namespace fdcosim::dem {

std::uint16_t MaterialTable::add(const Material& material, const PairProperties& defaults) {
  const std::size_t n_old = materials_.size();
  if (n_old >= 65535) throw std::length_error("MaterialTable: too many materials");
  std::vector<PairProperties> pairs((n_old + 1) * (n_old + 1), defaults);
  for (std::size_t a = 0; a < n_old; ++a)
    for (std::size_t b = 0; b < n_old; ++b) pairs[a * (n_old + 1) + b] = pairs_[a * n_old + b];
  pairs_ = std::move(pairs);
  materials_.push_back(material);
  return static_cast<std::uint16_t>(n_old);
}

void MaterialTable::set_pair(std::uint16_t a, std::uint16_t b, const PairProperties& properties) {
  if (a >= materials_.size() || b >= materials_.size())
    throw std::out_of_range("MaterialTable::set_pair: no such material");
  pairs_[static_cast<std::size_t>(a) * materials_.size() + b] = properties;
  pairs_[static_cast<std::size_t>(b) * materials_.size() + a] = properties;
}

std::uint16_t MaterialTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < materials_.size(); ++i)
    if (materials_[i].name == name) return static_cast<std::uint16_t>(i);
  throw std::out_of_range("no material named '" + name + "'");
}

bool MaterialTable::any_rolling() const {
  for (const auto& p : pairs_)
    if (p.rolling) return true;
  return false;
}

bool MaterialTable::any_twisting() const {
  for (const auto& p : pairs_)
    if (p.twisting) return true;
  return false;
}

}  // namespace fdcosim::dem
