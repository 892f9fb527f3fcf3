// What a feed-forward torso builds for an agent: a network from observations to the heads the
// agent asks for (dqn: the Q-values; grpo: the policy's logits), each head a block of outputs
// with the orthogonal gain of its last layer (CleanRL's layer_init std). How the heads sit on
// the torso is the torso's: mlp gives each head a network of its own (CleanRL's separate
// actor and critic), conv one shared encoder with a linear layer per head (Nature DQN,
// CleanRL's ppo_atari.py). An agent sees only this interface, so a new feed-forward torso
// runs under every agent that takes one without a change to the agent.
//
//   auto q = torso.feedforward({.obs_shape = {4}, .heads = {{.out = 2, .gain = 1.0}}}, init);
//   q->forward(x);                           // x: in() x B, one column per observation
//   const auto& values = q->out(0);          // head 0: 2 x B
//   const FeedForwardNet::Mat* d[] = {&dvalues};
//   q->zero_grad(); q->backward(d);          // dL/d(head outputs); gradients accumulate
//   auto target = q->clone();                // an independent copy (target networks)
#pragma once
#include <cmath>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "components/nn/tensor.hpp"

namespace erts {

struct NetRequest {
  struct Head {
    int out = 0;        // outputs of the head
    double gain = 1.0;  // orthogonal init gain of its last layer
  };
  std::vector<int> obs_shape;  // the observation space's shape (conv reads H x W x C)
  std::vector<Head> heads;
  std::string where;  // the torso's place in the manifest, for errors about the shape
  // Floats of one observation (the shape's product; 1 for an empty shape, a Discrete one).
  int obs_size() const {
    int n = 1;
    for (int d : obs_shape) n *= d;
    return n;
  }
};

class FeedForwardNet {
 public:
  using Mat = nn::Matrix<float>;
  using Vec = nn::Vector<float>;
  virtual ~FeedForwardNet() = default;

  // An independent copy, its own buffers (a target network, a frozen reference policy).
  virtual std::unique_ptr<FeedForwardNet> clone() const = 0;
  virtual nn::Index in() const = 0;  // floats of one observation
  virtual int heads() const = 0;
  virtual int outputs(int head) const = 0;

  // The batch x (in() x B) through the network; each head's outputs are out(k) (out x B) until
  // the next forward, which keeps what backward needs.
  virtual void forward(const nn::MatIn<float>& x) = 0;
  virtual const Mat& out(int head) const = 0;
  // Adds dL/dparams for dL/d(each head's outputs of the last forward) to the gradients; a
  // null entry is a head the loss does not read.
  virtual void backward(std::span<const Mat* const> d) = 0;

  // The heads' outputs for n observations (x: in() x n, column-major), head k's into outs[k]
  // (its outputs x n; a null entry is a head not wanted), without keeping activations: the
  // same bits as forward()'s columns.
  virtual void infer(const float* x, nn::Index n, std::span<float* const> outs) = 0;
  // Head k's outputs for one observation, valid until the next call; no heap allocation.
  virtual const Vec& single(int head, std::span<const float> x) = 0;

  // The features the heads share (conv: the encoder's outputs), which a per-state temperature
  // reads in place of the observation: their size (0: the heads share none, as mlp's), those
  // of the last forward, infer or single (features() x n), and those of x's columns (the same
  // bits as forward's, computed a few columns at a time).
  virtual nn::Index features() const { return 0; }
  virtual const Mat& last_features() const;
  virtual void features_of(const Mat& x, Mat& out);

  // Parameter groups and their gradients in one fixed order, one group per head in head order,
  // then the shared trunk's (what the gradient norm sums and what each Adam steps), and every
  // parameter in the order it was drawn from the init stream (what a trial's digest lists).
  virtual std::vector<std::span<float>> groups(bool grads) = 0;
  virtual std::vector<std::span<const float>> drawn() const = 0;
  virtual void zero_grad() = 0;

  // Target-network updates from a network of the same torso and shape: its parameters, or
  // (1 - rho) * these + rho * its.
  virtual void copy_from(const FeedForwardNet& src) = 0;
  virtual void polyak_from(const FeedForwardNet& src, double rho) = 0;
};

// Every parameter of net in the order it was drawn, widened to double (what an agent's
// parameters() returns for the trial's digest), and whether every one is finite.
inline std::vector<double> drawn_values(const FeedForwardNet& net) {
  std::vector<double> out;
  for (const auto& block : net.drawn()) out.insert(out.end(), block.begin(), block.end());
  return out;
}
inline bool all_finite(const FeedForwardNet& net) {
  for (const auto& block : net.drawn())
    for (float v : block)
      if (!std::isfinite(v)) return false;
  return true;
}

inline const FeedForwardNet::Mat& FeedForwardNet::last_features() const {
  throw std::logic_error("this network's heads share no features");
}
inline void FeedForwardNet::features_of(const Mat&, Mat&) {
  throw std::logic_error("this network's heads share no features");
}

// src as the network type Net of the torso that updates from it (a target update between
// networks of two torsos is a programming error).
template <class Net>
const Net& same_torso(const FeedForwardNet& src) {
  const auto* s = dynamic_cast<const Net*>(&src);
  if (!s) throw std::logic_error("a target update from a network of another torso");
  return *s;
}

}  // namespace erts
