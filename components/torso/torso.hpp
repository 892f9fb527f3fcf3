// The torso role: the feature network between an observation and an agent's heads (mlp,
// lstm, conv). A torso is a description; which networks an agent builds from it is the
// agent's (ppo: an actor and a critic on it; dqn: the Q-network and its target; grpo: the
// policy), so a torso hands itself to the agent's TorsoBuilder, whose method for that kind of
// torso builds them: no agent compares torso names or casts a torso.
//
// A new torso kind: its description (a class deriving from Torso, in components/torso/), one
// method here, its registration (register_torsos), and the method in each agent that takes it.
// An agent's role_types refuses a torso it takes no method for before anything runs; the
// default methods below are the guard behind that.
#pragma once
#include <stdexcept>
#include <string>

#include "components/role_of.hpp"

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
};

// What a torso whose features carry state from step to step provides (ComponentInfo::provides):
// an agent's rules about whole sequences (ppo: a minibatch of whole env rollouts) ask for it.
inline constexpr std::string_view kRecurrentTorso = "recurrent";

template <>
struct RoleOf<Torso> {
  static constexpr std::string_view name = "torso";
};

}  // namespace erts
