// The coupler's link as every rank of a distributed DEM sees it (the
// coupler sees one DEM participant): rank 0 holds the ParticipantLink and
// speaks to the coupler; what it receives (the start, each step's dt and
// checkpoint request, the pipe surface's positions) is broadcast to the
// other ranks, and what it sends (the soil's forces, which every rank holds
// summed over the ranks after the step) goes from rank 0 alone. An error on
// rank 0's link (the coupler stopped, a broken link) reaches every rank as
// the same exception, so that none is left waiting.
//
// On one rank (not distributed) it is the ParticipantLink itself.
#pragma once

#include "fdcosim/dem/engine/communicator.hpp"
#include "fdcosim/protocol/participant_link.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace fdcosim::dem {

class RankLink {
 public:
  /// `link`: rank 0's connection to the coupler (nullptr on every other rank).
  RankLink(Communicator& communicator, std::unique_ptr<protocol::ParticipantLink> link);

  bool speaks() const { return link_ != nullptr; }
  protocol::StartInfo hello(double stable_dt);
  double dt() const { return dt_; }
  std::uint64_t n_steps() const { return n_steps_; }
  /// The coupling dt of `step` (collective).
  double dt_at(std::uint64_t step);
  /// The coupler's checkpoint request for `step`, if any (collective).
  std::optional<protocol::CheckpointRequest> checkpoint_due(std::uint64_t step);
  void report_checkpoint(std::uint64_t step, double time, const std::vector<std::filesystem::path>& files);
  struct Positions {
    std::vector<double> positions, velocities;  ///< 3V each
  };
  /// The pipe surface of `step` (collective); dt() and n_steps() are then
  /// those the coupler's message carried.
  Positions receive_positions(std::uint64_t step, double time);
  void send_forces(std::uint64_t step, double time, const std::vector<double>& forces);
  void send_timestep_update(std::uint64_t step, double time, double new_stable_dt);
  void send_done(std::uint64_t step, double time);
  void send_error(const std::string& text) noexcept;

 private:
  /// Runs `receive` on rank 0 and broadcasts how it ended: every rank then
  /// returns, or throws what rank 0 caught (PeerStopped, CouplingError, or a
  /// runtime_error with its message).
  void on_speaker(const std::function<void()>& receive);
  void broadcast_clock();

  Communicator& communicator_;
  std::unique_ptr<protocol::ParticipantLink> link_;
  double dt_ = 0.0;
  std::uint64_t n_steps_ = 0;
};

}  // namespace fdcosim::dem
