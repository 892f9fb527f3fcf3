// TrainedMLP: its two minibatch schedules against the plain loop over MLP and Adam they stand
// for (bit-exact), the number of Adam steps and columns each draws, a small regression it
// fits, and its checkpoint state (resuming is bit-exact). It adds no backward code of its own
// (the MLP's and the caller's loss gradients are checked in mlp_test and erts_per_state_test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "components/nn/trained_mlp.hpp"

namespace erts::nn {
namespace {

const MLPConfig kNet{.in = 3, .out = 2, .width = 16, .depth = 2, .activation = Activation::tanh};

// y = A x + 0.1 sin(x_0): a regression a small MLP fits.
struct Data {
  Matrix<float> x, y;
};
Data regression(Index n, rng::Generator& g) {
  Data d{Matrix<float>(3, n), Matrix<float>(2, n)};
  for (Index j = 0; j < n; ++j) {
    for (Index i = 0; i < 3; ++i) d.x(i, j) = static_cast<float>(g.uniform(-1, 1));
    d.y(0, j) = 0.5f * d.x(0, j) - 0.3f * d.x(1, j) + 0.1f * std::sin(d.x(0, j));
    d.y(1, j) = 0.2f * d.x(2, j) + 0.4f * d.x(1, j);
  }
  return d;
}

// Mean squared error of pred (out x B) against the targets' columns cols; dL/dpred into grad.
double mse(const Matrix<float>& pred, const Matrix<float>& y, std::span<const std::int64_t> cols,
           Matrix<float>& grad) {
  grad.resize(pred.rows(), pred.cols());
  const double scale = 1.0 / static_cast<double>(pred.size());
  double l = 0;
  for (Index j = 0; j < pred.cols(); ++j)
    for (Index i = 0; i < pred.rows(); ++i) {
      const double e = static_cast<double>(pred(i, j)) -
                       static_cast<double>(y(i, static_cast<Index>(cols[static_cast<std::size_t>(j)])));
      l += e * e;
      grad(i, j) = static_cast<float>(2.0 * e * scale);
    }
  return l * scale;
}

// One Adam step of a plain MLP on the columns cols, as the components wrote it out.
double plain_step(MLP<float>& net, Adam<float>& adam, const Data& d,
                  const std::vector<std::int64_t>& cols) {
  Matrix<float> bx(3, static_cast<Index>(cols.size())), grad;
  for (std::size_t j = 0; j < cols.size(); ++j)
    bx.col(static_cast<Index>(j)) = d.x.col(static_cast<Index>(cols[j]));
  const double l = mse(net.forward(bx), d.y, cols, grad);
  net.zero_grad();
  net.backward(grad);
  adam.step(net.params(), net.grads());
  return l;
}

TEST(TrainedMLP, FitPassesIsThePlainLoopOverShuffledEpochs) {
  rng::Generator gd(1);
  const Data d = regression(37, gd);  // 37 = 3 x 10 + 7: each pass ends on a shorter minibatch
  rng::Generator ga(2), gb(2);
  TrainedMLP m(kNet, {.lr = 1e-2});
  m.init(ga);
  MLP<float> net(kNet);
  net.init(gb);
  Adam<float> adam(net.param_count(), {.lr = 1e-2});
  auto loss = [&](const Matrix<float>& pred, std::span<const std::int64_t> cols, Matrix<float>& grad) {
    return mse(pred, d.y, cols, grad);
  };
  for (int call = 0; call < 2; ++call) {
    const double got = m.fit_passes(d.x, 3, 10, ga, loss);
    std::vector<std::int64_t> order(37);
    double sum = 0;
    int batches = 0;
    for (int epoch = 0; epoch < 3; ++epoch) {
      std::iota(order.begin(), order.end(), std::int64_t{0});
      for (std::size_t i = order.size(); i > 1; --i)
        std::swap(order[i - 1], order[static_cast<std::size_t>(gb.integers(0, static_cast<std::int64_t>(i)))]);
      for (std::size_t start = 0; start < order.size(); start += 10) {
        const std::size_t len = std::min<std::size_t>(10, order.size() - start);
        sum += plain_step(net, adam, d, std::vector<std::int64_t>(order.begin() + static_cast<std::ptrdiff_t>(start),
                                                                  order.begin() + static_cast<std::ptrdiff_t>(start + len)));
        ++batches;
      }
    }
    EXPECT_EQ(got, sum / batches);
    EXPECT_EQ(m.adam().step_count(), adam.step_count());
    EXPECT_TRUE(std::equal(m.net().params().begin(), m.net().params().end(), net.params().begin()));
    EXPECT_EQ(ga.save(), gb.save());
  }
  EXPECT_EQ(m.adam().step_count(), 2 * 3 * 4);
}

TEST(TrainedMLP, FitDrawnTakesFullMinibatchesFromTheDraws) {
  rng::Generator gd(3);
  const Data d = regression(20, gd);
  rng::Generator g(4);
  TrainedMLP m(kNet, {});
  m.init(g);
  std::int64_t draws = 0;
  std::vector<Index> sizes;
  auto next = [&] { return draws++ % 20; };
  auto loss = [&](const Matrix<float>& pred, std::span<const std::int64_t> cols, Matrix<float>& grad) {
    sizes.push_back(pred.cols());
    for (std::size_t j = 0; j < cols.size(); ++j) EXPECT_EQ(cols[j], (draws - static_cast<std::int64_t>(cols.size()) + static_cast<std::int64_t>(j)) % 20);
    return mse(pred, d.y, cols, grad);
  };
  m.fit_drawn(d.x, 25, 8, next, loss);  // ceil(25 / 8) = 4 minibatches of 8
  EXPECT_EQ(draws, 32);
  EXPECT_EQ(sizes, (std::vector<Index>{8, 8, 8, 8}));
  m.fit_drawn(d.x, 5, 8, next, loss);  // B = min(8, 5): one minibatch of 5
  EXPECT_EQ(sizes.back(), 5);
  EXPECT_EQ(m.adam().step_count(), 5);
  EXPECT_EQ(m.fit_drawn(d.x, 0, 8, next, loss), 0.0);
  EXPECT_EQ(m.adam().step_count(), 5);
}

TEST(TrainedMLP, ReducesTheLossOfASmallRegression) {
  rng::Generator g(5);
  const Data d = regression(256, g);
  TrainedMLP m(kNet, {.lr = 3e-3});
  m.init(g);
  auto loss = [&](const Matrix<float>& pred, std::span<const std::int64_t> cols, Matrix<float>& grad) {
    return mse(pred, d.y, cols, grad);
  };
  const double first = m.fit_passes(d.x, 1, 32, g, loss);
  double last = first;
  for (int k = 0; k < 30; ++k) last = m.fit_passes(d.x, 1, 32, g, loss);
  EXPECT_LT(last, 0.1 * first);
}

TEST(TrainedMLP, ResumesBitExactFromItsCheckpointState) {
  rng::Generator gd(6);
  const Data d = regression(40, gd);
  auto loss = [&](const Matrix<float>& pred, std::span<const std::int64_t> cols, Matrix<float>& grad) {
    return mse(pred, d.y, cols, grad);
  };
  rng::Generator g(7);
  TrainedMLP a(kNet, {.lr = 1e-2});
  a.init(g);
  a.fit_passes(d.x, 2, 16, g, loss);
  FlatWriter w;
  a.save(w);
  const std::vector<double> state = w.take();
  const std::vector<std::int64_t> rng_state = g.save();
  a.fit_passes(d.x, 2, 16, g, loss);

  TrainedMLP b(kNet, {.lr = 1e-2});  // parameters zero until loaded
  FlatReader r(state);
  b.load(r);
  r.done();
  EXPECT_EQ(b.adam().step_count(), 2 * 3);
  rng::Generator h(0);
  h.load(rng_state);
  b.fit_passes(d.x, 2, 16, h, loss);
  EXPECT_TRUE(std::equal(a.net().params().begin(), a.net().params().end(), b.net().params().begin()));
  EXPECT_EQ(a.adam().step_count(), b.adam().step_count());
}

}  // namespace
}  // namespace erts::nn
