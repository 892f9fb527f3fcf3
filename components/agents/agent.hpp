// The agent slot. An agent owns its training loop (CleanRL-style, readable top to bottom) and
// reports to the runner through a TrialContext: it asks it for envs and random streams, logs
// curves, and calls on_env_steps() after each env step so the runner can evaluate on schedule,
// enforce the wall-time limit, and stop the trial at its budget.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "components/nn/checkpoint.hpp"
#include "components/registry.hpp"
#include "core/config.hpp"
#include "core/trial_log.hpp"
#include "envs/env.hpp"
#include "envs/rng/generator.hpp"

namespace erts {

// Random streams of a trial: child i of SeedSequence(trial seed) (docs/architecture.md, Determinism rules).
// env and init depend on the seed alone, so variants with the same seed are paired.
enum class Stream : std::uint32_t {
  env = 0,        // training env resets
  init = 1,       // initial network parameters
  explore = 2,    // action sampling during training
  replay = 3,     // replay sampling
  minibatch = 4,  // minibatch shuffles
  eval = 5,       // evaluation env resets and evaluation action sampling
  model = 6,      // a learning temperature's own networks (world model, uncertainty net)
};

class Agent;

// The step at which an agent that learns from whole episodes ends one: the env's time limit,
// or 100,000 steps for an env without one (grpo, reinforce).
inline int episode_cap(const envs::Env& env) {
  return env.max_episode_steps() > 0 ? env.max_episode_steps() : 100000;
}

class TrialContext {
 public:
  virtual ~TrialContext() = default;
  virtual const TrialConfig& config() const = 0;
  virtual const ComponentRegistry& registry() const = 0;
  // A fresh env built from the config's `env` role. The agent seeds its first reset from
  // its Stream::env generator and continues the env's own generator after (Gymnasium's way).
  virtual std::unique_ptr<envs::Env> make_env() const = 0;
  // A generator for a named stream (a new Generator from that stream's SeedSequence each call).
  virtual rng::Generator stream(Stream s) const = 0;
  virtual TrialLog& log() = 0;
  // Call after every env step with the total env steps so far. The runner evaluates the agent
  // at multiples of eval.every (through agent.act), checks the wall-time limit (throws
  // TrialFailure) and returns false once the env-step budget is spent.
  virtual bool on_env_steps(std::int64_t total_env_steps, Agent& agent) = 0;
  // For agents that count iterations (GRPO): call after each; returns false at the budget.
  virtual bool on_iteration(std::int64_t iteration, std::int64_t total_env_steps, Agent& agent) = 0;

  // Checkpoints of long trials. checkpoint_path(): the file of this trial's latest checkpoint
  // ("" when the runner keeps none); best_checkpoint_path(): the best policy so far.
  // checkpoint_due(): whether to write one now (a wall-clock interval: resuming is exact, so
  // when a checkpoint is taken cannot change results). write_checkpoint: adds the runner's own
  // part of the trial's state (the curves logged so far, the evaluation schedule, the
  // evaluation env's generator, whether a stop request asked for this checkpoint) to the
  // agent's entries and writes the file at checkpoint_path(), keeping the one before it;
  // restore_state reads the runner's part back.
  virtual std::string checkpoint_path() const { return ""; }
  virtual std::string best_checkpoint_path() const { return ""; }
  virtual bool checkpoint_due() { return false; }
  virtual void write_checkpoint(nn::CheckpointWriter& w) { w.write(checkpoint_path()); }
  virtual void restore_state(const nn::CheckpointReader& /*r*/) {}
};

class Agent {
 public:
  virtual ~Agent() = default;
  // Run the whole budget. Throws TrialFailure on NaN/Inf in loss, parameters or tau.
  virtual void train(TrialContext& ctx) = 0;
  // One action for evaluation: greedy (argmax) or the behaviour policy (e.g. softmax(Q/tau)
  // at the current tau), sampling from `g` (the eval stream).
  virtual int act(std::span<const float> obs, bool greedy, rng::Generator& g) = 0;
  // The same for a Box action space: writes the action the env receives (greedy: the policy's
  // mean; otherwise a sample of the behaviour policy, clipped to the bounds by the env).
  virtual void act_continuous(std::span<const float> /*obs*/, bool /*greedy*/,
                              rng::Generator& /*g*/, std::span<float> /*action*/) {
    throw std::logic_error("this agent has no continuous-action policy");
  }
  // Called before each evaluation episode (a recurrent policy resets its evaluation state).
  virtual void begin_episode() {}
  // Every trainable parameter, flattened in a fixed order (for the digest and verify).
  virtual std::vector<double> parameters() const = 0;
};

template <>
struct RoleOf<Agent> {
  static constexpr std::string_view name = "agent";
};

}  // namespace erts
