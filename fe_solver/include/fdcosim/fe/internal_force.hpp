// Internal nodal forces f_int(u) = sum_e int B^T stress dV, element by element
// from the precomputed quadrature data of PipeModel. Nothing is allocated or
// reinitialised per call.
//
// Eight-node models built with incompatible modes also carry each element's
// nine internal modes (incompatible_modes.hpp); compute() then solves them
// element by element, so successive calls must follow the motion (as the
// explicit loop's do).
//
// A linear material under small strain has f_int = K u exactly: each
// element's stiffness (condensed over its incompatible modes, which are then
// the exact static condensation) is formed once, by evaluating the element
// at unit displacements, and compute() is a 24 x 24 (or 81 x 81) product per
// element, a fraction of the quadrature's cost (bench/fe). Elements whose
// matrices agree to 1e-12 of the largest entry (translates along the pipe)
// share one matrix.
//
// Kinematics:
// - small strain: eps = sym(grad u), stress = Cauchy, f_a = int sigma grad N_a dV;
// - finite strain (total Lagrangian): F = I + Grad u, E = (F^T F - I)/2,
//   S = material(E), f_a = int F S Grad N_a dV0 (first Piola-Kirchhoff P = F S).
#pragma once

#include <fdcosim/fe/incompatible_modes.hpp>
#include <fdcosim/fe/material.hpp>
#include <fdcosim/fe/pipe_model.hpp>

#include <cstdint>
#include <vector>

namespace fdcosim::fe {

enum class Kinematics { small_strain, finite_strain };

class InternalForce {
 public:
  InternalForce(const PipeModel& model, const Material& material, Kinematics kinematics);

  /// force = f_int(displacement); both hold 3 values per node. The material
  /// history of every quadrature point, and the internal modes of every
  /// element, are advanced to this state.
  void compute(const double* displacement, double* force);

  const std::vector<double>& history() const { return history_; }

  /// What the next compute() reads besides the displacement: the material
  /// history and the incompatible modes' amplitudes, their last residuals and
  /// the displacement they were solved at (empty without modes). A
  /// checkpoint keeps it so that a resumed run continues bit for bit.
  struct State {
    std::vector<double> history, mode_amplitudes, mode_residuals, last_displacement;
  };
  State state() const { return {history_, mode_amplitudes_, mode_residuals_, last_displacement_}; }
  /// Throws std::invalid_argument, naming the array, if a size differs from this model's.
  void restore(const State& state);
  /// True when compute() is the precomputed f = K u (linear, small strain).
  bool uses_element_stiffness() const { return !element_stiffness_.empty(); }
  Kinematics kinematics() const { return kinematics_; }
  const Material& material() const { return material_; }

 private:
  template <unsigned NodesPerElement>
  void compute_for(const double* displacement, double* force);
  // Element e's nodal forces f at its nodal displacements u by quadrature
  // (no incompatible modes); history that of its points (updated).
  template <unsigned NodesPerElement>
  void evaluate_plain_element(std::size_t e, const double (&u)[NodesPerElement][3], double* history,
                              double (&f)[NodesPerElement][3]) const;
  template <unsigned NodesPerElement>
  void build_element_stiffness();
  template <unsigned NodesPerElement>
  void compute_from_element_stiffness(const double* displacement, double* force) const;
  void compute_with_modes(const double* displacement, double* force);
  // d R / d alpha of element e (9 x 9, row-major) at u and alpha.
  void mode_tangent(std::size_t e, const double (&u)[8][3], const double* alpha, const double* history,
                    double* k_aa) const;
  // Element e's nodal forces f and mode residual r at displacement u and
  // modes alpha; history is that of its quadrature points (updated).
  void evaluate_enhanced_element(std::size_t e, const double (&u)[8][3], const double* alpha, double* history,
                                 double (&f)[8][3], double* r) const;

  // The relative mode residual |R| / |f_e| an element is solved to (plus
  // the residual of a 1e-12 E_i stress, below which round-off rules).
  static constexpr double mode_tolerance = 1e-6;

  const PipeModel& model_;
  const Material& material_;
  Kinematics kinematics_;
  std::vector<double> history_;  // n_history per quadrature point
  IncompatibleModeMatrices modes_;
  std::vector<double> mode_amplitudes_;     // alpha, 9 per element
  std::vector<double> mode_residuals_;      // R(alpha) at the last call, 9 per element
  std::vector<double> last_displacement_;   // the displacement of the last call
  std::vector<double> history_scratch_;     // one element's history while its modes are solved
  std::vector<double> mode_residual_floor_;  // per element: residual of round-off-level stress
  // Linear, small strain: the distinct element stiffness matrices (row-major)
  // and which one each element uses. Elements that are translates of one
  // another (the pipe's rings along its axis) share one, so the matrices
  // stay in cache.
  std::vector<double> element_stiffness_;
  std::vector<std::uint32_t> element_stiffness_index_;
};

/// The strain measure of `kinematics` from the displacement gradient H = Grad u.
Sym6 strain_from_gradient(const double (&gradient)[3][3], Kinematics kinematics);

/// a = w dP/dH at H = `gradient` (index tangent_index(i, J, k, L)): the
/// material tangent F C F^T and, for finite strain, the initial-stress part
/// delta_ik S_JL. `history` is read, not changed.
void weighted_stress_tangent(const Material& material, Kinematics kinematics, const double (&gradient)[3][3],
                             const double* history, double w, double (&a)[81]);

}  // namespace fdcosim::fe
