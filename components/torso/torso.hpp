// The torso role: the feature network between an observation and an agent's heads (mlp,
// lstm, conv). A torso is a description that builds the agent's networks.
//
// A feed-forward torso (mlp, conv; it provides kFeedForwardTorso) builds, through
// feedforward(), a FeedForwardNet with the heads the agent asks for
// (components/torso/feedforward_net.hpp): dqn and grpo see only that interface, so a new
// feed-forward torso is its files, one registration line (register_torsos.cpp) and its test,
// and no agent changes. ppo still builds its actor-critic through its TorsoBuilder, whose
// method for the torso's kind builds it (its recurrent path, lstm, is not feed-forward): a new
// torso under ppo also needs its method here and in ppo_actor_critic.cpp.
#pragma once
#include <memory>
#include <stdexcept>
#include <string>

#include "components/role_of.hpp"
#include "components/torso/feedforward_net.hpp"
#include "envs/rng/generator.hpp"

namespace erts {

struct MlpTorso;
struct LstmTorso;
struct ConvTorso;

class TorsoBuilder {
 public:
  virtual ~TorsoBuilder() = default;
  virtual void build(const MlpTorso&) { refuse("mlp"); }
  virtual void build(const LstmTorso&) { refuse("lstm"); }
  virtual void build(const ConvTorso&) { refuse("conv"); }

 private:
  [[noreturn]] static void refuse(const char* kind) {
    throw std::logic_error(std::string("this agent builds no networks from torso ") + kind +
                           " (its role_types should have refused it)");
  }
};

class Torso {
 public:
  virtual ~Torso() = default;
  // Calls the builder's method for this torso's kind.
  virtual void build_with(TorsoBuilder& b) const = 0;
  // A feed-forward torso's network for `request`, its parameters drawn from `init`; throws
  // BadInput when the observations do not fit the torso (naming request.where). A torso that
  // is not feed-forward (it does not provide kFeedForwardTorso) refuses: the agents' role rules
  // have refused it before anything runs.
  virtual std::unique_ptr<FeedForwardNet> feedforward(const NetRequest& request,
                                                      rng::Generator& init) const;
};

// What a torso that builds a FeedForwardNet provides (ComponentInfo::provides): the agents that
// take only such a network (dqn, grpo) ask for it.
inline constexpr std::string_view kFeedForwardTorso = "feedforward";
// What a torso that scales its observations itself provides (conv: torso.scale, bytes to
// [0, 1]): an agent that would normalise them first (ppo's normalize.obs) refuses it.
inline constexpr std::string_view kScalesItsInput = "scales_input";

// What a torso whose features carry state from step to step provides (ComponentInfo::provides):
// an agent's rules about whole sequences (ppo: a minibatch of whole env rollouts) ask for it.
inline constexpr std::string_view kRecurrentTorso = "recurrent";

template <>
struct RoleOf<Torso> {
  static constexpr std::string_view name = "torso";
};

}  // namespace erts
