// Explicit dynamics of the pipe, paper eq. (9):
//     K x + c M x' + M x'' = P,
// with the lumped (diagonal) mass M, mass-proportional damping c (1/s) and
// the internal force f_int(x) in place of K x, so nonlinear materials and
// finite strains need nothing else. Central differences with the damping
// term taken at mid-step:
//     v_{n+1/2} = ((1 - c dt_n/2) v_{n-1/2} + dt_n M^-1 (P_n - f_int(u_n))) / (1 + c dt_n/2)
//     u_{n+1}   = u_n + dt_{n+1/2} v_{n+1/2},   dt_n = (dt_{n-1/2} + dt_{n+1/2}) / 2.
// This treatment leaves the undamped stability limit dt <= 2 / omega_max
// (eq. 10) unchanged for any c >= 0.
//
// Optionally Cundall's local non-viscous damping acts on top (see
// set_local_damping): the dynamic-relaxation damping of YADE's grains, which
// the pipe needs where it rings against them (cases/pullout_*).
//
// Prescribed degrees of freedom follow a displacement history; the force
// that holds them (the reaction) is f_int - P there (quasi-static: the face
// inertia M a is excluded; it is zero at constant pull speed).
//
// Energies are tracked for checks: kinetic, internal (work of f_int, exact
// for a linear material), work of the applied forces (external loads plus the
// actuator force at prescribed dofs, trapezoidal rule) and damping losses.
// A kinetic energy (at the last half step, which the work up to t_n has paid
// for) beyond ten times the work ever put into the pipe cannot come from the
// physics: the step is unstable and step() throws.
#pragma once

#include <fdcosim/fe/internal_force.hpp>
#include <fdcosim/fe/pipe_model.hpp>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fdcosim::fe {

class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EnergyBalance {
  double kinetic = 0.0;
  double internal = 0.0;
  double applied_work = 0.0;
  /// The part of applied_work that the loads P did (the soil's forces in a
  /// coupled run); the rest is the actuators' (the pull).
  double load_work = 0.0;
  double damping_loss = 0.0;
  double initial = 0.0;  // kinetic + internal at t = 0
  /// kinetic + internal + damping - work - initial: zero up to time-discretisation error.
  double residual() const { return kinetic + internal + damping_loss - applied_work - initial; }
};

class ExplicitSolver {
 public:
  ExplicitSolver(const PipeModel& model, const Material& material, Kinematics kinematics);
  ExplicitSolver(const ExplicitSolver&) = delete;  // refers to the model: not copyable
  ExplicitSolver& operator=(const ExplicitSolver&) = delete;

  // ---- set-up (before the first step) ----
  /// Mass-proportional damping coefficient c of eq. (9), 1/s.
  void set_damping_coefficient(double c) { damping_ = c; }
  /// Local non-viscous (Cundall) damping coefficient, 0 <= local < 1: each
  /// unbalanced nodal force component is scaled by 1 -+ local depending on
  /// whether it drives or opposes the motion. It vanishes where the pipe moves
  /// without accelerating, so it damps the vibration of the pipe against the
  /// grains at any frequency without dragging a steady pull.
  void set_local_damping(double local);
  /// Time step for the following steps; may change between steps.
  void set_time_step(double dt);
  /// The degrees of freedom follow `displacement(t)` (m, absolute time in s).
  void prescribe(const std::vector<std::size_t>& dofs, std::function<double(double)> displacement);
  /// Initial velocity (3 values per node), before the first step.
  void set_initial_velocity(const std::vector<double>& velocity);
  /// The stable step quoted in the instability error message, and what it is.
  void set_stable_step(double dt, std::string what) {
    stable_step_ = dt;
    stable_step_name_ = std::move(what);
    stable_step_evaluated_at_ = step_count_;
  }

  // ---- stepping ----
  /// The applied nodal forces P(t_n) used by the next step (3 per node).
  std::vector<double>& applied_force() { return applied_force_; }
  /// Advances t_n -> t_n + dt. Throws InstabilityError if the run blows up.
  void step() {
    advance_kinematics();
    update_internal_force();
  }
  /// The two halves of step(). advance_kinematics() moves u and v to t_n + dt
  /// with f_int(u_n); update_internal_force() then evaluates f_int(u_{n+1}),
  /// the costly part, which depends on nothing from outside. A coupled run
  /// sends u_{n+1} to the soil first and evaluates f_int while the soil steps
  /// (fe_solver/src/coupled_run.cpp): the same numbers as step(), with the two
  /// solvers' work overlapped. Until update_internal_force(), reaction() and
  /// the out-of-balance are not available (they throw); the next
  /// advance_kinematics() evaluates a pending f_int first.
  void advance_kinematics();
  void update_internal_force();
  bool internal_force_pending() const { return internal_force_pending_; }

  // ---- state ----
  double time() const { return time_; }
  std::size_t step_count() const { return step_count_; }
  double time_step() const { return dt_; }
  double damping_coefficient() const { return damping_; }
  double local_damping() const { return local_damping_; }
  const std::vector<double>& displacement() const { return displacement_; }
  /// Velocity at the last half step t_n - dt/2.
  const std::vector<double>& velocity() const { return velocity_; }
  const std::vector<double>& internal_force() const { return internal_force_; }
  const std::vector<std::uint8_t>& free_dofs() const { return free_; }
  const PipeModel& model() const { return model_; }
  InternalForce& internal_force_operator() { return internal_; }
  const InternalForce& internal_force_operator() const { return internal_; }

  /// Sum over `dofs` of f_int - P: the force the supports apply, N.
  double reaction(const std::vector<std::size_t>& dofs) const;
  /// || P - f_int || over the free dofs (the out-of-balance force), N.
  double out_of_balance_norm() const;
  /// || P || over the free dofs, N.
  double applied_force_norm() const;
  /// Energies at t_n (lagging the state by the step that computed them).
  const EnergyBalance& energies() const { return energies_; }

  /// Everything a step reads that earlier steps wrote, as it is between two
  /// steps (possibly with f_int pending): a checkpoint keeps it, and a
  /// solver built the same way and restored from it takes the same steps bit
  /// for bit. The set-up (model, supports, damping) is not in it: it comes
  /// from the case.
  struct State {
    std::vector<double> displacement, velocity, internal_force, applied_force;
    // The energy bookkeeping's arrays of the last step.
    std::vector<double> previous_internal_force, previous_loading, loading, previous_applied_force, last_increment,
        previous_displacement;
    double time_step = 0.0, previous_half_step = 0.0, time = 0.0;
    double stable_step = 0.0;
    std::string stable_step_name;
    std::uint64_t stable_step_evaluated_at = 0, step_count = 0;
    bool started = false, internal_force_pending = false;
    EnergyBalance energies;
    double absolute_work = 0.0, half_step_kinetic = 0.0;
    InternalForce::State internal;

    /// The solver's arrays (not `internal`'s) by name.
    std::vector<std::pair<const char*, std::vector<double>*>> arrays();
    std::vector<std::pair<const char*, const std::vector<double>*>> arrays() const;
  };
  State state() const;
  /// Throws std::invalid_argument, naming the array, if a size differs from this model's.
  void restore(const State& state);

 private:
  void check_stability() const;
  void require_internal_force(const char* what) const;

  const PipeModel& model_;
  InternalForce internal_;
  std::size_t n_dofs_;
  std::vector<double> displacement_, velocity_, internal_force_, applied_force_;
  std::vector<double> inverse_mass_;  // per dof
  std::vector<std::uint8_t> free_;
  struct Prescription {
    std::vector<std::size_t> dofs;
    std::function<double(double)> displacement;
  };
  std::vector<Prescription> prescriptions_;
  double damping_ = 0.0;
  double local_damping_ = 0.0;
  double dt_ = 0.0;
  double previous_half_step_ = 0.0;  // dt_{n-1/2}; 0 before the first step
  double time_ = 0.0;
  double stable_step_ = 0.0;
  std::string stable_step_name_;
  std::size_t stable_step_evaluated_at_ = 0;
  std::size_t step_count_ = 0;
  bool started_ = false;
  bool internal_force_pending_ = false;

  // Bookkeeping of the energy balance.
  std::vector<double> previous_internal_force_, previous_loading_, loading_, previous_applied_force_;
  std::vector<double> last_increment_, previous_displacement_;
  EnergyBalance energies_;
  double absolute_work_ = 0.0;
  double half_step_kinetic_ = 0.0;  // (1/2) v_{n-1/2} M v_{n-1/2}, for the stability check
};

}  // namespace fdcosim::fe
