// One pipe ready to run: the model built from the settings, the explicit
// solver with supports, damping and the stable step, and the loads. Used by
// the standalone run, the coupled participant, the benchmark and the tests.
//
// Call order: construct -> (optionally set_time_step) -> advance() per step.
#pragma once

#include <fdcosim/fe/explicit_solver.hpp>
#include <fdcosim/fe/fe_case.hpp>
#include <fdcosim/fe/pipe_loading.hpp>
#include <fdcosim/fe/pipe_model.hpp>
#include <fdcosim/fe/tangent_stiffness.hpp>

#include <memory>

namespace fdcosim::fe {

class PipeSimulation {
 public:
  explicit PipeSimulation(FeSettings settings);
  // The solver refers to the model and material held here: not movable.
  PipeSimulation(const PipeSimulation&) = delete;
  PipeSimulation& operator=(const PipeSimulation&) = delete;

  const FeSettings& settings() const { return settings_; }
  const PipeModel& model() const { return model_; }
  ExplicitSolver& solver() { return solver_; }
  const ExplicitSolver& solver() const { return solver_; }
  const PipeLoading& loading() const { return loading_; }

  /// Eq. (10)-(11) at the current state: 2 / sqrt(Gershgorin bound), s.
  double stable_step_bound();
  /// 2 / sqrt(true lambda_max) at the current state (Lanczos), s.
  double critical_step();
  /// The stable step on [fe.timestep] basis at the current state, s (one of
  /// the two above); kept as last_stable_step().
  double evaluate_stable_step();
  /// The step used: safety * the stable step of the last evaluation, s.
  double time_step() const { return solver_.time_step(); }
  /// Overrides the step (e.g. the coupler's dt / subcycles).
  void set_time_step(double dt) { solver_.set_time_step(dt); }

  /// One step with P(t_n) from the case loads plus `interface_forces`
  /// (3 per interface node, may be null). Re-evaluates the stable step every
  /// recompute_every steps; returns true when safety * the new stable step is
  /// below the step in use, and the step is lowered to it. When the step is
  /// owned by a coupler (set_step_owned_by_coupler), returns true when the
  /// stable step has fallen by more than 1 % since the coupler was last told,
  /// and the coupler must be told last_stable_step().
  ///
  /// With `defer_internal_force`, the step ends before f_int(u_{n+1}) is
  /// evaluated (ExplicitSolver::advance_kinematics): complete_step() does it,
  /// after the caller has sent u_{n+1} on. A step that re-evaluates the stable
  /// step is always completed first (the tangent needs the element state).
  bool advance(const double* interface_forces = nullptr, bool defer_internal_force = false);
  /// Evaluates the f_int a deferred advance() left pending (no-op otherwise).
  void complete_step() { solver_.update_internal_force(); }
  void set_step_owned_by_coupler(bool owned) { step_owned_by_coupler_ = owned; }

  /// Pull force: the axial reaction at the leading-end face, N (+ = tension).
  double pull_force() const { return solver_.reaction(loading_.leading_axial_dofs()); }
  double leading_end_displacement() const { return loading_.leading_end_displacement(solver_.displacement()); }
  double gauge_strain() const;
  /// |P - f_int| / (|P| + |pull force|) over the free dofs.
  double relative_out_of_balance() const;
  /// The stable step of the last evaluation on [fe.timestep] basis, s.
  double last_stable_step() const { return last_stable_step_; }

  /// The solver's state and the stable steps a later step compares with (a
  /// checkpoint's; see ExplicitSolver::State). The model, loads and supports
  /// come from the settings.
  struct State {
    ExplicitSolver::State solver;
    double last_stable_step = 0.0, announced_stable_step = 0.0;
  };
  State state() const { return {solver_.state(), last_stable_step_, announced_stable_step_}; }
  void restore(const State& state) {
    solver_.restore(state.solver);
    last_stable_step_ = state.last_stable_step;
    announced_stable_step_ = state.announced_stable_step;
  }

 private:
  FeSettings settings_;
  PipeModel model_;
  ExplicitSolver solver_;
  PipeLoading loading_;
  NodalBlockMatrix stiffness_;
  std::size_t recompute_every_;
  double last_stable_step_ = 0.0;
  double announced_stable_step_ = 0.0;  // the last one a coupler was told (hello or update)
  bool step_owned_by_coupler_ = false;
};

}  // namespace fdcosim::fe
