// Pipe material laws.
// - Kondner (paper eq. 14): in uniaxial stress the 3D law must give
//   sigma = E_i eps / (1 + eta eps) with zero lateral stress; both are closed
//   forms evaluated in a few operations, so they agree to round-off (1e-12).
// - eta = 0 is the linear-elastic law: identical formulas, round-off (1e-12).
// - The strain-stiffening law in uniaxial stress gives
//   sigma = E_i (1 + kappa |eps|) eps, a closed form: round-off (1e-12).
// - Tangents are the derivatives of the stresses: checked against central
//   differences with step 1e-6 of the strain, truncation ~1e-10 relative;
//   tolerance 1e-6.
#include "fe_test_support.hpp"

#include <fdcosim/fe/kondner_hyperbolic.hpp>
#include <fdcosim/fe/linear_elastic.hpp>
#include <fdcosim/fe/strain_stiffening.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace fdcosim::fe {
namespace {

Sym6 uniaxial_stress_strain(double eps, double nu) { return {eps, -nu * eps, -nu * eps, 0, 0, 0}; }

TEST(Kondner, UniaxialResponseIsEquation14) {
  const double e_i = 550e6, nu = 0.46, eta = 9.0;
  const KondnerHyperbolic law(e_i, nu, eta);
  for (double eps : {1e-5, 1e-4, 1e-3, 3.8e-3, 0.01, 0.03, 0.05}) {
    const Sym6 sigma = law.stress(uniaxial_stress_strain(eps, nu), nullptr);
    const double expected = e_i * eps / (1.0 + eta * eps);
    EXPECT_NEAR(sigma[0] / expected, 1.0, 1e-12) << "eps = " << eps;
    EXPECT_NEAR(sigma[1] / expected, 0.0, 1e-12);
    EXPECT_NEAR(sigma[2] / expected, 0.0, 1e-12);
    // Compression mirrors tension (the equivalent strain is |eps|).
    const Sym6 compressed = law.stress(uniaxial_stress_strain(-eps, nu), nullptr);
    EXPECT_NEAR(compressed[0] / -expected, 1.0, 1e-12);
  }
}

TEST(Kondner, UniaxialResponseHoldsAlongAnyAxis) {
  const double nu = 0.46;
  const KondnerHyperbolic law(550e6, nu, 9.0);
  const double eps = 0.02;
  const Sym6 sigma = law.stress({-nu * eps, -nu * eps, eps, 0, 0, 0}, nullptr);
  EXPECT_NEAR(sigma[2] / (550e6 * eps / (1 + 9.0 * eps)), 1.0, 1e-12);
}

TEST(Kondner, EtaZeroIsLinearElastic) {
  const KondnerHyperbolic kondner(550e6, 0.46, 0.0);
  const LinearElastic linear(550e6, 0.46);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> strain(-0.02, 0.02);
  for (int sample = 0; sample < 50; ++sample) {
    Sym6 eps;
    for (double& value : eps) value = strain(random);
    const Sym6 a = kondner.stress(eps, nullptr), b = linear.stress(eps, nullptr);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(a[i], b[i], 1e-12 * 550e6 * 0.02);
    Tangent81 ta, tb;
    kondner.tangent(eps, nullptr, ta);
    linear.tangent(eps, nullptr, tb);
    for (int i = 0; i < 81; ++i) EXPECT_NEAR(ta[i], tb[i], 1e-12 * 550e6);
  }
}

TEST(StrainStiffening, UniaxialResponseStiffensLinearlyWithStrain) {
  const double e_i = 550e6, nu = 0.46, kappa = 300.0;
  const StrainStiffening law(e_i, nu, kappa);
  for (double eps : {1e-5, 1e-3, 1.0 / 300.0, 0.01, 0.03}) {
    const Sym6 sigma = law.stress(uniaxial_stress_strain(eps, nu), nullptr);
    const double expected = e_i * (1.0 + kappa * eps) * eps;
    EXPECT_NEAR(sigma[0] / expected, 1.0, 1e-12) << "eps = " << eps;
    EXPECT_NEAR(sigma[1] / expected, 0.0, 1e-12);
    const Sym6 compressed = law.stress(uniaxial_stress_strain(-eps, nu), nullptr);
    EXPECT_NEAR(compressed[0] / -expected, 1.0, 1e-12);
  }
}

void expect_tangent_is_derivative(const Material& law, const Sym6& eps) {
  Tangent81 tangent;
  law.tangent(eps, nullptr, tangent);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      // Perturb the symmetric pair (k,l),(l,k) by h/2 each: d sigma / d eps_kl symmetrised.
      Sym6 plus = eps, minus = eps;
      plus[sym_index(k, l)] += (k == l ? h : 0.5 * h);
      minus[sym_index(k, l)] -= (k == l ? h : 0.5 * h);
      const Sym6 sp = law.stress(plus, nullptr), sm = law.stress(minus, nullptr);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const double numeric = (sp[sym_index(i, j)] - sm[sym_index(i, j)]) / (2 * h);
          const double analytic = k == l ? tangent[tangent_index(i, j, k, l)]
                                         : 0.5 * (tangent[tangent_index(i, j, k, l)] + tangent[tangent_index(i, j, l, k)]);
          EXPECT_NEAR(numeric, analytic, 1e-6 * law.initial_youngs_modulus())
              << law.name() << " d sigma_" << i << j << " / d eps_" << k << l;
        }
    }
}

TEST(Materials, TangentsAreTheDerivativesOfTheStresses) {
  const Sym6 eps{0.012, -0.004, -0.006, 0.003, -0.002, 0.005};
  expect_tangent_is_derivative(LinearElastic(550e6, 0.46), eps);
  expect_tangent_is_derivative(KondnerHyperbolic(550e6, 0.46, 9.0), eps);
  expect_tangent_is_derivative(KondnerHyperbolic(550e6, 0.3, 25.0), eps);
  expect_tangent_is_derivative(StrainStiffening(550e6, 0.46, 300.0), eps);
}

TEST(Materials, ChosenByNameInTheCase) {
  using testing::settings_from;
  EXPECT_EQ(settings_from("[fe]\n").material->name(), "linear_elastic");
  // Keys another option makes meaningless are refused, naming it: a pull on a
  // leading end that is not pulled, gravity without the self weight.
  const auto message_of = [&](const std::string& text) {
    try {
      settings_from(text);
    } catch (const casefile::CaseError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  const std::string pull = message_of("[fe]\n[fe.supports]\nleading_end = \"fixed\"\n[fe.pull]\nspeed = 0.1\n");
  EXPECT_NE(pull.find("fe.pull.speed = 0.1: meaningless with fe.supports.leading_end = \"fixed\""), std::string::npos)
      << pull;
  EXPECT_EQ(message_of("[fe]\n[fe.pull]\nspeed = 0.1\n"), "");
  const std::string gravity = message_of("[fe]\n[fe.loads]\ngravity = [0, 0, -9.81]\n");
  EXPECT_NE(gravity.find("meaningless with fe.loads.self_weight = false"), std::string::npos) << gravity;
  const FeSettings kondner = settings_from("[fe.material]\nlaw = \"kondner\"\neta = 5.0\n");
  EXPECT_EQ(kondner.material->name(), "kondner");
  EXPECT_FALSE(kondner.material->is_linear());
  // A key of another law is an unknown key; a bad name lists the choices.
  EXPECT_THROW(settings_from("[fe.material]\nlaw = \"linear_elastic\"\neta = 5.0\n"), casefile::CaseError);
  try {
    settings_from("[fe.material]\nlaw = \"steel\"\n");
    FAIL() << "an unknown law must be refused";
  } catch (const casefile::CaseError& error) {
    EXPECT_NE(std::string(error.what()).find("fe.material.law"), std::string::npos) << error.what();
  }
  const FeSettings stiffening = settings_from("[fe.material]\nlaw = \"strain_stiffening\"\nkappa = 50\n");
  EXPECT_EQ(stiffening.material->name(), "strain_stiffening");
  const auto names = material_law_names();
  EXPECT_EQ(names.size(), 3u);
}

TEST(FeCase, BadValuesNameTheirKey) {
  using testing::settings_from;
  try {
    settings_from("[fe.pipe]\nwall_thickness = -1\n");
    FAIL();
  } catch (const casefile::CaseError& error) {
    EXPECT_NE(std::string(error.what()).find("fe.pipe.wall_thickness"), std::string::npos) << error.what();
  }
  EXPECT_THROW(settings_from("[fe.pull]\nspede = 1\n"), casefile::CaseError);
  EXPECT_THROW(settings_from("[fe]\nelement_degree = 1\n"), casefile::CaseError);
}

}  // namespace
}  // namespace fdcosim::fe
