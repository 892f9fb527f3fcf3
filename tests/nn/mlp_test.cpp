// Linear and MLP: gradients against finite differences (tanh, so no ReLU kink inside the
// difference), per-step forward equal to the batch forward, target-network updates, init.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/nn/mlp.hpp"
#include "tests/nn/gradcheck.hpp"

namespace erts::nn {
namespace {

using testing::expect_gradient;
using testing::random_matrix;
using testing::span_of;

TEST(Linear, GradientsMatchFiniteDifferences) {
  rng::Generator g(1);
  Linear<double> lin(5, 3);
  lin.init(Init::xavier_uniform, 1.0, g);
  for (auto& b : lin.bias()) b = g.standard_normal();
  Matrix<double> x = random_matrix(5, 7, g);
  const Matrix<double> r = random_matrix(3, 7, g);  // L = sum(r .* Y)
  auto loss = [&] { return lin.forward(x).cwiseProduct(r).sum(); };
  lin.zero_grad();
  lin.forward(x);
  Matrix<double> dx;
  lin.backward(r, &dx);
  std::vector<double> grads(lin.grads().begin(), lin.grads().end());
  expect_gradient(lin.params(), grads, loss, "Linear params");
  expect_gradient(span_of(x), span_of(dx), loss, "Linear input");
}

TEST(Linear, BackwardAccumulatesUntilZeroGrad) {
  rng::Generator g(2);
  Linear<double> lin(3, 2);
  lin.init(Init::orthogonal, 1.0, g);
  const Matrix<double> x = random_matrix(3, 4, g), r = random_matrix(2, 4, g);
  lin.zero_grad();
  lin.forward(x);
  lin.backward(r);
  std::vector<double> once(lin.grads().begin(), lin.grads().end());
  lin.backward(r);
  for (std::size_t i = 0; i < once.size(); ++i) EXPECT_DOUBLE_EQ(lin.grads()[i], 2 * once[i]);
  lin.zero_grad();
  for (double v : lin.grads()) EXPECT_EQ(v, 0.0);
}

class MLPGrad : public ::testing::TestWithParam<int> {};  // depth

// net's parameter and input gradients (random biases, a batch of 5) against finite differences.
void expect_mlp_gradients(MLP<double>& net, rng::Generator& g) {
  for (Index l = 0; l < net.num_layers(); ++l)
    for (auto& b : net.bias(l)) b = 0.1 * g.standard_normal();
  Matrix<double> x = random_matrix(net.in(), 5, g);
  const Matrix<double> r = random_matrix(net.out(), 5, g);
  auto loss = [&] { return net.forward(x).cwiseProduct(r).sum(); };
  net.zero_grad();
  net.forward(x);
  Matrix<double> dx;
  net.backward(r, &dx);
  std::vector<double> grads(net.grads().begin(), net.grads().end());
  expect_gradient(net.params(), grads, loss, "MLP params");
  expect_gradient(span_of(x), span_of(dx), loss, "MLP input");
}

TEST_P(MLPGrad, TanhGradientsMatchFiniteDifferences) {
  rng::Generator g(10 + GetParam());
  MLPConfig cfg{.in = 4, .out = 3, .width = 6, .depth = GetParam(),
                .activation = Activation::tanh};
  MLP<double> net(cfg, g);
  expect_mlp_gradients(net, g);
}

INSTANTIATE_TEST_SUITE_P(Depths, MLPGrad, ::testing::Values(0, 1, 2, 3));

// Per-layer widths (CleanRL dqn.py's 120-84 Q-network, here 7-3): the layout follows them and
// the backward pass matches finite differences.
TEST(MLP, PerLayerWidthsLayoutAndGradients) {
  rng::Generator g(77);
  MLPConfig cfg{.in = 4, .out = 2, .activation = Activation::relu, .widths = {7, 3}};
  MLP<double> net(cfg, g);
  ASSERT_EQ(net.num_layers(), 3);
  EXPECT_EQ(net.param_count(), (4 * 7 + 7) + (7 * 3 + 3) + (3 * 2 + 2));
  EXPECT_EQ(net.weight(0).rows(), 7);
  EXPECT_EQ(net.weight(1).rows(), 3);
  EXPECT_EQ(net.weight(1).cols(), 7);
  expect_mlp_gradients(net, g);
  // Uniform widths are the width x depth network, draw for draw.
  rng::Generator g1(5), g2(5);
  MLP<float> listed(MLPConfig{.in = 4, .out = 2, .widths = {16, 16}}, g1);
  MLP<float> shaped(MLPConfig{.in = 4, .out = 2, .width = 16, .depth = 2}, g2);
  EXPECT_TRUE(std::equal(listed.params().begin(), listed.params().end(), shaped.params().begin(),
                         shaped.params().end()));
}

TEST(MLP, ReluBackwardMatchesHandDerivative) {
  // ReLU has a kink, so instead of finite differences: compare with an explicit chain rule.
  rng::Generator g(3);
  MLPConfig cfg{.in = 3, .out = 2, .width = 5, .depth = 1, .activation = Activation::relu};
  MLP<double> net(cfg, g);
  const Matrix<double> x = random_matrix(3, 4, g), r = random_matrix(2, 4, g);
  net.zero_grad();
  net.forward(x);
  net.backward(r);
  Matrix<double> w0 = net.weight(0), w1 = net.weight(1);
  Matrix<double> h = ((w0 * x).colwise() + net.bias(0)).cwiseMax(0.0);
  Matrix<double> dh = (w1.transpose() * r).cwiseProduct((h.array() > 0).cast<double>().matrix());
  EXPECT_TRUE(net.weight_grad(1).isApprox(r * h.transpose(), 1e-12));
  EXPECT_TRUE(net.weight_grad(0).isApprox(dh * x.transpose(), 1e-12));
  EXPECT_TRUE(net.bias_grad(0).isApprox(dh.rowwise().sum(), 1e-12));
}

TEST(MLP, SingleForwardEqualsBatchColumn) {
  rng::Generator g(4);
  MLPConfig cfg{.in = 4, .out = 2, .width = 64, .depth = 2, .activation = Activation::relu};
  MLP<float> net(cfg, g);
  Matrix<float> x = random_matrix(4, 8, g).cast<float>();
  const Matrix<float> y = net.forward(x);
  for (Index j = 0; j < 8; ++j) {
    std::vector<float> obs(x.col(j).data(), x.col(j).data() + 4);
    const Vector<float>& q = net.forward_single(std::span<const float>(obs));
    for (Index i = 0; i < 2; ++i) EXPECT_NEAR(q[i], y(i, j), 1e-5f);
  }
}

TEST(MLP, ParamsLayoutAndCount) {
  rng::Generator g(5);
  MLP<float> net(MLPConfig{.in = 4, .out = 2, .width = 64, .depth = 2}, g);
  EXPECT_EQ(net.param_count(), 4 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2);
  EXPECT_EQ(net.params().size(), net.grads().size());
  net.weight(1)(3, 5) = 42.0f;
  EXPECT_EQ(net.params()[4 * 64 + 64 + 5 * 64 + 3], 42.0f);  // column-major after layer 0
}

TEST(MLP, SameSeedSameInitDifferentSeedDifferent) {
  const MLPConfig cfg{.in = 4, .out = 2, .width = 16, .depth = 2};
  rng::Generator a(7), b(7), c(8);
  MLP<float> na(cfg, a), nb(cfg, b), nc(cfg, c);
  EXPECT_TRUE(std::equal(na.params().begin(), na.params().end(), nb.params().begin()));
  EXPECT_FALSE(std::equal(na.params().begin(), na.params().end(), nc.params().begin()));
}

TEST(MLP, TargetCopyAndPolyak) {
  const MLPConfig cfg{.in = 4, .out = 2, .width = 8, .depth = 2};
  rng::Generator g(9);
  MLP<double> online(cfg, g), target(cfg, g);
  MLP<double> copy = online;  // a copy owns its buffers
  copy.params()[0] += 1.0;
  EXPECT_NE(copy.params()[0], online.params()[0]);

  std::vector<double> before(target.params().begin(), target.params().end());
  target.polyak_update(online, 0.25);
  for (std::size_t i = 0; i < before.size(); ++i)
    EXPECT_NEAR(target.params()[i], 0.75 * before[i] + 0.25 * online.params()[i], 1e-15);
  target.copy_params_from(online);
  EXPECT_TRUE(std::equal(target.params().begin(), target.params().end(), online.params().begin()));

  MLP<double> other(MLPConfig{.in = 4, .out = 3, .width = 8, .depth = 2}, g);
  EXPECT_THROW(target.copy_params_from(other), std::invalid_argument);
}

TEST(Init, OrthogonalRowsOrColumnsAreOrthonormal) {
  rng::Generator g(11);
  Matrix<double> tall(64, 4), wide(4, 64);
  orthogonal_init<double>(tall, 2.0, g);
  orthogonal_init<double>(wide, 1.0, g);
  EXPECT_TRUE((tall.transpose() * tall).isApprox(4.0 * Matrix<double>::Identity(4, 4), 1e-12));
  EXPECT_TRUE((wide * wide.transpose()).isApprox(Matrix<double>::Identity(4, 4), 1e-12));
}

TEST(Init, XavierUniformBounds) {
  rng::Generator g(12);
  Matrix<double> w(64, 32);
  xavier_uniform_init<double>(w, 1.0, g);
  const double a = std::sqrt(6.0 / 96.0);
  EXPECT_LE(w.cwiseAbs().maxCoeff(), a);
  EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.9 * a);
  EXPECT_NEAR(w.mean(), 0.0, 0.05);
}

}  // namespace
}  // namespace erts::nn
