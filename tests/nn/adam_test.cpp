// Adam against the closed form of Kingma & Ba's update, global-norm clipping, and Adam + MLP
// learning a small regression, bit-identically on a second run.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/nn/adam.hpp"
#include "components/nn/mlp.hpp"

namespace erts::nn {
namespace {

TEST(Adam, MatchesBiasCorrectedUpdate) {
  const AdamConfig cfg{.lr = 0.01, .beta1 = 0.9, .beta2 = 0.99, .eps = 1e-8};
  Adam<double> adam(2, cfg);
  std::vector<double> p{1.0, -2.0}, ref = p, m(2, 0), v(2, 0);
  for (int t = 1; t <= 5; ++t) {
    const std::vector<double> g{0.5 * t, -0.1 / t};
    adam.step(p, g);
    for (int i = 0; i < 2; ++i) {
      m[i] = 0.9 * m[i] + 0.1 * g[i];
      v[i] = 0.99 * v[i] + 0.01 * g[i] * g[i];
      const double mh = m[i] / (1 - std::pow(0.9, t)), vh = v[i] / (1 - std::pow(0.99, t));
      ref[i] -= 0.01 * mh / (std::sqrt(vh) + 1e-8);
    }
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(p[i], ref[i], 1e-12) << "t=" << t;
  }
  EXPECT_EQ(adam.step_count(), 5);
  std::vector<double> wrong(3);
  EXPECT_THROW(adam.step(wrong, wrong), std::invalid_argument);
}

TEST(Adam, FirstStepMovesByLearningRate) {
  Adam<float> adam(3, AdamConfig{.lr = 1e-3});
  std::vector<float> p{0, 0, 0};
  const std::vector<float> g{4.0f, -0.01f, 1e3f};
  adam.step(p, g);
  EXPECT_NEAR(p[0], -1e-3f, 1e-8f);
  EXPECT_NEAR(p[1], 1e-3f, 1e-8f);
  EXPECT_NEAR(p[2], -1e-3f, 1e-8f);
}

TEST(ClipGradNorm, ScalesOnlyAboveTheThresholdAndReturnsPreClipNorm) {
  std::vector<double> a{3.0, 0.0}, b{4.0};
  const double n = clip_grad_norm<double>({std::span(a), std::span(b)}, 1.0);
  EXPECT_DOUBLE_EQ(n, 5.0);
  EXPECT_NEAR(global_norm<double>({std::span<const double>(a), std::span<const double>(b)}), 1.0,
              1e-6);
  EXPECT_NEAR(a[0] / b[0], 0.75, 1e-15);  // direction kept
  std::vector<float> c{0.3f, 0.4f};
  EXPECT_NEAR(clip_grad_norm<float>(std::span(c), 1.0), 0.5, 1e-7);
  EXPECT_EQ(c[0], 0.3f);  // below the threshold: untouched
}

// Fit y = sin(x0) * x1 with a 2-16-16-1 tanh MLP; returns the final params.
std::vector<float> train(double* final_loss) {
  rng::Generator init(3), data(4);
  MLP<float> net(MLPConfig{.in = 2, .out = 1, .width = 16, .depth = 2}, init);
  Adam<float> adam(net.param_count(), AdamConfig{.lr = 1e-2});
  Matrix<float> x(2, 64), y(1, 64);
  double loss = 0;
  for (int it = 0; it < 400; ++it) {
    for (Index j = 0; j < 64; ++j) {
      x(0, j) = static_cast<float>(data.uniform(-2, 2));
      x(1, j) = static_cast<float>(data.uniform(-1, 1));
      y(0, j) = std::sin(x(0, j)) * x(1, j);
    }
    const Matrix<float> err = net.forward(x) - y;
    loss = err.squaredNorm() / 64.0;
    net.zero_grad();
    net.backward(err * (2.0f / 64.0f));
    clip_grad_norm<float>(net.grads(), 1.0);
    adam.step(net.params(), net.grads());
  }
  *final_loss = loss;
  return {net.params().begin(), net.params().end()};
}

TEST(Adam, TrainsAnMlpDeterministically) {
  double l1 = 0, l2 = 0;
  const auto p1 = train(&l1), p2 = train(&l2);
  EXPECT_LT(l1, 0.01);  // the target's variance is about 0.2
  EXPECT_EQ(l1, l2);
  EXPECT_TRUE(std::equal(p1.begin(), p1.end(), p2.begin()));  // bit-identical
}

}  // namespace
}  // namespace erts::nn
