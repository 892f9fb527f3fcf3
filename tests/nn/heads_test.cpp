// Categorical (with temperature tau) and diagonal-Gaussian heads: log-prob and entropy
// gradients against finite differences, values against closed forms, sampling frequencies.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "components/nn/categorical.hpp"
#include "components/nn/gaussian.hpp"
#include "tests/nn/gradcheck.hpp"

namespace erts::nn {
namespace {

using testing::expect_gradient;
using testing::random_matrix;
using testing::span_of;
using Cat = Categorical<double>;

constexpr Index kA = 4, kB = 6;

class CategoricalGrad : public ::testing::TestWithParam<double> {};  // tau

TEST_P(CategoricalGrad, LogProbAndEntropyGradientsAccountForTau) {
  const double tau = GetParam();
  rng::Generator g(31);
  // Logits scale with tau so that z = logits / tau stays O(1) and no gradient underflows.
  Matrix<double> logits = random_matrix(kA, kB, g, std::min(1.0, 2 * tau));
  const std::vector<int> actions{0, 3, 1, 2, 3, 0};
  std::vector<double> wl(kB), we(kB);
  for (Index b = 0; b < kB; ++b) wl[b] = g.standard_normal(), we[b] = g.standard_normal();
  auto loss_terms = [&](bool use_lp, bool use_ent) {
    std::vector<double> lp(kB), ent(kB);
    Cat::log_prob(logits, actions, tau, lp);
    Cat::entropy(logits, tau, ent);
    double s = 0;
    for (Index b = 0; b < kB; ++b) s += (use_lp ? wl[b] * lp[b] : 0) + (use_ent ? we[b] * ent[b] : 0);
    return s;
  };
  Matrix<double> d;
  Cat::backward(logits, actions, tau, wl, {}, d);
  expect_gradient(span_of(logits), span_of(d), [&] { return loss_terms(true, false); },
                  "categorical log-prob");
  Cat::backward(logits, actions, tau, {}, we, d);
  expect_gradient(span_of(logits), span_of(d), [&] { return loss_terms(false, true); },
                  "categorical entropy");
  Cat::backward(logits, actions, tau, wl, we, d);
  expect_gradient(span_of(logits), span_of(d), [&] { return loss_terms(true, true); },
                  "categorical log-prob + entropy");
}

INSTANTIATE_TEST_SUITE_P(Taus, CategoricalGrad, ::testing::Values(0.1, 0.5, 1.0, 2.5));

TEST(Categorical, ValuesMatchSoftmaxOverTau) {
  Matrix<double> logits(3, 1);
  logits << 1.0, 2.0, 0.5;
  const double tau = 0.5;
  const double e[3] = {std::exp(2.0), std::exp(4.0), std::exp(1.0)}, z = e[0] + e[1] + e[2];
  Vector<double> p(3);
  Cat::probs(logits.col(0), tau, p);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(p[j], e[j] / z, 1e-15);
  std::vector<double> lp(1), ent(1);
  const std::vector<int> a{2};
  Cat::log_prob(logits, a, tau, lp);
  EXPECT_NEAR(lp[0], std::log(e[2] / z), 1e-14);
  Cat::entropy(logits, tau, ent);
  double h = 0;
  for (int j = 0; j < 3; ++j) h -= e[j] / z * std::log(e[j] / z);
  EXPECT_NEAR(ent[0], h, 1e-14);
  EXPECT_EQ(Cat::argmax(logits.col(0)), 1);
  EXPECT_THROW(Cat::log_prob(logits, a, 0.0, lp), std::invalid_argument);
  const std::vector<int> bad{3};
  EXPECT_THROW(Cat::log_prob(logits, bad, tau, lp), std::out_of_range);
}

TEST(Categorical, SamplingFrequenciesFollowTau) {
  Vector<double> logits(3);
  logits << 0.0, 1.0, -0.5;
  for (double tau : {0.3, 1.0, 3.0}) {
    Vector<double> p(3);
    Cat::probs(logits, tau, p);
    rng::Generator g(41);
    std::vector<int> count(3, 0);
    const int n = 200000;
    for (int i = 0; i < n; ++i) ++count[static_cast<std::size_t>(Cat::sample(logits, tau, g))];
    for (int j = 0; j < 3; ++j)  // 5 standard errors
      EXPECT_NEAR(count[j] / double(n), p[j], 5 * std::sqrt(p[j] * (1 - p[j]) / n)) << tau;
  }
  rng::Generator a(5), b(5);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(Cat::sample(logits, 1.0, a), Cat::sample(logits, 1.0, b));
}

using G = Gaussian<double>;

TEST(Gaussian, LogProbAndEntropyGradientsMatchFiniteDifferences) {
  rng::Generator g(51);
  constexpr Index D = 3;
  Matrix<double> mean = random_matrix(D, kB, g), log_std = random_matrix(D, kB, g, 0.5);
  const Matrix<double> actions = random_matrix(D, kB, g);
  std::vector<double> wl(kB), we(kB);
  for (Index b = 0; b < kB; ++b) wl[b] = g.standard_normal(), we[b] = g.standard_normal();
  auto loss = [&] {
    std::vector<double> lp(kB), ent(kB);
    G::log_prob(mean, log_std, actions, lp);
    G::entropy(log_std, ent);
    double s = 0;
    for (Index b = 0; b < kB; ++b) s += wl[b] * lp[b] + we[b] * ent[b];
    return s;
  };
  Matrix<double> dmean, dlog_std;
  G::backward(mean, log_std, actions, wl, we, dmean, dlog_std);
  expect_gradient(span_of(mean), span_of(dmean), loss, "gaussian mean");
  expect_gradient(span_of(log_std), span_of(dlog_std), loss, "gaussian log_std");
}

TEST(Gaussian, ValuesAndSampling) {
  Matrix<double> mean(2, 1), log_std(2, 1), a(2, 1);
  mean << 0.5, -1.0;
  log_std << std::log(2.0), std::log(0.5);
  a << 1.5, -1.25;
  std::vector<double> lp(1), ent(1);
  G::log_prob(mean, log_std, a, lp);
  const double l2pi = std::log(2 * std::numbers::pi);
  const double expect = (-0.5 * 0.25 - std::log(2.0) - 0.5 * l2pi) +
                        (-0.5 * 0.25 - std::log(0.5) - 0.5 * l2pi);
  EXPECT_NEAR(lp[0], expect, 1e-14);
  G::entropy(log_std, ent);
  EXPECT_NEAR(ent[0], 1.0 + l2pi + std::log(2.0) + std::log(0.5), 1e-14);

  rng::Generator g(61);
  Vector<double> s(2), sum = Vector<double>::Zero(2), sq = Vector<double>::Zero(2);
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    G::sample(mean.col(0), log_std.col(0), g, s);
    sum += s;
    sq += s.cwiseProduct(s);
  }
  const Vector<double> m = sum / n, var = sq / n - m.cwiseProduct(m);
  EXPECT_NEAR(m[0], 0.5, 0.03);
  EXPECT_NEAR(m[1], -1.0, 0.01);
  EXPECT_NEAR(std::sqrt(var[0]), 2.0, 0.03);
  EXPECT_NEAR(std::sqrt(var[1]), 0.5, 0.01);
}

}  // namespace
}  // namespace erts::nn
