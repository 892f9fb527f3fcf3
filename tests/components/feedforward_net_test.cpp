// The feed-forward networks the torsos build (components/torso/feedforward_net.hpp): mlp's one
// MLP per head and conv's shared encoder with a linear layer per head. Their draws and
// parameter order, a head's gain, infer and single against forward, clones and target
// updates, and conv's backward (two heads' feature gradients summed into the encoder) against
// its parts. A torso that is not feed-forward refuses to build one.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tests/components/net_testkit.hpp"
#include "components/torso/conv_torso.hpp"
#include "components/torso/lstm_torso.hpp"
#include "components/torso/mlp_torso.hpp"

namespace {
using namespace erts;
using erts::testing::flat;
using erts::testing::random_inputs;
using Mat = FeedForwardNet::Mat;



TEST(MlpNet, EachHeadIsTheTorsosMlpDrawnInTurnWithItsGain) {
  MlpTorso torso;
  torso.config.width = 8;
  rng::Generator a(7), b(7);
  auto net = torso.feedforward({.obs_shape = {3}, .heads = {{.out = 2, .gain = 0.01}, {.out = 1, .gain = 1.0}},
                                .where = "torso"},
                               a);
  nn::MLPConfig c0 = torso.network(3, 2), c1 = torso.network(3, 1);
  c0.output_gain = 0.01;
  const nn::MLP<float> h0(c0, b), h1(c1, b);
  EXPECT_EQ(net->heads(), 2);
  EXPECT_EQ(net->outputs(0), 2);
  EXPECT_EQ(net->outputs(1), 1);
  std::vector<float> want(h0.params().begin(), h0.params().end());
  want.insert(want.end(), h1.params().begin(), h1.params().end());
  EXPECT_EQ(flat(net->drawn()), want);
  const auto groups = net->groups(false);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].size(), h0.params().size());

  const Mat x = random_inputs(3, 5, 1);
  net->forward(x);
  const Mat o0 = net->out(0), o1 = net->out(1);
  Mat i0(2, 5), i1(1, 5);
  float* const outs[] = {i0.data(), i1.data()};
  net->infer(x.data(), 5, outs);
  EXPECT_EQ(i0, o0);
  EXPECT_EQ(i1, o1);
  std::vector<float> col(x.col(3).data(), x.col(3).data() + 3);
  EXPECT_EQ(Mat(net->single(1, col)), Mat(o1.col(3)));
}

TEST(ConvNet, DrawsTheEncoderFirstAndListsTheHeadsFirstForTheOptimiser) {
  ConvTorso torso;
  torso.config.features = 8;
  rng::Generator a(3), b(3);
  auto net = torso.feedforward({.obs_shape = {36, 36, 1}, .heads = {{.out = 3, .gain = 0.01}, {.out = 1, .gain = 1.0}},
                                .where = "torso"},
                               a);
  const nn::ConvEncoder<float> enc(torso.network({36, 36, 1}, "torso"), b);
  const nn::MLP<float> h0(nn::MLPConfig{.in = 8, .out = 3, .width = 0, .depth = 0, .output_gain = 0.01}, b);
  const auto drawn = net->drawn();
  ASSERT_EQ(drawn.size(), 3u);
  EXPECT_TRUE(std::equal(drawn[0].begin(), drawn[0].end(), enc.params().begin(), enc.params().end()));
  EXPECT_TRUE(std::equal(drawn[1].begin(), drawn[1].end(), h0.params().begin(), h0.params().end()));
  const auto groups = net->groups(false);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0].size(), drawn[1].size());  // head 0, head 1, then the encoder
  EXPECT_EQ(groups[2].size(), drawn[0].size());
}

// L = sum(w0 .* head0) + sum(w1 .* head1): the encoder's backward pass gets the two heads'
// feature gradients summed, bit for bit what the parts compose to (each part's backward is
// checked against finite differences in tests/nn: conv_test, mlp_test).
TEST(ConvNet, BackwardOfTwoHeadsSumsTheirFeatureGradientsIntoTheEncoder) {
  ConvTorso torso;
  torso.config.features = 6;
  rng::Generator a(5), b(5);
  auto net = torso.feedforward({.obs_shape = {36, 36, 1}, .heads = {{.out = 2, .gain = 1.0}, {.out = 1, .gain = 1.0}},
                                .where = "torso"},
                               a);
  nn::ConvEncoder<float> enc(torso.network({36, 36, 1}, "torso"), b);
  nn::MLP<float> h0(nn::MLPConfig{.in = 6, .out = 2, .width = 0, .depth = 0}, b);
  nn::MLP<float> h1(nn::MLPConfig{.in = 6, .out = 1, .width = 0, .depth = 0}, b);
  const Mat x = random_inputs(36 * 36, 3, 2) * 255.0f;
  const Mat w0 = random_inputs(2, 3, 3), w1 = random_inputs(1, 3, 4);

  net->zero_grad();
  net->forward(x);
  const Mat* const d[] = {&w0, &w1};
  net->backward(d);

  enc.backward(erts::testing::summed_head_gradients(h0, h1, enc.forward(x), net->out(0), net->out(1), w0, w1));
  const auto g = net->groups(true);
  erts::testing::expect_groups(g, {h0.grads(), h1.grads(), std::span<const float>(enc.grads())});
  bool any = false;
  for (float v : g[2]) any = any || v != 0.0f;
  EXPECT_TRUE(any);

  // a head the loss does not read (a null entry) adds nothing
  auto one = net->clone();
  one->zero_grad();
  one->forward(x);
  const Mat* const d_first[] = {&w0, nullptr};
  one->backward(d_first);
  const auto g1 = one->groups(true);
  for (float v : g1[1]) EXPECT_EQ(v, 0.0f);
}

TEST(FeedForwardNet, CloneIsIndependentAndTargetUpdatesCopyOrAverage) {
  for (bool conv : {false, true}) {
    rng::Generator a(11), b(12);
    std::unique_ptr<FeedForwardNet> q, other;
    if (conv) {
      ConvTorso t;
      t.config.features = 4;
      const NetRequest r{.obs_shape = {36, 36, 1}, .heads = {{.out = 2, .gain = 1.0}}, .where = "torso"};
      q = t.feedforward(r, a);
      other = t.feedforward(r, b);
    } else {
      MlpTorso t;
      const NetRequest r{.obs_shape = {4}, .heads = {{.out = 2, .gain = 1.0}}, .where = "torso"};
      q = t.feedforward(r, a);
      other = t.feedforward(r, b);
    }
    auto target = q->clone();
    const std::vector<float> q0 = flat(q->drawn()), o0 = flat(other->drawn());
    EXPECT_EQ(flat(target->drawn()), q0);
    q->groups(false)[0][0] += 1.0f;  // the clone does not move with it
    EXPECT_EQ(flat(target->drawn()), q0);
    target->copy_from(*other);
    EXPECT_EQ(flat(target->drawn()), o0);
    target->polyak_from(*q, 0.25);
    const std::vector<float> q1 = flat(q->drawn()), t1 = flat(target->drawn());
    for (std::size_t i = 0; i < t1.size(); i += 37)
      EXPECT_NEAR(t1[i], 0.75 * o0[i] + 0.25 * q1[i], 1e-6) << (conv ? "conv " : "mlp ") << i;
  }
}

TEST(FeedForwardNet, ATorsoThatIsNotFeedForwardRefuses) {
  rng::Generator g(1);
  EXPECT_THROW(LstmTorso().feedforward({.obs_shape = {4}, .heads = {{.out = 2}}, .where = "torso"}, g),
               std::logic_error);
}

}  // namespace
