#include <fdcosim/fe/pipe_monitors.hpp>
#include <fdcosim/fe/pipe_simulation.hpp>

#include <cmath>

namespace fdcosim::fe {

PipeSimulation::PipeSimulation(FeSettings settings)
    : settings_(std::move(settings)),
      model_(build_pipe_model(settings_.pipe, settings_.inertial_density())),
      solver_(model_, *settings_.material, settings_.kinematics),
      loading_(model_, settings_),
      stiffness_(model_) {
  loading_.apply_supports(solver_);
  solver_.set_damping_coefficient(damping_coefficient(settings_));
  solver_.set_local_damping(settings_.damping.local);
  const bool constant_tangent = settings_.material->is_linear() && settings_.kinematics == Kinematics::small_strain;
  recompute_every_ = settings_.timestep.recompute_every ? settings_.timestep.recompute_every
                     : constant_tangent                 ? 0
                                                        : 2000;
  solver_.set_time_step(settings_.timestep.safety * evaluate_stable_step());
  announced_stable_step_ = last_stable_step_;
}

double PipeSimulation::stable_step_bound() {
  assemble_tangent_stiffness(model_, solver_.internal_force_operator(), solver_.displacement().data(), stiffness_);
  return stable_time_step(gershgorin_eigenvalue_bound(stiffness_, model_.lumped_mass, solver_.free_dofs()));
}

double PipeSimulation::critical_step() {
  assemble_tangent_stiffness(model_, solver_.internal_force_operator(), solver_.displacement().data(), stiffness_);
  return stable_time_step(largest_eigenvalue(stiffness_, model_.lumped_mass, solver_.free_dofs()).value);
}

double PipeSimulation::evaluate_stable_step() {
  const bool bound = settings_.timestep.basis == StepBasis::bound;
  last_stable_step_ = bound ? stable_step_bound() : critical_step();
  solver_.set_stable_step(last_stable_step_, bound ? "the stable-step bound of paper eq. (10)-(11)"
                                                   : "the critical step 2/omega_max of the current tangent");
  return last_stable_step_;
}

bool PipeSimulation::advance(const double* interface_forces, bool defer_internal_force) {
  loading_.assemble(solver_.time(), interface_forces, solver_.applied_force());
  solver_.advance_kinematics();
  const bool recompute = recompute_every_ != 0 && solver_.step_count() % recompute_every_ == 0;
  if (!defer_internal_force || recompute) solver_.update_internal_force();
  if (!recompute) return false;
  const double stable = evaluate_stable_step();
  // A coupler sets the step from the stable step and its own safety: it is
  // told of every fall of the stable step by more than 1 %, so that its
  // safety holds throughout (it keeps its step when the fall does not need
  // more substeps).
  if (step_owned_by_coupler_) {
    if (stable >= 0.99 * announced_stable_step_) return false;
    announced_stable_step_ = stable;
    return true;
  }
  const double safe = settings_.timestep.safety * stable;
  if (safe >= solver_.time_step()) return false;
  solver_.set_time_step(safe);
  return true;
}

double PipeSimulation::gauge_strain() const {
  return gauge_axial_strain(model_, solver_.displacement(), settings_.output.gauge_distance);
}

double PipeSimulation::relative_out_of_balance() const {
  const double reference = solver_.applied_force_norm() + std::abs(pull_force());
  return reference > 0.0 ? solver_.out_of_balance_norm() / reference : solver_.out_of_balance_norm();
}

}  // namespace fdcosim::fe
