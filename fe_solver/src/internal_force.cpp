#include <fdcosim/fe/internal_force.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fdcosim::fe {

Sym6 strain_from_gradient(const double (&h)[3][3], Kinematics kinematics) {
  Sym6 strain{h[0][0], h[1][1], h[2][2], 0.5 * (h[1][2] + h[2][1]), 0.5 * (h[0][2] + h[2][0]),
              0.5 * (h[0][1] + h[1][0])};
  if (kinematics == Kinematics::finite_strain) {
    // E = (H + H^T + H^T H) / 2: add the quadratic part.
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        double product = 0.0;
        for (int k = 0; k < 3; ++k) product += h[k][i] * h[k][j];
        strain[sym_index(i, j)] += 0.5 * product;
      }
  }
  return strain;
}

void weighted_stress_tangent(const Material& material, Kinematics kinematics, const double (&h)[3][3],
                             const double* history, double w, double (&a)[81]) {
  const Sym6 strain = strain_from_gradient(h, kinematics);
  Tangent81 c{};
  material.tangent(strain, history, c);
  if (kinematics == Kinematics::small_strain) {
    for (unsigned n = 0; n < 81; ++n) a[n] = w * c[n];
    return;
  }
  double f[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned J = 0; J < 3; ++J) f[i][J] += h[i][J];
  std::vector<double> history_copy(history ? material.n_history() : 0);
  if (history) std::copy(history, history + material.n_history(), history_copy.begin());
  const Sym6 s = material.stress(strain, history ? history_copy.data() : nullptr);  // may update history
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned J = 0; J < 3; ++J)
      for (unsigned k = 0; k < 3; ++k)
        for (unsigned L = 0; L < 3; ++L) {
          double sum = i == k ? s[sym_index(J, L)] : 0.0;
          for (unsigned I = 0; I < 3; ++I)
            for (unsigned K = 0; K < 3; ++K) sum += f[i][I] * c[tangent_index(I, J, K, L)] * f[k][K];
          a[tangent_index(i, J, k, L)] = w * sum;
        }
}

namespace {

// p = w P: the first Piola-Kirchhoff stress F S (finite strain) or the
// Cauchy stress (small strain) at displacement gradient h, times JxW.
void weighted_stress(const Material& material, Kinematics kinematics, const double (&h)[3][3], double* history,
                     double w, double (&p)[3][3]) {
  const Sym6 s = material.stress(strain_from_gradient(h, kinematics), history);
  const bool finite = kinematics == Kinematics::finite_strain;
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned J = 0; J < 3; ++J) {
      double value = s[sym_index(i, J)];
      if (finite)
        for (unsigned K = 0; K < 3; ++K) value += h[i][K] * s[sym_index(K, J)];
      p[i][J] = w * value;
    }
}

// H = sum_a u_a (x) grad N_a + sum_k alpha_k (x) G_k at quadrature point
// `point` of an eight-node element with incompatible modes.
void enhanced_gradient(const PipeModel& model, std::size_t point, const double (&u)[8][3], const double* alpha,
                       double (&h)[3][3]) {
  const double* grad = &model.shape_gradients[point * 8 * 3];
  const double* modes = &model.enhanced_gradients[point * 9];
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned J = 0; J < 3; ++J) {
      double value = 0.0;
      for (unsigned a = 0; a < 8; ++a) value += u[a][i] * grad[3 * a + J];
      for (unsigned k = 0; k < 3; ++k) value += alpha[3 * i + k] * modes[3 * k + J];
      h[i][J] = value;
    }
}

double norm(const double* values, std::size_t n) {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += values[i] * values[i];
  return std::sqrt(sum);
}

}  // namespace

InternalForce::InternalForce(const PipeModel& model, const Material& material, Kinematics kinematics)
    : model_(model), material_(material), kinematics_(kinematics) {
  const std::size_t n_points = model.n_elements * model.quadrature_points_per_element;
  history_.assign(n_points * material.n_history(), 0.0);
  for (std::size_t p = 0; p < n_points && material.n_history() > 0; ++p)
    material.initialise_history(&history_[p * material.n_history()]);
  if (!model.enhanced_gradients.empty()) {
    // The modes' matrices of the initial elastic state (E_i, nu).
    const LameConstants lame = lame_constants(material.initial_youngs_modulus(), material.poisson_ratio());
    modes_ = build_incompatible_mode_matrices(model, lame.lambda, lame.mu);
    mode_amplitudes_.assign(model.n_elements * kIncompatibleModes, 0.0);
    mode_residuals_.assign(model.n_elements * kIncompatibleModes, 0.0);
    last_displacement_.assign(model.n_dofs(), 0.0);
    history_scratch_.resize(model.quadrature_points_per_element * material.n_history());
    // The residual of a stress of 1e-12 E_i (far below any load): solving
    // further would chase round-off, e.g. under a finite rigid rotation.
    const unsigned nq = model.quadrature_points_per_element;
    mode_residual_floor_.assign(model.n_elements, 0.0);
    for (std::size_t e = 0; e < model.n_elements; ++e)
      for (unsigned q = 0; q < nq; ++q)
        mode_residual_floor_[e] += 1e-12 * material.initial_youngs_modulus() * model.jxw[e * nq + q] *
                                   norm(&model.enhanced_gradients[(e * nq + q) * 9], 9);
  }
  if (material.is_linear() && material.n_history() == 0 && kinematics == Kinematics::small_strain) {
    switch (model.nodes_per_element) {
      case 8: build_element_stiffness<8>(); break;
      case 27: build_element_stiffness<27>(); break;
      default: break;
    }
  }
}

void InternalForce::restore(const State& state) {
  const auto check = [](const char* name, const std::vector<double>& found, const std::vector<double>& expected) {
    if (found.size() != expected.size())
      throw std::invalid_argument(std::string("internal force state: ") + name + " has " +
                                  std::to_string(found.size()) + " values, the model " +
                                  std::to_string(expected.size()));
  };
  check("history", state.history, history_);
  check("mode_amplitudes", state.mode_amplitudes, mode_amplitudes_);
  check("mode_residuals", state.mode_residuals, mode_residuals_);
  check("last_displacement", state.last_displacement, last_displacement_);
  history_ = state.history;
  mode_amplitudes_ = state.mode_amplitudes;
  mode_residuals_ = state.mode_residuals;
  last_displacement_ = state.last_displacement;
}

template <unsigned NPE>
void InternalForce::build_element_stiffness() {
  constexpr unsigned n = 3 * NPE;
  const bool modes = !model_.enhanced_gradients.empty();
  element_stiffness_.clear();
  element_stiffness_index_.assign(model_.n_elements, 0);
  std::vector<double> k(n * n);
  for (std::size_t e = 0; e < model_.n_elements; ++e) {
    for (unsigned column = 0; column < n; ++column) {
      double u[NPE][3] = {};
      u[column / 3][column % 3] = 1.0;
      double f[NPE][3];
      if constexpr (NPE == 8) {
        if (modes) {
          // The modes in equilibrium with u: alpha = -K_aa^-1 K_au u, exact
          // for the linear law (incompatible_modes.hpp).
          constexpr unsigned n_alpha = kIncompatibleModes;
          const double* k_inverse = &modes_.mode_stiffness_inverse[e * n_alpha * n_alpha];
          const double* k_au = &modes_.mode_coupling[e * n_alpha * n];
          double alpha[n_alpha];
          for (unsigned row = 0; row < n_alpha; ++row) {
            double sum = 0.0;
            for (unsigned c = 0; c < n_alpha; ++c) sum -= k_inverse[row * n_alpha + c] * k_au[c * n + column];
            alpha[row] = sum;
          }
          double residual[n_alpha];
          evaluate_enhanced_element(e, u, alpha, nullptr, f, residual);
        } else {
          evaluate_plain_element<NPE>(e, u, nullptr, f);
        }
      } else {
        evaluate_plain_element<NPE>(e, u, nullptr, f);
      }
      for (unsigned row = 0; row < n; ++row) k[row * n + column] = f[row / 3][row % 3];
    }
    // Share the matrix of an earlier element that agrees to round-off.
    double largest = 0.0;
    for (double value : k) largest = std::max(largest, std::abs(value));
    const std::size_t n_unique = element_stiffness_.size() / (n * n);
    std::size_t match = n_unique;
    for (std::size_t m = 0; m < n_unique && match == n_unique; ++m) {
      const double* other = &element_stiffness_[m * n * n];
      bool same = true;
      for (unsigned i = 0; i < n * n && same; ++i) same = std::abs(other[i] - k[i]) <= 1e-12 * largest;
      if (same) match = m;
    }
    if (match == n_unique) element_stiffness_.insert(element_stiffness_.end(), k.begin(), k.end());
    element_stiffness_index_[e] = static_cast<std::uint32_t>(match);
  }
}

template <unsigned NPE>
void InternalForce::compute_from_element_stiffness(const double* displacement, double* force) const {
  constexpr unsigned n = 3 * NPE;
  using ElementMatrix = Eigen::Matrix<double, n, n, Eigen::RowMajor>;
  using ElementVector = Eigen::Matrix<double, n, 1>;
  for (std::size_t e = 0; e < model_.n_elements; ++e) {
    const std::uint32_t* nodes = &model_.element_nodes[e * NPE];
    ElementVector u;
    for (unsigned a = 0; a < NPE; ++a)
      for (unsigned c = 0; c < 3; ++c) u[3 * a + c] = displacement[3 * nodes[a] + c];
    const ElementVector f =
        Eigen::Map<const ElementMatrix>(&element_stiffness_[std::size_t(element_stiffness_index_[e]) * n * n]) * u;
    for (unsigned a = 0; a < NPE; ++a)
      for (unsigned c = 0; c < 3; ++c) force[3 * nodes[a] + c] += f[3 * a + c];
  }
}

void InternalForce::compute(const double* displacement, double* force) {
  std::fill(force, force + model_.n_dofs(), 0.0);
  if (!element_stiffness_.empty()) {
    if (model_.nodes_per_element == 8) return compute_from_element_stiffness<8>(displacement, force);
    return compute_from_element_stiffness<27>(displacement, force);
  }
  if (!model_.enhanced_gradients.empty()) return compute_with_modes(displacement, force);
  switch (model_.nodes_per_element) {
    case 8: compute_for<8>(displacement, force); break;
    case 27: compute_for<27>(displacement, force); break;
    default: throw std::logic_error("internal force: unsupported element");
  }
}

template <unsigned NPE>
void InternalForce::evaluate_plain_element(std::size_t e, const double (&u)[NPE][3], double* history,
                                           double (&f)[NPE][3]) const {
  const unsigned nq = model_.quadrature_points_per_element;
  const std::size_t n_history = material_.n_history();
  for (auto& row : f) row[0] = row[1] = row[2] = 0.0;
  for (unsigned q = 0; q < nq; ++q) {
    const double* grad = &model_.shape_gradients[(e * nq + q) * NPE * 3];
    double h[3][3] = {};  // H_iJ = sum_a u_ai dN_a/dX_J
    for (unsigned a = 0; a < NPE; ++a)
      for (unsigned i = 0; i < 3; ++i)
        for (unsigned J = 0; J < 3; ++J) h[i][J] += u[a][i] * grad[3 * a + J];
    double p[3][3];
    weighted_stress(material_, kinematics_, h, n_history && history ? history + q * n_history : nullptr,
                    model_.jxw[e * nq + q], p);
    for (unsigned a = 0; a < NPE; ++a)
      for (unsigned i = 0; i < 3; ++i)
        f[a][i] += p[i][0] * grad[3 * a] + p[i][1] * grad[3 * a + 1] + p[i][2] * grad[3 * a + 2];
  }
}

template <unsigned NPE>
void InternalForce::compute_for(const double* displacement, double* force) {
  const unsigned nq = model_.quadrature_points_per_element;
  const std::size_t n_history = material_.n_history();
  for (std::size_t e = 0; e < model_.n_elements; ++e) {
    const std::uint32_t* nodes = &model_.element_nodes[e * NPE];
    double u[NPE][3];
    double f[NPE][3];
    for (unsigned a = 0; a < NPE; ++a)
      for (unsigned c = 0; c < 3; ++c) u[a][c] = displacement[3 * nodes[a] + c];
    evaluate_plain_element<NPE>(e, u, n_history ? &history_[e * nq * n_history] : nullptr, f);
    for (unsigned a = 0; a < NPE; ++a)
      for (unsigned c = 0; c < 3; ++c) force[3 * nodes[a] + c] += f[a][c];
  }
}

void InternalForce::evaluate_enhanced_element(std::size_t e, const double (&u)[8][3], const double* alpha,
                                              double* history, double (&f)[8][3], double* r) const {
  const unsigned nq = model_.quadrature_points_per_element;
  const std::size_t n_history = material_.n_history();
  for (auto& row : f) row[0] = row[1] = row[2] = 0.0;
  std::fill(r, r + kIncompatibleModes, 0.0);
  for (unsigned q = 0; q < nq; ++q) {
    const std::size_t point = e * nq + q;
    const double* grad = &model_.shape_gradients[point * 8 * 3];
    const double* modes = &model_.enhanced_gradients[point * 9];
    double h[3][3];
    enhanced_gradient(model_, point, u, alpha, h);
    double p[3][3];
    weighted_stress(material_, kinematics_, h, n_history ? history + q * n_history : nullptr, model_.jxw[point], p);
    for (unsigned i = 0; i < 3; ++i) {
      for (unsigned a = 0; a < 8; ++a)
        f[a][i] += p[i][0] * grad[3 * a] + p[i][1] * grad[3 * a + 1] + p[i][2] * grad[3 * a + 2];
      for (unsigned k = 0; k < 3; ++k)
        r[3 * i + k] += p[i][0] * modes[3 * k] + p[i][1] * modes[3 * k + 1] + p[i][2] * modes[3 * k + 2];
    }
  }
}

void InternalForce::mode_tangent(std::size_t e, const double (&u)[8][3], const double* alpha, const double* history,
                                 double* k_aa) const {
  const unsigned nq = model_.quadrature_points_per_element;
  const std::size_t n_history = material_.n_history();
  std::fill(k_aa, k_aa + kIncompatibleModes * kIncompatibleModes, 0.0);
  for (unsigned q = 0; q < nq; ++q) {
    const std::size_t point = e * nq + q;
    const double* modes = &model_.enhanced_gradients[point * 9];
    double h[3][3];
    enhanced_gradient(model_, point, u, alpha, h);
    double a[81];
    weighted_stress_tangent(material_, kinematics_, h, n_history ? history + q * n_history : nullptr,
                            model_.jxw[point], a);
    for (unsigned i = 0; i < 3; ++i)
      for (unsigned k = 0; k < 3; ++k)
        for (unsigned m = 0; m < 3; ++m)
          for (unsigned l = 0; l < 3; ++l) {
            double sum = 0.0;
            for (unsigned J = 0; J < 3; ++J)
              for (unsigned L = 0; L < 3; ++L) sum += modes[3 * k + J] * a[tangent_index(i, J, m, L)] * modes[3 * l + L];
            k_aa[(3 * i + k) * kIncompatibleModes + 3 * m + l] += sum;
          }
  }
}

void InternalForce::compute_with_modes(const double* displacement, double* force) {
  constexpr unsigned n_alpha = kIncompatibleModes, n_u = 24;
  // Newton's method in the nine modes converges quadratically from the
  // predictor, which is already exact for the linear law.
  constexpr unsigned max_newton_iterations = 30;
  const unsigned nq = model_.quadrature_points_per_element;
  const std::size_t n_history = material_.n_history();
  for (std::size_t e = 0; e < model_.n_elements; ++e) {
    const std::uint32_t* nodes = &model_.element_nodes[e * 8];
    double u[8][3], du[n_u];
    for (unsigned a = 0; a < 8; ++a)
      for (unsigned c = 0; c < 3; ++c) {
        u[a][c] = displacement[3 * nodes[a] + c];
        du[3 * a + c] = u[a][c] - last_displacement_[3 * nodes[a] + c];
      }
    double* alpha = &mode_amplitudes_[e * n_alpha];
    double* residual = &mode_residuals_[e * n_alpha];
    const double* k_inverse = &modes_.mode_stiffness_inverse[e * n_alpha * n_alpha];
    const double* k_au = &modes_.mode_coupling[e * n_alpha * n_u];
    // Predictor: alpha -= K_aa^-1 (R left by the last call + K_au du), the
    // elastic linearisation of the modes' equilibrium about the last state.
    double rhs[n_alpha];
    for (unsigned row = 0; row < n_alpha; ++row) {
      double r = residual[row];
      for (unsigned b = 0; b < n_u; ++b) r += k_au[row * n_u + b] * du[b];
      rhs[row] = r;
    }
    for (unsigned row = 0; row < n_alpha; ++row) {
      double step = 0.0;
      for (unsigned c = 0; c < n_alpha; ++c) step += k_inverse[row * n_alpha + c] * rhs[c];
      alpha[row] -= step;
    }
    double* committed = n_history ? &history_[e * nq * n_history] : nullptr;
    double f[8][3];
    for (unsigned iteration = 0;; ++iteration) {
      if (n_history) std::copy(committed, committed + nq * n_history, history_scratch_.begin());
      evaluate_enhanced_element(e, u, alpha, n_history ? history_scratch_.data() : nullptr, f, residual);
      const double residual_norm = norm(residual, n_alpha), force_norm = norm(&f[0][0], n_u);
      // A state that is no longer finite is the explicit loop's to report
      // (InstabilityError), not the modes'.
      if (residual_norm <= mode_tolerance * force_norm + mode_residual_floor_[e] || !std::isfinite(residual_norm))
        break;
      if (iteration == max_newton_iterations)
        throw std::runtime_error("pipe element " + std::to_string(e) +
                                 ": its incompatible modes did not converge (relative residual " +
                                 std::to_string(residual_norm / force_norm) + ")");
      // Newton: K_aa(alpha) d alpha = -R with the consistent tangent.
      Eigen::Matrix<double, n_alpha, n_alpha, Eigen::RowMajor> tangent;
      mode_tangent(e, u, alpha, committed, tangent.data());
      const Eigen::Map<const Eigen::Matrix<double, n_alpha, 1>> r(residual);
      const Eigen::Matrix<double, n_alpha, 1> step = tangent.partialPivLu().solve(r);
      for (unsigned row = 0; row < n_alpha; ++row) alpha[row] -= step[row];
    }
    if (n_history) std::copy(history_scratch_.begin(), history_scratch_.end(), committed);
    for (unsigned a = 0; a < 8; ++a)
      for (unsigned c = 0; c < 3; ++c) force[3 * nodes[a] + c] += f[a][c];
  }
  std::copy(displacement, displacement + model_.n_dofs(), last_displacement_.begin());
}

}  // namespace fdcosim::fe
