// GRPO's pieces: group advantages, the clipped surrogate and its gradient through a policy
// network (against central finite differences), the k3 KL estimator on known distributions.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "components/agents/grpo.hpp"
#include "components/nn/categorical.hpp"
#include "components/nn/mlp.hpp"

using erts::GrpoAgent;

TEST(GrpoAdvantage, HandMadeGroup) {
  // returns 1, 2, 3, 6: mean 3, population variance (4 + 1 + 0 + 9) / 4 = 3.5
  std::vector<double> a = GrpoAgent::group_advantages({1, 2, 3, 6});
  const double s = std::sqrt(3.5);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_NEAR(a[0], -2 / (s + 1e-8), 1e-12);
  EXPECT_NEAR(a[1], -1 / (s + 1e-8), 1e-12);
  EXPECT_NEAR(a[2], 0.0, 1e-12);
  EXPECT_NEAR(a[3], 3 / (s + 1e-8), 1e-12);
  // Normalised: mean 0, population std 1 (up to the 1e-8).
  double m = std::accumulate(a.begin(), a.end(), 0.0) / 4;
  double v = 0;
  for (double x : a) v += (x - m) * (x - m);
  EXPECT_NEAR(m, 0.0, 1e-12);
  EXPECT_NEAR(v / 4, 1.0, 1e-7);
}

TEST(GrpoAdvantage, EqualReturnsGiveZeroNotNaN) {
  for (double x : GrpoAgent::group_advantages({-200, -200, -200})) {
    EXPECT_TRUE(std::isfinite(x));
    EXPECT_EQ(x, 0.0);
  }
}

TEST(GrpoSurrogate, ClippingAndDerivative) {
  double g = 0;
  // Inside the clip range the loss is -r A and the derivative -A r.
  double l = GrpoAgent::surrogate(std::log(1.1), 0.0, 2.0, 0.2, &g);
  EXPECT_NEAR(l, -2.2, 1e-12);
  EXPECT_NEAR(g, -2.2, 1e-12);
  // Positive advantage, ratio above 1 + eps: clipped, flat.
  l = GrpoAgent::surrogate(std::log(1.5), 0.0, 2.0, 0.2, &g);
  EXPECT_NEAR(l, -2.4, 1e-12);
  EXPECT_EQ(g, 0.0);
  // Negative advantage, ratio below 1 - eps: clipped, flat.
  l = GrpoAgent::surrogate(std::log(0.5), 0.0, -1.0, 0.2, &g);
  EXPECT_NEAR(l, 0.8, 1e-12);
  EXPECT_EQ(g, 0.0);
  // Negative advantage, ratio above 1 + eps: the unclipped term is the minimum (pessimistic).
  l = GrpoAgent::surrogate(std::log(1.5), 0.0, -1.0, 0.2, &g);
  EXPECT_NEAR(l, 1.5, 1e-12);
  EXPECT_NEAR(g, 1.5, 1e-12);
  // Finite differences of the scalar function where it is smooth.
  for (double lp : {-0.3, -0.1, 0.05, 0.15, 0.4}) {
    for (double adv : {-1.3, 0.7}) {
      double gd = 0;
      GrpoAgent::surrogate(lp, 0.0, adv, 0.2, &gd);
      const double h = 1e-6;
      double fd = (GrpoAgent::surrogate(lp + h, 0.0, adv, 0.2, nullptr) -
                   GrpoAgent::surrogate(lp - h, 0.0, adv, 0.2, nullptr)) /
                  (2 * h);
      EXPECT_NEAR(gd, fd, 1e-6) << "logp " << lp << " adv " << adv;
    }
  }
}

// The whole chain the agent uses: MLP -> categorical log-prob at tau -> mean clipped
// surrogate (+ beta k3), gradient w.r.t. every parameter against central differences.
TEST(GrpoSurrogate, PolicyGradientMatchesFiniteDifferences) {
  using Cat = erts::nn::Categorical<double>;
  erts::nn::MLPConfig cfg{.in = 3, .out = 3, .width = 5, .depth = 2,
                          .activation = erts::nn::Activation::tanh};
  erts::rng::Generator g(7);
  erts::nn::MLP<double> net(cfg, g);
  erts::nn::MLP<double> ref = net;
  for (auto& p : ref.params()) p += 0.05 * g.standard_normal();
  const int B = 6;
  erts::nn::Matrix<double> x(3, B);
  for (int j = 0; j < B; ++j)
    for (int i = 0; i < 3; ++i) x(i, j) = g.uniform(-1, 1);
  std::vector<int> actions = {0, 2, 1, 1, 0, 2};
  std::vector<double> adv = {1.2, -0.4, 0.8, -1.5, 0.3, 0.9};
  const double tau = 0.7, clip = 0.2, beta = 0.1;
  // logp_old: a perturbed policy so that some ratios fall outside the clip range but not
  // exactly on its edge.
  std::vector<double> logp_old(B);
  {
    erts::nn::MLP<double> old = net;
    for (auto& p : old.params()) p += 0.3 * g.standard_normal();
    Cat::log_prob(old.forward(x), actions, tau, logp_old);
  }
  std::vector<double> logp_ref(B);
  Cat::log_prob(ref.forward(x), actions, tau, logp_ref);

  auto loss = [&](erts::nn::MLP<double>& n, std::vector<double>* dlogp) {
    std::vector<double> lp(B);
    Cat::log_prob(n.forward(x), actions, tau, lp);
    double L = 0;
    for (int j = 0; j < B; ++j) {
      double gs = 0, gk = 0;
      L += GrpoAgent::surrogate(lp[j], logp_old[j], adv[j], clip, &gs) / B;
      L += beta * GrpoAgent::k3(lp[j], logp_ref[j], &gk) / B;
      if (dlogp) (*dlogp)[j] = (gs + beta * gk) / B;
    }
    return L;
  };
  std::vector<double> dlogp(B);
  loss(net, &dlogp);
  erts::nn::Matrix<double> dlogits;
  Cat::backward(net.forward(x), actions, tau, dlogp, {}, dlogits);
  net.zero_grad();
  net.backward(dlogits);
  std::vector<double> grad(net.grads().begin(), net.grads().end());
  const double h = 1e-6;
  auto params = net.params();
  for (std::size_t i = 0; i < params.size(); ++i) {
    const double p0 = params[i];
    params[i] = p0 + h;
    const double lp = loss(net, nullptr);
    params[i] = p0 - h;
    const double lm = loss(net, nullptr);
    params[i] = p0;
    const double fd = (lp - lm) / (2 * h);
    const double rel = std::abs(fd - grad[i]) / std::max(1e-8, std::abs(fd) + std::abs(grad[i]));
    EXPECT_LT(rel, 1e-6) << "parameter " << i << ": fd " << fd << " analytic " << grad[i];
  }
}

TEST(GrpoKl, K3ExpectationIsTheExactKl) {
  // Under pi, E[k3] = sum_a pi(a) (ref/pi - log(ref/pi) - 1) = KL(pi || ref), exactly.
  const std::vector<double> pi = {0.5, 0.3, 0.2}, ref = {0.2, 0.2, 0.6};
  double kl = 0, ek3 = 0;
  for (int a = 0; a < 3; ++a) {
    kl += pi[a] * std::log(pi[a] / ref[a]);
    ek3 += pi[a] * GrpoAgent::k3(std::log(pi[a]), std::log(ref[a]), nullptr);
  }
  EXPECT_NEAR(ek3, kl, 1e-12);
  EXPECT_NEAR(kl, 0.5 * std::log(2.5) + 0.3 * std::log(1.5) + 0.2 * std::log(1.0 / 3.0), 1e-12);
  // Identical distributions: zero, and k3 >= 0 everywhere.
  EXPECT_EQ(GrpoAgent::k3(std::log(0.3), std::log(0.3), nullptr), 0.0);
  for (double x : {-2.0, -0.5, 0.1, 1.7}) EXPECT_GE(GrpoAgent::k3(0.0, x, nullptr), 0.0);
  // Monte Carlo under pi converges to the same value (unbiased estimator).
  erts::rng::Generator g(3);
  double sum = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    double u = g.random();
    int a = u < 0.5 ? 0 : (u < 0.8 ? 1 : 2);
    sum += GrpoAgent::k3(std::log(pi[a]), std::log(ref[a]), nullptr);
  }
  EXPECT_NEAR(sum / n, kl, 5e-3);
}
