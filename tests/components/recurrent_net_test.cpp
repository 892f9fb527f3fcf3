// Torso lstm's recurrent network (components/torso/recurrent_net.hpp): its draws, its state
// parts, acting against training (a rollout stepped one step at a time gives the outputs the
// update's forward pass recomputes from its start state), peek leaving the state alone, and
// the backward pass of two heads on the shared LSTM against its parts.
#include <gtest/gtest.h>

#include <vector>

#include "tests/components/net_testkit.hpp"
#include "components/torso/lstm_torso.hpp"

namespace {
using namespace erts;
using erts::testing::random_inputs;
using Mat = RecurrentNet::Mat;


const NetRequest kRequest{.obs_shape = {3}, .heads = {{.out = 2, .gain = 0.01}, {.out = 1, .gain = 1.0}},
                          .where = "torso"};

TEST(LstmNet, StepsAsActingGiveTheOutputsTheUpdateRecomputes) {
  for (bool shared : {true, false}) {
    LstmTorso torso;
    torso.config.hidden = 5;
    torso.config.shared_critic = shared;
    rng::Generator g(3);
    auto net = torso.recurrent(kRequest, g);
    EXPECT_EQ(net->state_names(), shared ? (std::vector<std::string>{"h", "c"})
                                         : (std::vector<std::string>{"h", "c", "hc", "cc"}));
    EXPECT_EQ(net->drawn().size(), shared ? 3u : 4u);  // the LSTM(s), then the two heads

    const int T = 4, N = 2;
    const Mat xs = random_inputs(3, T * N, 1);
    RecurrentNet::State s = net->zero_state(N);
    for (Mat& part : s) part.setConstant(0.1f);  // a rollout that starts mid-episode
    const RecurrentNet::State s0 = s;
    std::vector<std::uint8_t> resets(T * N, 0);
    resets[2 * N + 1] = 1;  // env 1 starts an episode at step 2
    Mat acted0(2, T * N), acted1(1, T * N);
    for (int t = 0; t < T; ++t) {
      const Mat x = xs.middleCols(t * N, N);
      const std::vector<std::uint8_t> r(resets.begin() + t * N, resets.begin() + (t + 1) * N);
      Mat o0(2, N), o1(1, N);
      float* const outs[] = {o0.data(), o1.data()};
      if (t == T - 1) {  // peek at env 0's value from the state before the last step
        const RecurrentNet::State before = s;
        const float v = net->peek(std::span<const float>(x.col(0).data(), 3), s, 0, 1)[0];
        for (std::size_t p = 0; p < s.size(); ++p) EXPECT_EQ(s[p], before[p]);
        net->step(x, s, r, outs);
        EXPECT_EQ(v, o1(0, 0));
      } else {
        net->step(x, s, r, outs);
      }
      acted0.middleCols(t * N, N) = o0;
      acted1.middleCols(t * N, N) = o1;
    }
    net->forward(xs, N, s0, resets);
    EXPECT_EQ(net->out(0), acted0) << (shared ? "shared" : "split");
    EXPECT_EQ(net->out(1), acted1) << (shared ? "shared" : "split");
  }
}

// Both heads on the shared LSTM: their dL/dh summed into its backward pass, bit for bit what
// the parts compose to (each part's backward is checked against finite differences in
// tests/nn: lstm_test, mlp_test).
TEST(LstmNet, BackwardOfTwoHeadsSumsTheirGradientsIntoTheLstm) {
  LstmTorso torso;
  torso.config.hidden = 4;
  rng::Generator a(9), b(9);
  auto net = torso.recurrent(kRequest, a);
  nn::LSTM<float> lstm(torso.network(3), b);
  nn::MLP<float> h0(nn::MLPConfig{.in = 4, .out = 2, .width = 0, .depth = 0, .output_gain = 0.01}, b);
  nn::MLP<float> h1(nn::MLPConfig{.in = 4, .out = 1, .width = 0, .depth = 0}, b);
  const int T = 3, N = 2;
  const Mat xs = random_inputs(3, T * N, 2), w0 = random_inputs(2, T * N, 3), w1 = random_inputs(1, T * N, 4);
  const std::vector<std::uint8_t> resets(T * N, 0);
  const RecurrentNet::State s0 = net->zero_state(N);
  net->zero_grad();
  net->forward(xs, N, s0, resets);
  const Mat* const d[] = {&w0, &w1};
  net->backward(d);

  lstm.backward(erts::testing::summed_head_gradients(h0, h1, lstm.forward(xs, N, s0[0], s0[1], resets),
                                                    net->out(0), net->out(1), w0, w1));
  // head 0, head 1, then the LSTM
  erts::testing::expect_groups(net->groups(true), {h0.grads(), h1.grads(), std::span<const float>(lstm.grads())});
}

}  // namespace
