// The assembled tangent stiffness and the stable time step of the explicit
// scheme, paper eq. (10)-(11):
//     dt_FE = 2 / sqrt(lambda_max),
//     lambda_max <= max_i sum_j |K_ij| / M_ii     (Gershgorin),
// with K the global tangent stiffness and M the lumped (diagonal) mass. The
// true lambda_max of M^-1 K (Lanczos) gives the critical step it bounds.
#pragma once

#include <fdcosim/fe/internal_force.hpp>
#include <fdcosim/fe/pipe_model.hpp>

#include <cstdint>
#include <vector>

namespace fdcosim::fe {

/// Sparse matrix of 3x3 node blocks (compressed rows over nodes).
class NodalBlockMatrix {
 public:
  /// The sparsity of `model`: node pairs that share an element.
  explicit NodalBlockMatrix(const PipeModel& model);

  std::size_t n_rows() const { return 3 * n_nodes_; }
  void set_zero();
  /// y = K x (3 values per node).
  void vmult(const double* x, double* y) const;
  /// y = K^T x.
  void Tvmult(const double* x, double* y) const;
  /// Entry K_(3a+i),(3b+k); 0 outside the pattern.
  double entry(std::size_t row, std::size_t column) const;

  /// Offset of block (a, b) of element e's local nodes in values().
  std::size_t element_block(std::size_t element, unsigned a, unsigned b) const {
    return element_blocks_[(element * nodes_per_element_ + a) * nodes_per_element_ + b];
  }
  std::vector<double>& values() { return values_; }
  const std::vector<double>& values() const { return values_; }
  const std::vector<std::size_t>& row_start() const { return row_start_; }
  const std::vector<std::uint32_t>& columns() const { return columns_; }

 private:
  std::size_t n_nodes_;
  unsigned nodes_per_element_;
  std::vector<std::size_t> row_start_;    // n_nodes + 1, in blocks
  std::vector<std::uint32_t> columns_;    // column node of each block
  std::vector<double> values_;            // 9 per block, row-major 3x3
  std::vector<std::size_t> element_blocks_;
};

/// K_T(u): material tangent plus, for finite strain, the geometric
/// (initial-stress) stiffness. With incompatible modes this is the element
/// without them: condensing the modes only subtracts a positive
/// semi-definite part, so its eigenvalues bound the condensed element's and
/// the stable step taken from it stays safe.
void assemble_tangent_stiffness(const PipeModel& model, const InternalForce& internal_force,
                                const double* displacement, NodalBlockMatrix& stiffness);

/// Eq. (11): max over free rows i of sum over free columns j |K_ij| / M_ii.
/// `free_dofs[d]` is 1 for a degree of freedom that moves by the dynamics.
double gershgorin_eigenvalue_bound(const NodalBlockMatrix& stiffness, const std::vector<double>& lumped_mass,
                                   const std::vector<std::uint8_t>& free_dofs);

struct EigenvalueEstimate {
  double value = 0.0;           // largest eigenvalue of M^-1 K on the free dofs, 1/s^2
  double residual = 0.0;        // Lanczos residual norm of its Ritz pair (relative)
  unsigned iterations = 0;
};

/// Largest eigenvalue of M^-1/2 K M^-1/2 (symmetric part) restricted to the
/// free dofs, by Lanczos with full reorthogonalisation.
EigenvalueEstimate largest_eigenvalue(const NodalBlockMatrix& stiffness, const std::vector<double>& lumped_mass,
                                      const std::vector<std::uint8_t>& free_dofs,
                                      double relative_tolerance = 1e-10, unsigned max_iterations = 400);

/// Eq. (10).
double stable_time_step(double largest_eigenvalue);

}  // namespace fdcosim::fe
