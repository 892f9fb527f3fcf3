// What a recurrent torso builds for an agent (ppo's recurrent path, CleanRL's
// ppo_atari_lstm.py): a network whose features carry a state from step to step, with the heads
// the agent asks for on them (ppo: the policy's outputs and the value). The agent holds the
// states (of its envs as they act, of each rollout's start, of the evaluation episode) as
// opaque matrices the network names; it steps them while acting and recomputes whole rollouts
// from their start states in the update. How the state is made (lstm: h and c, and the
// critic's own h and c when it has its own LSTM) is the torso's, so a new recurrent torso runs
// under ppo without a change to ppo.
//
//   auto net = torso.recurrent({.obs_shape = {4}, .heads = {{2, 0.01}, {1, 1.0}}}, init);
//   RecurrentNet::State s = net->zero_state(N);   // N sequences
//   net->step(x, s, resets, outs);                // x: in x N, one step of each
//   net->forward(xs, N, s0, resets);              // xs: in x T*N, time-major (column t*N + j)
//   net->backward(d);                             // d: dL/d(each head's outputs)
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "components/nn/tensor.hpp"
#include "components/torso/feedforward_net.hpp"

namespace erts {

class RecurrentNet {
 public:
  using Mat = nn::Matrix<float>;
  using Vec = nn::Vector<float>;
  // A state of n sequences: one matrix per part (state_names()), each state_rows() x n.
  using State = std::vector<Mat>;
  virtual ~RecurrentNet() = default;

  virtual nn::Index in() const = 0;
  virtual int heads() const = 0;
  virtual std::vector<std::string> state_names() const = 0;  // the parts, for checkpoints
  virtual nn::Index state_rows() const = 0;
  State zero_state(nn::Index n) const { return State(state_names().size(), Mat::Zero(state_rows(), n)); }
  // Column e of every part of s zeroed (a sequence's episode starts).
  static void reset(State& s, nn::Index e) {
    for (Mat& part : s) part.col(e).setZero();
  }

  // Acting: one step of each of the n sequences of s (x: in() x n), s advanced in place, a
  // sequence whose reset flag is set starting from a zero state; head k's outputs into
  // outs[k] (its outputs x n; null: not wanted). No heap allocation once sized.
  virtual void step(const Mat& x, State& s, std::span<const std::uint8_t> reset,
                    std::span<float* const> outs) = 0;
  // Head k's outputs for observation x stepped from sequence e's state in s, which is left as
  // it is (ppo: the value of a truncated episode's last observation). Valid until the next call.
  virtual const Vec& peek(std::span<const float> x, const State& s, nn::Index e, int head) = 0;
  // One sequence (s of one column): advanced by x, head k's outputs (evaluation).
  virtual const Vec& step_single(std::span<const float> x, State& s, int head) = 0;

  // Training: the sequences' steps x (in() x T*E, time-major: column t*E + j is sequence j's
  // step t) from their start states s0 (E columns), a set reset flag of a column starting it
  // from a zero state; each head's outputs are out(k) until the next forward, which keeps
  // what backward needs.
  virtual void forward(const Mat& x, nn::Index sequences, const State& s0,
                       std::span<const std::uint8_t> resets) = 0;
  virtual const Mat& out(int head) const = 0;
  // Adds dL/dparams for dL/d(each head's outputs of the last forward) to the gradients,
  // through every step (truncated where the torso says so); a null entry is a head the loss
  // does not read.
  virtual void backward(std::span<const Mat* const> d) = 0;

  // As FeedForwardNet's: one group per head in head order, then the trunk's; and every
  // parameter in the order it was drawn from the init stream.
  virtual std::vector<std::span<float>> groups(bool grads) = 0;
  virtual std::vector<std::span<const float>> drawn() const = 0;
  virtual void zero_grad() = 0;
};

}  // namespace erts
