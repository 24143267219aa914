#include "fdcosim/dem/scenes/rank_link.hpp"

#include <cstring>
#include <stdexcept>

namespace fdcosim::dem {

namespace {

enum class Outcome : int { ok = 0, peer_stopped = 1, coupling_error = 2, other = 3 };

void broadcast_doubles(Communicator& communicator, std::vector<double>& values) {
  unsigned long long size = values.size();
  communicator.broadcast(&size, sizeof size, 0);
  values.resize(size);
  if (size > 0) communicator.broadcast(values.data(), size * sizeof(double), 0);
}

template <class T>
void broadcast_vector(Communicator& communicator, std::vector<T>& values) {
  unsigned long long size = values.size();
  communicator.broadcast(&size, sizeof size, 0);
  values.resize(size);
  if (size > 0) communicator.broadcast(values.data(), size * sizeof(T), 0);
}

}  // namespace

RankLink::RankLink(Communicator& communicator, std::unique_ptr<protocol::ParticipantLink> link)
    : communicator_(communicator), link_(std::move(link)) {
  if ((communicator.rank() == 0) != (link_ != nullptr))
    throw std::logic_error("RankLink: rank 0, and only rank 0, holds the link to the coupler");
}

void RankLink::on_speaker(const std::function<void()>& receive) {
  Outcome outcome = Outcome::ok;
  std::string message;
  std::exception_ptr caught;
  if (link_) {
    try {
      receive();
    } catch (const protocol::PeerStopped& e) {
      outcome = Outcome::peer_stopped, message = e.reason(), caught = std::current_exception();
    } catch (const protocol::CouplingError& e) {
      outcome = Outcome::coupling_error, message = e.what(), caught = std::current_exception();
    } catch (const std::exception& e) {
      outcome = Outcome::other, message = e.what(), caught = std::current_exception();
    }
  }
  if (!communicator_.distributed()) {
    if (caught) std::rethrow_exception(caught);
    return;
  }
  int code = static_cast<int>(outcome);
  communicator_.broadcast(&code, sizeof code, 0);
  if (code == 0) return;
  communicator_.broadcast(message, 0);
  if (caught) std::rethrow_exception(caught);
  switch (static_cast<Outcome>(code)) {
    case Outcome::peer_stopped: throw protocol::PeerStopped(message);
    case Outcome::coupling_error: throw protocol::CouplingError(message);
    default: throw CollectiveError(message + " (rank 0)");
  }
}

void RankLink::broadcast_clock() {
  if (link_) {
    dt_ = link_->dt();
    n_steps_ = link_->n_steps();
  }
  communicator_.broadcast(&dt_, sizeof dt_, 0);
  communicator_.broadcast(&n_steps_, sizeof n_steps_, 0);
}

protocol::StartInfo RankLink::hello(double stable_dt) {
  protocol::StartInfo start;
  on_speaker([&] { start = link_->hello(stable_dt, nullptr); });
  if (communicator_.distributed()) {
    communicator_.broadcast(&start.dt, sizeof start.dt, 0);
    communicator_.broadcast(&start.end_time, sizeof start.end_time, 0);
    communicator_.broadcast(&start.timeout, sizeof start.timeout, 0);
    communicator_.broadcast(&start.n_steps, sizeof start.n_steps, 0);
    communicator_.broadcast(&start.subcycles, sizeof start.subcycles, 0);
    communicator_.broadcast(&start.n_vertices, sizeof start.n_vertices, 0);
    communicator_.broadcast(start.output_dir, 0);
    broadcast_vector(communicator_, start.triangles);
    broadcast_doubles(communicator_, start.vertex_coordinates);
    broadcast_doubles(communicator_, start.vertex_masses);
    communicator_.broadcast(&start.resume_step, sizeof start.resume_step, 0);
    communicator_.broadcast(&start.resume_time, sizeof start.resume_time, 0);
    communicator_.broadcast(start.resume_file, 0);
  }
  broadcast_clock();
  return start;
}

double RankLink::dt_at(std::uint64_t step) {
  double dt = link_ ? link_->dt_at(step) : 0.0;
  communicator_.broadcast(&dt, sizeof dt, 0);
  return dt;
}

std::optional<protocol::CheckpointRequest> RankLink::checkpoint_due(std::uint64_t step) {
  std::optional<protocol::CheckpointRequest> request;
  on_speaker([&] { request = link_->checkpoint_due(step); });
  if (!communicator_.distributed()) return request;
  int due = request ? 1 : 0;
  communicator_.broadcast(&due, sizeof due, 0);
  if (!due) return std::nullopt;
  if (!request) request.emplace();
  communicator_.broadcast(&request->step, sizeof request->step, 0);
  communicator_.broadcast(request->directory, 0);
  return request;
}

void RankLink::report_checkpoint(std::uint64_t step, double time, const std::vector<std::filesystem::path>& files) {
  on_speaker([&] { link_->report_checkpoint(step, time, files); });
}

RankLink::Positions RankLink::receive_positions(std::uint64_t step, double time) {
  Positions out;
  on_speaker([&] {
    const protocol::PositionsData p = link_->receive_positions(step, time);
    out.positions.assign(p.positions.data(), p.positions.data() + p.positions.size());
    out.velocities.assign(p.velocities.data(), p.velocities.data() + p.velocities.size());
  });
  if (communicator_.distributed()) {
    broadcast_doubles(communicator_, out.positions);
    broadcast_doubles(communicator_, out.velocities);
  }
  broadcast_clock();
  return out;
}

void RankLink::send_forces(std::uint64_t step, double time, const std::vector<double>& forces) {
  on_speaker([&] { link_->send_forces(step, time, forces); });
}

void RankLink::send_timestep_update(std::uint64_t step, double time, double new_stable_dt) {
  on_speaker([&] { link_->send_timestep_update(step, time, new_stable_dt); });
}

void RankLink::send_done(std::uint64_t step, double time) {
  on_speaker([&] { link_->send_done(step, time); });
}

void RankLink::send_error(const std::string& text) noexcept {
  if (link_) link_->send_error(text);
}

}  // namespace fdcosim::dem
