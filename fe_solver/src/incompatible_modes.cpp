#include <fdcosim/fe/incompatible_modes.hpp>

#include <Eigen/Dense>

#include <stdexcept>

namespace fdcosim::fe {

// Entries of the isotropic bilinear form int grad(v) : C : grad(w) dV for
// v = e_i g and w = e_m h (g, h gradients of scalar fields):
//     lambda g_i h_m + mu (delta_im g . h + g_m h_i).
namespace {
double isotropic_pair(double lambda, double mu, const double* g, unsigned i, const double* h, unsigned m) {
  const double dot = g[0] * h[0] + g[1] * h[1] + g[2] * h[2];
  return lambda * g[i] * h[m] + mu * ((i == m ? dot : 0.0) + g[m] * h[i]);
}
}  // namespace

IncompatibleModeMatrices build_incompatible_mode_matrices(const PipeModel& model, double lambda, double mu) {
  if (model.nodes_per_element != 8 || model.enhanced_gradients.empty())
    throw std::logic_error("incompatible modes: the model has no enhanced gradients (eight-node elements only)");
  constexpr unsigned npe = 8, n_alpha = kIncompatibleModes, n_u = 3 * npe;
  const unsigned nq = model.quadrature_points_per_element;
  IncompatibleModeMatrices matrices;
  matrices.mode_stiffness_inverse.resize(model.n_elements * n_alpha * n_alpha);
  matrices.mode_coupling.resize(model.n_elements * n_alpha * n_u);
  for (std::size_t e = 0; e < model.n_elements; ++e) {
    Eigen::Matrix<double, n_alpha, n_alpha> k_aa = Eigen::Matrix<double, n_alpha, n_alpha>::Zero();
    double* k_au = &matrices.mode_coupling[e * n_alpha * n_u];
    for (unsigned q = 0; q < nq; ++q) {
      const std::size_t point = e * nq + q;
      const double w = model.jxw[point];
      const double* modes = &model.enhanced_gradients[point * 9];  // G_k, k = 0..2
      const double* grad = &model.shape_gradients[point * npe * 3];
      for (unsigned i = 0; i < 3; ++i)
        for (unsigned k = 0; k < 3; ++k) {
          const unsigned row = 3 * i + k;  // alpha_ik
          for (unsigned m = 0; m < 3; ++m)
            for (unsigned l = 0; l < 3; ++l)
              k_aa(row, 3 * m + l) += w * isotropic_pair(lambda, mu, &modes[3 * k], i, &modes[3 * l], m);
          for (unsigned a = 0; a < npe; ++a)
            for (unsigned m = 0; m < 3; ++m)
              k_au[row * n_u + 3 * a + m] += w * isotropic_pair(lambda, mu, &modes[3 * k], i, &grad[3 * a], m);
        }
    }
    const Eigen::LLT<Eigen::Matrix<double, n_alpha, n_alpha>> factor(k_aa);
    if (factor.info() != Eigen::Success)
      throw std::runtime_error("incompatible modes: element " + std::to_string(e) +
                               " has a singular mode stiffness (degenerate element)");
    const Eigen::Matrix<double, n_alpha, n_alpha> inverse =
        factor.solve(Eigen::Matrix<double, n_alpha, n_alpha>::Identity());
    for (unsigned r = 0; r < n_alpha; ++r)
      for (unsigned c = 0; c < n_alpha; ++c)
        matrices.mode_stiffness_inverse[(e * n_alpha + r) * n_alpha + c] = inverse(r, c);
  }
  return matrices;
}

}  // namespace fdcosim::fe
