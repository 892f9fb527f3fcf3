// The torso role: the feature network between an observation and an agent's heads (mlp,
// lstm, conv). A torso is a description that builds the network the agent asks for, with the
// agent's heads on it, so no agent compares torso names or casts a torso:
//   - a feed-forward torso (mlp, conv; it provides kFeedForwardTorso) builds a FeedForwardNet
//     (components/torso/feedforward_net.hpp): dqn's Q-network, grpo's policy, ppo's
//     actor-critic;
//   - a recurrent torso (lstm; it provides kRecurrentTorso) builds a RecurrentNet
//     (components/torso/recurrent_net.hpp): ppo's recurrent actor-critic.
// A new torso is its files, one registration line (register_torsos.cpp) and its test; every
// agent that takes its kind runs it without a change. An agent refuses a torso of a kind it
// does not take before anything runs (ComponentInfo::role_needs); the default methods below
// are the guard behind that.
#pragma once
#include <memory>
#include <stdexcept>
#include <string>

#include "components/role_of.hpp"
#include "components/torso/feedforward_net.hpp"
#include "components/torso/recurrent_net.hpp"
#include "envs/rng/generator.hpp"

namespace erts {

class Torso {
 public:
  virtual ~Torso() = default;
  // The network for `request`, its parameters drawn from `init` in the torso's order; throws
  // BadInput when the observations do not fit the torso (naming request.where). A torso of
  // the other kind refuses (std::logic_error).
  virtual std::unique_ptr<FeedForwardNet> feedforward(const NetRequest& request,
                                                      rng::Generator& init) const;
  virtual std::unique_ptr<RecurrentNet> recurrent(const NetRequest& request,
                                                  rng::Generator& init) const;
};

// What a torso that builds a FeedForwardNet provides (ComponentInfo::provides): the agents that
// take only such a network (dqn, grpo) ask for it.
inline constexpr std::string_view kFeedForwardTorso = "feedforward";
// What a torso that scales its observations itself provides (conv: torso.scale, bytes to
// [0, 1]): an agent that would normalise them first (ppo's normalize.obs) refuses it.
inline constexpr std::string_view kScalesItsInput = "scales_input";

// What a torso whose features carry state from step to step provides (ComponentInfo::provides):
// it builds a RecurrentNet, and an agent's rules about whole sequences (ppo: a minibatch of
// whole env rollouts) ask for it.
inline constexpr std::string_view kRecurrentTorso = "recurrent";

template <>
struct RoleOf<Torso> {
  static constexpr std::string_view name = "torso";
};

}  // namespace erts
