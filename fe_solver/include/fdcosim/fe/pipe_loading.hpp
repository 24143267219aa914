// Supports and loads of the pipe from the case: the displacement-controlled
// pull of the leading-end face, fixed or roller ends, the prescribed surface
// traction (uniform axial shear), an end force, self-weight, and the nodal
// forces received from the coupler on the interface nodes.
#pragma once

#include <fdcosim/fe/explicit_solver.hpp>
#include <fdcosim/fe/fe_case.hpp>

#include <vector>

namespace fdcosim::fe {

class PipeLoading {
 public:
  PipeLoading(const PipeModel& model, const FeSettings& settings);

  /// Registers the supports and the pull with the solver (before stepping).
  void apply_supports(ExplicitSolver& solver) const;

  /// P(t) = ramp(t) (traction + end force + weight) + coupler forces.
  /// `interface_forces` holds 3 values per interface node (or is null).
  void assemble(double time, const double* interface_forces, std::vector<double>& applied) const;

  /// The x dofs of the leading-end face (pulled or held): the reaction there
  /// is the pull force.
  const std::vector<std::size_t>& leading_axial_dofs() const { return leading_axial_dofs_; }
  /// Mean axial displacement of the leading-end face, m.
  double leading_end_displacement(const std::vector<double>& displacement) const;
  /// True once ramps and the pull have reached their final values.
  bool loading_complete(double time) const;
  /// How far the loading has come at `time`, 0 to 1: the pull's displacement
  /// over its target for a pulled leading end, else the loads' ramp factor.
  double applied_fraction(double time) const;

 private:
  const PipeModel& model_;
  const FeSettings& settings_;
  std::vector<double> steady_load_;  // ramped part of P
  std::vector<std::size_t> leading_axial_dofs_;
};

}  // namespace fdcosim::fe
