#include <fdcosim/fe/tangent_stiffness.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

namespace fdcosim::fe {

NodalBlockMatrix::NodalBlockMatrix(const PipeModel& model)
    : n_nodes_(model.n_nodes), nodes_per_element_(model.nodes_per_element) {
  const unsigned npe = nodes_per_element_;
  std::vector<std::set<std::uint32_t>> neighbours(n_nodes_);
  for (std::size_t e = 0; e < model.n_elements; ++e)
    for (unsigned a = 0; a < npe; ++a)
      for (unsigned b = 0; b < npe; ++b)
        neighbours[model.element_nodes[e * npe + a]].insert(model.element_nodes[e * npe + b]);
  row_start_.assign(n_nodes_ + 1, 0);
  for (std::size_t n = 0; n < n_nodes_; ++n) row_start_[n + 1] = row_start_[n] + neighbours[n].size();
  columns_.reserve(row_start_.back());
  for (const auto& row : neighbours) columns_.insert(columns_.end(), row.begin(), row.end());
  values_.assign(9 * row_start_.back(), 0.0);
  element_blocks_.resize(model.n_elements * npe * npe);
  for (std::size_t e = 0; e < model.n_elements; ++e)
    for (unsigned a = 0; a < npe; ++a) {
      const std::uint32_t row = model.element_nodes[e * npe + a];
      const auto begin = columns_.begin() + std::ptrdiff_t(row_start_[row]);
      const auto end = columns_.begin() + std::ptrdiff_t(row_start_[row + 1]);
      for (unsigned b = 0; b < npe; ++b) {
        const auto it = std::lower_bound(begin, end, model.element_nodes[e * npe + b]);
        element_blocks_[(e * npe + a) * npe + b] = 9 * std::size_t(it - columns_.begin());
      }
    }
}

void NodalBlockMatrix::set_zero() { std::fill(values_.begin(), values_.end(), 0.0); }

void NodalBlockMatrix::vmult(const double* x, double* y) const {
  for (std::size_t n = 0; n < n_nodes_; ++n) {
    double sum[3] = {0.0, 0.0, 0.0};
    for (std::size_t b = row_start_[n]; b < row_start_[n + 1]; ++b) {
      const double* block = &values_[9 * b];
      const double* xb = &x[3 * columns_[b]];
      for (int i = 0; i < 3; ++i) sum[i] += block[3 * i] * xb[0] + block[3 * i + 1] * xb[1] + block[3 * i + 2] * xb[2];
    }
    for (int i = 0; i < 3; ++i) y[3 * n + i] = sum[i];
  }
}

void NodalBlockMatrix::Tvmult(const double* x, double* y) const {
  std::fill(y, y + 3 * n_nodes_, 0.0);
  for (std::size_t n = 0; n < n_nodes_; ++n) {
    const double* xn = &x[3 * n];
    for (std::size_t b = row_start_[n]; b < row_start_[n + 1]; ++b) {
      const double* block = &values_[9 * b];
      double* yb = &y[3 * columns_[b]];
      for (int k = 0; k < 3; ++k) yb[k] += block[k] * xn[0] + block[3 + k] * xn[1] + block[6 + k] * xn[2];
    }
  }
}

double NodalBlockMatrix::entry(std::size_t row, std::size_t column) const {
  const std::size_t a = row / 3, b = column / 3;
  const auto begin = columns_.begin() + std::ptrdiff_t(row_start_[a]);
  const auto end = columns_.begin() + std::ptrdiff_t(row_start_[a + 1]);
  const auto it = std::lower_bound(begin, end, std::uint32_t(b));
  if (it == end || *it != b) return 0.0;
  return values_[9 * std::size_t(it - columns_.begin()) + 3 * (row % 3) + column % 3];
}

void assemble_tangent_stiffness(const PipeModel& model, const InternalForce& internal_force,
                                const double* displacement, NodalBlockMatrix& stiffness) {
  stiffness.set_zero();
  const unsigned npe = model.nodes_per_element, nq = model.quadrature_points_per_element;
  const Material& material = internal_force.material();
  const std::size_t n_history = material.n_history();
  std::vector<double>& values = stiffness.values();
  std::vector<double> t(npe * 27);  // T_a[i][k][L] = sum_J G_aJ A_iJkL
  for (std::size_t e = 0; e < model.n_elements; ++e) {
    const std::uint32_t* nodes = &model.element_nodes[e * npe];
    for (unsigned q = 0; q < nq; ++q) {
      const std::size_t point = e * nq + q;
      const double* grad = &model.shape_gradients[point * npe * 3];
      double h[3][3] = {};
      for (unsigned a = 0; a < npe; ++a)
        for (unsigned i = 0; i < 3; ++i)
          for (unsigned J = 0; J < 3; ++J) h[i][J] += displacement[3 * nodes[a] + i] * grad[3 * a + J];
      const double* history = n_history ? &internal_force.history()[point * n_history] : nullptr;
      double a_tensor[81];  // dP/dH times JxW, the initial-stress part included
      weighted_stress_tangent(material, internal_force.kinematics(), h, history, model.jxw[point], a_tensor);
      for (unsigned a = 0; a < npe; ++a)
        for (unsigned i = 0; i < 3; ++i)
          for (unsigned k = 0; k < 3; ++k)
            for (unsigned L = 0; L < 3; ++L) {
              double sum = 0.0;
              for (unsigned J = 0; J < 3; ++J) sum += grad[3 * a + J] * a_tensor[tangent_index(i, J, k, L)];
              t[a * 27 + (i * 3 + k) * 3 + L] = sum;
            }
      for (unsigned a = 0; a < npe; ++a)
        for (unsigned b = 0; b < npe; ++b) {
          double* block = &values[stiffness.element_block(e, a, b)];
          const double* gb = &grad[3 * b];
          for (unsigned i = 0; i < 3; ++i)
            for (unsigned k = 0; k < 3; ++k) {
              const double* tk = &t[a * 27 + (i * 3 + k) * 3];
              block[3 * i + k] += tk[0] * gb[0] + tk[1] * gb[1] + tk[2] * gb[2];
            }
        }
    }
  }
}

double gershgorin_eigenvalue_bound(const NodalBlockMatrix& k, const std::vector<double>& lumped_mass,
                                   const std::vector<std::uint8_t>& free_dofs) {
  const auto& rows = k.row_start();
  const auto& columns = k.columns();
  const auto& values = k.values();
  double bound = 0.0;
  for (std::size_t n = 0; n + 1 < rows.size(); ++n)
    for (unsigned i = 0; i < 3; ++i) {
      if (!free_dofs[3 * n + i]) continue;
      double row_sum = 0.0;
      for (std::size_t b = rows[n]; b < rows[n + 1]; ++b)
        for (unsigned c = 0; c < 3; ++c)
          if (free_dofs[3 * columns[b] + c]) row_sum += std::abs(values[9 * b + 3 * i + c]);
      bound = std::max(bound, row_sum / lumped_mass[n]);
    }
  return bound;
}

EigenvalueEstimate largest_eigenvalue(const NodalBlockMatrix& k, const std::vector<double>& lumped_mass,
                                      const std::vector<std::uint8_t>& free_dofs, double tolerance,
                                      unsigned max_iterations) {
  const std::size_t n = k.n_rows();
  std::vector<double> scale(n);  // M^-1/2 on free dofs, 0 on constrained ones
  std::size_t n_free = 0;
  for (std::size_t d = 0; d < n; ++d) {
    scale[d] = free_dofs[d] ? 1.0 / std::sqrt(lumped_mass[d / 3]) : 0.0;
    n_free += free_dofs[d] ? 1 : 0;
  }
  if (n_free == 0) throw std::invalid_argument("largest_eigenvalue: every degree of freedom is constrained");
  const unsigned m_max = unsigned(std::min<std::size_t>(max_iterations, n_free));
  std::vector<std::vector<double>> basis;
  std::vector<double> alpha, beta;
  std::vector<double> v(n), w(n), tmp(n), transposed(n);
  std::mt19937_64 generator(20240611);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  double norm = 0.0;
  for (std::size_t d = 0; d < n; ++d) {
    v[d] = free_dofs[d] ? uniform(generator) : 0.0;
    norm += v[d] * v[d];
  }
  for (double& x : v) x /= std::sqrt(norm);
  // Symmetric operator: A x = S (K + K^T)/2 S x with S = M^-1/2 on free dofs.
  auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
    for (std::size_t d = 0; d < n; ++d) tmp[d] = scale[d] * x[d];
    k.vmult(tmp.data(), y.data());
    k.Tvmult(tmp.data(), transposed.data());
    for (std::size_t d = 0; d < n; ++d) y[d] = 0.5 * scale[d] * (y[d] + transposed[d]);
  };
  EigenvalueEstimate estimate;
  double previous = 0.0;
  for (unsigned m = 0; m < m_max; ++m) {
    basis.push_back(v);
    apply(v, w);
    double a = 0.0;
    for (std::size_t d = 0; d < n; ++d) a += w[d] * v[d];
    alpha.push_back(a);
    for (const auto& q : basis) {  // full reorthogonalisation (twice is enough)
      double dot = 0.0;
      for (std::size_t d = 0; d < n; ++d) dot += w[d] * q[d];
      for (std::size_t d = 0; d < n; ++d) w[d] -= dot * q[d];
    }
    for (const auto& q : basis) {
      double dot = 0.0;
      for (std::size_t d = 0; d < n; ++d) dot += w[d] * q[d];
      for (std::size_t d = 0; d < n; ++d) w[d] -= dot * q[d];
    }
    double b = 0.0;
    for (double x : w) b += x * x;
    b = std::sqrt(b);
    Eigen::VectorXd diagonal = Eigen::Map<Eigen::VectorXd>(alpha.data(), Eigen::Index(alpha.size()));
    Eigen::VectorXd sub(Eigen::Index(alpha.size()) - 1);
    for (Eigen::Index i = 0; i + 1 < diagonal.size(); ++i) sub[i] = beta[std::size_t(i)];
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> tridiagonal;
    tridiagonal.computeFromTridiagonal(diagonal, sub, Eigen::ComputeEigenvectors);
    const Eigen::Index top = diagonal.size() - 1;
    estimate.value = tridiagonal.eigenvalues()[top];
    estimate.residual = std::abs(b * tridiagonal.eigenvectors()(top, top)) / std::max(estimate.value, 1e-300);
    estimate.iterations = m + 1;
    if (m > 5 && estimate.residual < tolerance && std::abs(estimate.value - previous) <= tolerance * estimate.value)
      break;
    previous = estimate.value;
    if (b <= 1e-14 * std::max(1.0, std::abs(estimate.value))) break;  // invariant subspace found
    beta.push_back(b);
    for (std::size_t d = 0; d < n; ++d) v[d] = w[d] / b;
  }
  return estimate;
}

double stable_time_step(double largest_eigenvalue) { return 2.0 / std::sqrt(largest_eigenvalue); }

}  // namespace fdcosim::fe
