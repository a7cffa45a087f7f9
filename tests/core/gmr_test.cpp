// GMR (eq. 18–20) against a deliberately plain implementation written from the
// paper's formulas on the raw GMM, with dynamic Eigen and no precomputation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>

#include "pvg/gmr/evaluate.hpp"
#include "random_gmm.hpp"

namespace pvg {
namespace {

struct PlainGmr {
  Eigen::Vector3d mean, derivative;
  Eigen::Matrix3d cov;
};

// β by direct normalisation of π_e N(s; μ_S, σ_S²); dβ/ds by the quotient rule. The
// weights are long double (range to 1e-4951) so the direct form does not underflow.
PlainGmr plain_gmr(const host::Gmm4& gmm, double s, double floor_m2) {
  using Wide = long double;
  const auto n = gmm.components.size();
  std::vector<Wide> w(n), dw(n);
  std::vector<Eigen::Vector3d> local(n), slope(n);
  std::vector<Eigen::Matrix3d> cond(n);
  for (std::size_t e = 0; e < n; ++e) {
    const auto& g = gmm.components[e];
    const double var = g.covariance(0, 0);
    const Wide d = static_cast<Wide>(s - g.mean(0));
    const Wide pdf = std::exp(-0.5L * d * d / static_cast<Wide>(var)) /
                     std::sqrt(2 * std::numbers::pi_v<Wide> * static_cast<Wide>(var));
    w[e] = static_cast<Wide>(g.prior) * pdf;
    dw[e] = w[e] * (-d / static_cast<Wide>(var));
    const Eigen::Vector3d sxs = g.covariance.block<3, 1>(1, 0);
    slope[e] = sxs / var;
    local[e] = g.mean.tail<3>() + slope[e] * (s - g.mean(0));
    cond[e] = g.covariance.block<3, 3>(1, 1) - sxs * sxs.transpose() / var;
  }
  Wide sum = 0, dsum = 0;
  for (std::size_t e = 0; e < n; ++e) {
    sum += w[e];
    dsum += dw[e];
  }
  PlainGmr out{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()};
  for (std::size_t e = 0; e < n; ++e) {
    const auto beta = static_cast<double>(w[e] / sum);
    const auto dbeta = static_cast<double>((dw[e] * sum - w[e] * dsum) / (sum * sum));
    out.mean += beta * local[e];
    out.derivative += dbeta * local[e] + beta * slope[e];
    out.cov += beta * beta * cond[e];
  }
  out.cov += floor_m2 * Eigen::Matrix3d::Identity();
  return out;
}

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

constexpr double kFloor = 2.5e-5;

TEST(Gmr, DoubleMatchesPlainImplementation) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> phase(-0.2, 1.2);
  for (int trial = 0; trial < 400; ++trial) {
    const auto gmm = test::random_gmm(rng, 1 + trial % 16);
    const auto model = test::precomputed(gmm);
    for (int k = 0; k < 10; ++k) {
      const double s = phase(rng);
      const auto ref = plain_gmr(gmm, s, kFloor);
      const auto got = evaluate_gmr(model, s, kFloor);
      ASSERT_LE(max_abs(got.mean - ref.mean), 1e-12) << "trial " << trial << " s " << s;
      ASSERT_LE(max_abs(got.d_mean_ds - ref.derivative), 1e-12 * std::max(1.0, max_abs(ref.derivative)))
          << "trial " << trial << " s " << s;
      ASSERT_LE(max_abs(got.cov - ref.cov), 1e-12) << "trial " << trial << " s " << s;
    }
  }
}

TEST(Gmr, FloatMatchesPlainImplementationRelatively) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  for (int trial = 0; trial < 400; ++trial) {
    const auto gmm = test::random_gmm(rng, 1 + trial % 16);
    const auto model_f = convert_model<float>(test::precomputed(gmm));
    for (int k = 0; k < 10; ++k) {
      const float s = static_cast<float>(phase(rng));
      const auto ref = plain_gmr(gmm, static_cast<double>(s), kFloor);
      const auto got = evaluate_gmr(model_f, s, 2.5e-5f);
      const auto rel = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
        return max_abs(a - b) / std::max(max_abs(b), 1e-12);
      };
      ASSERT_LE(rel(got.mean.cast<double>(), ref.mean), 1e-5) << "trial " << trial;
      ASSERT_LE(rel(got.cov.cast<double>(), ref.cov), 1e-5) << "trial " << trial;
      // The derivative sums terms of both signs; measure it against their scale.
      const double scale = std::max(max_abs(ref.derivative), 1.0);
      ASSERT_LE(max_abs(got.d_mean_ds.cast<double>() - ref.derivative) / scale, 1e-5) << "trial " << trial;
    }
  }
}

TEST(Gmr, DerivativeMatchesCentralFiniteDifference) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const auto model = test::precomputed(test::random_gmm(rng, 1 + trial % 16));
    const double s = phase(rng);
    constexpr double h = 1e-6;
    const Eigen::Vector3d fd =
        (evaluate_gmr(model, s + h, kFloor).mean - evaluate_gmr(model, s - h, kFloor).mean) / (2 * h);
    const Eigen::Vector3d an = evaluate_gmr(model, s, kFloor).d_mean_ds;
    ASSERT_LE(max_abs(an - fd), 1e-6 * std::max(1.0, max_abs(fd))) << "trial " << trial;
  }
}

TEST(Gmr, FarFromEveryGaussianStaysFiniteAndNormalised) {
  std::mt19937_64 rng(4);
  const auto model = test::precomputed(test::random_gmm(rng, 8));
  for (double s : {-1e6, -1e3, 1e3, 1e6}) {
    const auto got = evaluate_gmr(model, s, kFloor);
    EXPECT_TRUE(got.mean.allFinite()) << s;
    EXPECT_TRUE(got.d_mean_ds.allFinite()) << s;
    EXPECT_TRUE(got.cov.allFinite()) << s;
    // Responsibilities still sum to 1: the covariance keeps at least one β² ≥ 1/E².
    EXPECT_GT(got.cov.trace(), 3 * kFloor) << s;
  }
}

TEST(Gmr, SingleGaussianIsItsConditionalLine) {
  std::mt19937_64 rng(5);
  const auto gmm = test::random_gmm(rng, 1);
  const auto model = test::precomputed(gmm);
  const auto& g = gmm.components[0];
  const Eigen::Vector3d slope = g.covariance.block<3, 1>(1, 0) / g.covariance(0, 0);
  for (double s : {0.0, 0.3, 1.0}) {
    const auto got = evaluate_gmr(model, s, 0.0);
    EXPECT_LE(max_abs(got.mean - (g.mean.tail<3>() + slope * (s - g.mean(0)))), 1e-14);
    EXPECT_LE(max_abs(got.d_mean_ds - slope), 1e-14);
  }
}

// The tick's table (gmr/table.hpp): 15 scalars per Gaussian, the same values as the
// descriptive model: log π + the normaliser summed in the scalar as the tick summed them,
// C_e's upper triangle, and the mean of C(i, j) and C(j, i) where a model is not symmetric.
static_assert(sizeof(GmrTerm<float>) == 15 * sizeof(float), "60 B per Gaussian in float");
static_assert(sizeof(GmrTerm<double>) == 15 * sizeof(double));

TEST(GmrTable, HoldsTheModelsTermsAndItsUpperTriangle) {
  std::mt19937_64 rng(6);
  const auto model = convert_model<float>(test::precomputed(test::random_gmm(rng, 16)));
  const auto table = compile_gmr(model);
  ASSERT_EQ(table.count, model.count);
  for (int e = 0; e < model.count; ++e) {
    const auto& g = model.components[static_cast<std::size_t>(e)];
    const auto& t = table.terms[static_cast<std::size_t>(e)];
    EXPECT_EQ(t.log_weight, g.log_prior + g.log_norm_s) << e;
    EXPECT_EQ(t.mean_s, g.mean_s);
    EXPECT_EQ(t.inv_var_s, g.inv_var_s);
    EXPECT_EQ(t.mean_x, g.mean_x);
    EXPECT_EQ(t.slope, g.slope);
    for (int i = 0; i < 3; ++i) {
      for (int j = i; j < 3; ++j) EXPECT_EQ(t.cond_cov[upper_index(i, j)], g.cond_cov(i, j)) << e << i << j;
    }
  }
  GmrModel<float, 16> skew = model;
  skew.components[0].cond_cov(0, 2) += 1e-6f;
  const float want = 0.5f * (skew.components[0].cond_cov(0, 2) + skew.components[0].cond_cov(2, 0));
  EXPECT_EQ(compile_gmr(skew).terms[0].cond_cov[upper_index(0, 2)], want);
}

// The table evaluates bit for bit as the evaluation on the 19-value model did before
// it (written out here as it was: log π and the normaliser added at every evaluation,
// Σ β² C summed over all 9 entries), and Σ_vm comes out exactly symmetric.
template <int N>
GmrSample<float> model_form_gmr(const GmrModel<float, N>& model, float s, float floor_m2) {
  std::array<float, N> log_w, gamma, beta;
  float log_w_max = -std::numeric_limits<float>::max();
  for (int e = 0; e < model.count; ++e) {
    const auto& g = model.components[static_cast<std::size_t>(e)];
    const float ds = s - g.mean_s;
    log_w[static_cast<std::size_t>(e)] = g.log_prior + g.log_norm_s - 0.5f * ds * ds * g.inv_var_s;
    gamma[static_cast<std::size_t>(e)] = -ds * g.inv_var_s;
    log_w_max = std::max(log_w_max, log_w[static_cast<std::size_t>(e)]);
  }
  float sum = 0;
  for (int e = 0; e < model.count; ++e) {
    beta[static_cast<std::size_t>(e)] = math::exp(log_w[static_cast<std::size_t>(e)] - log_w_max);
    sum += beta[static_cast<std::size_t>(e)];
  }
  const float inv_sum = math::reciprocal(sum);
  float mean_gamma = 0;
  for (int e = 0; e < model.count; ++e) {
    beta[static_cast<std::size_t>(e)] *= inv_sum;
    mean_gamma += beta[static_cast<std::size_t>(e)] * gamma[static_cast<std::size_t>(e)];
  }
  GmrSample<float> out;
  for (int e = 0; e < model.count; ++e) {
    const auto& g = model.components[static_cast<std::size_t>(e)];
    const float b = beta[static_cast<std::size_t>(e)];
    const Vec3<float> local = g.mean_x + g.slope * (s - g.mean_s);
    const float d_beta = b * (gamma[static_cast<std::size_t>(e)] - mean_gamma);
    out.mean += b * local;
    out.d_mean_ds += d_beta * local + b * g.slope;
    out.cov += (b * b) * g.cond_cov;
  }
  out.cov.diagonal().array() += floor_m2;
  return out;
}

TEST(GmrTable, EvaluatesAsTheModelFormBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> phase(-0.2, 1.2);
  for (int trial = 0; trial < 50; ++trial) {
    const auto model = convert_model<float>(test::precomputed(test::random_gmm(rng, 1 + trial % 16)));
    const auto table = compile_gmr(model);
    for (int k = 0; k < 10; ++k) {
      const auto s = static_cast<float>(phase(rng));
      const auto got = evaluate_gmr(table, s, 2.5e-5f);
      const auto want = model_form_gmr(model, s, 2.5e-5f);
      ASSERT_EQ(got.mean, want.mean) << "trial " << trial << " s " << s;
      ASSERT_EQ(got.d_mean_ds, want.d_mean_ds) << "trial " << trial << " s " << s;
      ASSERT_EQ(got.cov, want.cov) << "trial " << trial << " s " << s;
      ASSERT_EQ(got.cov, got.cov.transpose()) << "trial " << trial;
    }
  }
}

}  // namespace
}  // namespace pvg
