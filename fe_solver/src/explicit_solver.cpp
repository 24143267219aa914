#include <fdcosim/fe/explicit_solver.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fdcosim::fe {

ExplicitSolver::ExplicitSolver(const PipeModel& model, const Material& material, Kinematics kinematics)
    : model_(model),
      internal_(model, material, kinematics),
      n_dofs_(model.n_dofs()),
      displacement_(n_dofs_, 0.0),
      velocity_(n_dofs_, 0.0),
      internal_force_(n_dofs_, 0.0),
      applied_force_(n_dofs_, 0.0),
      inverse_mass_(n_dofs_),
      free_(n_dofs_, 1),
      previous_internal_force_(n_dofs_, 0.0),
      previous_loading_(n_dofs_, 0.0),
      loading_(n_dofs_, 0.0),
      previous_applied_force_(n_dofs_, 0.0),
      last_increment_(n_dofs_, 0.0),
      previous_displacement_(n_dofs_, 0.0) {
  for (std::size_t d = 0; d < n_dofs_; ++d) inverse_mass_[d] = 1.0 / model.lumped_mass[d / 3];
}

void ExplicitSolver::set_local_damping(double local) {
  if (!(local >= 0.0 && local < 1.0)) throw std::invalid_argument("explicit solver: local damping must be in [0, 1)");
  local_damping_ = local;
}

void ExplicitSolver::set_time_step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("explicit solver: time step must be > 0");
  dt_ = dt;
}

void ExplicitSolver::prescribe(const std::vector<std::size_t>& dofs, std::function<double(double)> displacement) {
  if (started_) throw std::logic_error("explicit solver: prescribe() after the first step");
  for (std::size_t d : dofs) {
    if (d >= n_dofs_) throw std::out_of_range("explicit solver: prescribed dof out of range");
    free_[d] = 0;
    displacement_[d] = displacement(0.0);
  }
  prescriptions_.push_back({dofs, std::move(displacement)});
}

void ExplicitSolver::set_initial_velocity(const std::vector<double>& velocity) {
  if (started_ || velocity.size() != n_dofs_) throw std::logic_error("explicit solver: bad initial velocity");
  velocity_ = velocity;
}

void ExplicitSolver::advance_kinematics() {
  if (internal_force_pending_) update_internal_force();
  if (!(dt_ > 0.0)) throw std::logic_error("explicit solver: set_time_step() before step()");
  if (!started_) {
    internal_.compute(displacement_.data(), internal_force_.data());
    double kinetic = 0.0;
    for (std::size_t d = 0; d < n_dofs_; ++d) kinetic += 0.5 * velocity_[d] * velocity_[d] / inverse_mass_[d];
    energies_.initial = kinetic;  // strain energy is counted from u_0 by the work of f_int
    started_ = true;
  }
  const double dt_next = dt_;
  const double dt_n = 0.5 * (previous_half_step_ + dt_next);  // dt_0 = dt/2: v_0 is given at t = 0
  const double damping_minus = 1.0 - 0.5 * damping_ * dt_n;
  const double damping_plus = 1.0 / (1.0 + 0.5 * damping_ * dt_n);
  const double t_next = time_ + dt_next;
  previous_displacement_ = displacement_;

  double kinetic = 0.0, damping_power = 0.0;
  half_step_kinetic_ = 0.0;  // at v_{n-1/2}: paid for by the work up to t_n
  for (std::size_t d = 0; d < n_dofs_; ++d) half_step_kinetic_ += 0.5 * velocity_[d] * velocity_[d] / inverse_mass_[d];
  for (std::size_t d = 0; d < n_dofs_; ++d) {
    if (!free_[d]) continue;
    const double v_old = velocity_[d];
    damping_power += damping_ * v_old * v_old / inverse_mass_[d];
    double force = applied_force_[d] - internal_force_[d];
    if (local_damping_ > 0.0) {
      // Cundall's local damping, as YADE's NewtonIntegrator: the unbalanced
      // force loses the fraction `local` when it drives the motion and gains
      // it when it opposes it (sign taken at the mid-step velocity estimate).
      const double v_estimate = v_old + 0.5 * dt_n * force * inverse_mass_[d];
      const double power = force * v_estimate;
      const double removed = local_damping_ * force * double((power > 0.0) - (power < 0.0));
      force -= removed;
      damping_power += removed * v_old;
    }
    const double acceleration = force * inverse_mass_[d];
    velocity_[d] = (damping_minus * v_old + dt_n * acceleration) * damping_plus;
    displacement_[d] += dt_next * velocity_[d];
    loading_[d] = applied_force_[d];
    const double v_mid = 0.5 * (v_old + velocity_[d]);
    kinetic += 0.5 * v_mid * v_mid / inverse_mass_[d];
  }
  for (const Prescription& p : prescriptions_)
    for (std::size_t d : p.dofs) {
      const double v_old = velocity_[d];
      const double u_next = p.displacement(t_next);
      velocity_[d] = (u_next - displacement_[d]) / dt_next;
      displacement_[d] = u_next;
      // The actuator applies f_int + M a in total there (the load P included).
      loading_[d] = internal_force_[d] + (velocity_[d] - v_old) / dt_n / inverse_mass_[d];
      const double v_mid = 0.5 * (v_old + velocity_[d]);
      kinetic += 0.5 * v_mid * v_mid / inverse_mass_[d];
    }
  // Energies at t_n; the work over [t_{n-1}, t_n] by the trapezoidal rule.
  if (step_count_ > 0) {
    double internal_work = 0.0, applied_work = 0.0, load_work = 0.0;
    for (std::size_t d = 0; d < n_dofs_; ++d) {
      internal_work += 0.5 * (previous_internal_force_[d] + internal_force_[d]) * last_increment_[d];
      applied_work += 0.5 * (previous_loading_[d] + loading_[d]) * last_increment_[d];
      load_work += 0.5 * (previous_applied_force_[d] + applied_force_[d]) * last_increment_[d];
    }
    energies_.internal += internal_work;
    energies_.applied_work += applied_work;
    energies_.load_work += load_work;
    absolute_work_ += std::abs(applied_work);
    energies_.damping_loss += damping_power * previous_half_step_;
  }
  energies_.kinetic = kinetic;
  check_stability();

  for (std::size_t d = 0; d < n_dofs_; ++d) last_increment_[d] = displacement_[d] - previous_displacement_[d];
  previous_loading_.swap(loading_);
  previous_internal_force_.swap(internal_force_);
  previous_applied_force_ = applied_force_;
  previous_half_step_ = dt_next;
  time_ = t_next;
  ++step_count_;
  internal_force_pending_ = true;
}

void ExplicitSolver::update_internal_force() {
  if (!internal_force_pending_) return;
  internal_.compute(displacement_.data(), internal_force_.data());
  internal_force_pending_ = false;
}

void ExplicitSolver::require_internal_force(const char* what) const {
  if (internal_force_pending_)
    throw std::logic_error(std::string("explicit solver: ") + what +
                           " before update_internal_force() (f_int(u_n) is not evaluated yet)");
}

void ExplicitSolver::check_stability() const {
  const double limit = 10.0 * (absolute_work_ + energies_.initial) + 1e-300;
  // (the energy test from the second step on: before it no work is counted)
  if (std::isfinite(half_step_kinetic_) && (step_count_ == 0 || half_step_kinetic_ <= limit)) return;
  std::ostringstream message;
  if (!std::isfinite(half_step_kinetic_)) {
    // A NaN or Inf: name the first node where it is (a velocity, or the
    // applied force that made it: a NaN from outside, e.g. the coupling).
    for (std::size_t d = 0; d < n_dofs_; ++d) {
      if (std::isfinite(velocity_[d]) && std::isfinite(applied_force_[d]) && std::isfinite(displacement_[d]))
        continue;
      const char axis = "xyz"[d % 3];
      message << "explicit FE state became non-finite at step " << step_count_ << " (t = " << time_ << " s): node "
              << d / 3 << ", component " << axis << ": displacement " << displacement_[d] << " m, velocity "
              << velocity_[d] << " m/s, applied force " << applied_force_[d] << " N, internal force "
              << internal_force_[d] << " N; "
              << (std::isfinite(applied_force_[d]) ? "the integration blew up (check dt against the stable step)"
                                                   : "the applied (interface or load) force was not finite");
      throw InstabilityError(message.str());
    }
  }
  message << "explicit FE integration is unstable at step " << step_count_ << " (t = " << time_
          << " s): kinetic energy " << half_step_kinetic_ << " J exceeds ten times the work put into the pipe ("
          << absolute_work_ + energies_.initial << " J); time step dt = " << dt_ << " s";
  if (stable_step_ > 0.0)
    message << " = " << dt_ / stable_step_ << " x " << stable_step_name_ << " (" << stable_step_
            << " s, evaluated at step " << stable_step_evaluated_at_ << ")";
  message << ". Lower [fe.timestep] safety (in a coupled run, [coupling] safety), re-evaluate the stable step more "
             "often if the material stiffens ([fe.timestep] recompute_every), or check the material and mesh.";
  throw InstabilityError(message.str());
}

ExplicitSolver::State ExplicitSolver::state() const {
  State s;
  s.displacement = displacement_;
  s.velocity = velocity_;
  s.internal_force = internal_force_;
  s.applied_force = applied_force_;
  s.previous_internal_force = previous_internal_force_;
  s.previous_loading = previous_loading_;
  s.loading = loading_;
  s.previous_applied_force = previous_applied_force_;
  s.last_increment = last_increment_;
  s.previous_displacement = previous_displacement_;
  s.time_step = dt_;
  s.previous_half_step = previous_half_step_;
  s.time = time_;
  s.stable_step = stable_step_;
  s.stable_step_name = stable_step_name_;
  s.stable_step_evaluated_at = stable_step_evaluated_at_;
  s.step_count = step_count_;
  s.started = started_;
  s.internal_force_pending = internal_force_pending_;
  s.energies = energies_;
  s.absolute_work = absolute_work_;
  s.half_step_kinetic = half_step_kinetic_;
  s.internal = internal_.state();
  return s;
}

std::vector<std::pair<const char*, std::vector<double>*>> ExplicitSolver::State::arrays() {
  return {{"displacement", &displacement},
          {"velocity", &velocity},
          {"internal_force", &internal_force},
          {"applied_force", &applied_force},
          {"previous_internal_force", &previous_internal_force},
          {"previous_loading", &previous_loading},
          {"loading", &loading},
          {"previous_applied_force", &previous_applied_force},
          {"last_increment", &last_increment},
          {"previous_displacement", &previous_displacement}};
}

std::vector<std::pair<const char*, const std::vector<double>*>> ExplicitSolver::State::arrays() const {
  std::vector<std::pair<const char*, const std::vector<double>*>> out;
  for (const auto& [name, values] : const_cast<State&>(*this).arrays()) out.emplace_back(name, values);
  return out;
}

void ExplicitSolver::restore(const State& s) {
  for (const auto& [name, values] : s.arrays())
    if (values->size() != n_dofs_)
      throw std::invalid_argument(std::string("explicit solver state: ") + name + " has " +
                                  std::to_string(values->size()) + " values, the model " + std::to_string(n_dofs_) +
                                  " dofs");
  internal_.restore(s.internal);
  displacement_ = s.displacement;
  velocity_ = s.velocity;
  internal_force_ = s.internal_force;
  applied_force_ = s.applied_force;
  previous_internal_force_ = s.previous_internal_force;
  previous_loading_ = s.previous_loading;
  loading_ = s.loading;
  previous_applied_force_ = s.previous_applied_force;
  last_increment_ = s.last_increment;
  previous_displacement_ = s.previous_displacement;
  dt_ = s.time_step;
  previous_half_step_ = s.previous_half_step;
  time_ = s.time;
  stable_step_ = s.stable_step;
  stable_step_name_ = s.stable_step_name;
  stable_step_evaluated_at_ = std::size_t(s.stable_step_evaluated_at);
  step_count_ = std::size_t(s.step_count);
  started_ = s.started;
  internal_force_pending_ = s.internal_force_pending;
  energies_ = s.energies;
  absolute_work_ = s.absolute_work;
  half_step_kinetic_ = s.half_step_kinetic;
}

double ExplicitSolver::reaction(const std::vector<std::size_t>& dofs) const {
  require_internal_force("reaction()");
  double sum = 0.0;
  for (std::size_t d : dofs) sum += internal_force_[d] - applied_force_[d];
  return sum;
}

double ExplicitSolver::out_of_balance_norm() const {
  require_internal_force("out_of_balance_norm()");
  double sum = 0.0;
  for (std::size_t d = 0; d < n_dofs_; ++d)
    if (free_[d]) sum += (applied_force_[d] - internal_force_[d]) * (applied_force_[d] - internal_force_[d]);
  return std::sqrt(sum);
}

double ExplicitSolver::applied_force_norm() const {
  double sum = 0.0;
  for (std::size_t d = 0; d < n_dofs_; ++d)
    if (free_[d]) sum += applied_force_[d] * applied_force_[d];
  return std::sqrt(sum);
}

}  // namespace fdcosim::fe
