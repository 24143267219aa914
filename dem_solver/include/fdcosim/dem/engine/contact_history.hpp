// The state a contact carries from one step to the next: the incremental
// tangential force (paper eq. 2 and 5), the rolling moment (eq. 6–7) and, in
// YADE-compatible scenes, the twisting moment. It is zero while two bodies do
// not touch and is reset when they separate; it survives neighbour-list
// rebuilds and particle re-sorting (carried over by pair, see
// neighbour_search.hpp, and by particle for boundaries, below).
#pragma once

#include <fdcosim/dem/engine/particles.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace fdcosim::dem {

struct ContactHistory {
  /// F_T: the tangential force on body 2 is -shear_force (force on body 1 is
  /// -F_N n - shear_force, as in YADE's Law2_ScGeom6D_CohFrictPhys_CohesionMoment).
  Vec3 shear_force = Vec3::Zero();
  /// M_r: the couple on body 2 is +rolling_moment, on body 1 -rolling_moment.
  Vec3 rolling_moment = Vec3::Zero();
  /// Twisting moment along the contact normal n (couple on body 2: +twisting_moment n).
  double twisting_moment = 0.0;

  bool active() const {
    return shear_force.squaredNorm() != 0.0 || rolling_moment.squaredNorm() != 0.0 ||
           twisting_moment != 0.0;
  }
  /// The same contact seen from the other body (1 and 2 exchanged).
  ContactHistory reversed() const { return {-shear_force, -rolling_moment, twisting_moment}; }
};

/// Slot value meaning "this particle was removed".
inline constexpr std::uint32_t kRemovedSlot = std::numeric_limits<std::uint32_t>::max();

/// History kept by a boundary for each particle it touches, keyed by particle
/// slot (plus a boundary-defined feature key, e.g. a triangle index). After a
/// re-sort the keys are renumbered with `new_slot_of_old`; entries of removed
/// particles are dropped. The entries stay sorted by (slot, feature) so that a
/// lookup is a binary search and a rebuild a merge.
template <class State>
class ParticleKeyedHistory {
 public:
  struct Entry {
    std::uint32_t slot;
    std::uint32_t feature;
    State state;
  };

  /// Renumbers after a re-sort (new_slot_of_old[old] = new, or kRemovedSlot).
  void renumber(const std::vector<std::uint32_t>& new_slot_of_old) {
    std::size_t kept = 0;
    for (auto& entry : entries_) {
      // a slot past the old order's end: the particles were replaced (a state read)
      const std::uint32_t slot = entry.slot < new_slot_of_old.size() ? new_slot_of_old[entry.slot] : kRemovedSlot;
      if (slot == kRemovedSlot) continue;
      entry.slot = slot;
      entries_[kept++] = entry;
    }
    entries_.resize(kept);
    std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
      return a.slot != b.slot ? a.slot < b.slot : a.feature < b.feature;
    });
  }
  /// The state of (slot, feature), or nullptr.
  State* find(std::uint32_t slot, std::uint32_t feature) {
    auto it = std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(slot, feature),
                               [](const Entry& e, const std::pair<std::uint32_t, std::uint32_t>& k) {
                                 return e.slot != k.first ? e.slot < k.first : e.feature < k.second;
                               });
    if (it == entries_.end() || it->slot != slot || it->feature != feature) return nullptr;
    return &it->state;
  }
  std::vector<Entry>& entries() { return entries_; }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
};

}  // namespace fdcosim::dem
