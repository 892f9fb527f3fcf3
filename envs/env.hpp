// The Env interface every environment implements: Gymnasium's reset/step with its TimeLimit
// wrapper folded in. Physics lives in the concrete class (do_reset / do_step_*); this base
// owns what every Gymnasium env shares: np_random seeding, the elapsed-step count and
// max_episode_steps truncation, Box action clipping and float32 rounding.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "envs/rng/generator.hpp"

namespace erts::envs {

// Gymnasium's Box (bounds as the float32 values they are, held in double; +-inf allowed) or
// Discrete(n).
struct Space {
  bool discrete = false;
  int n = 0;                    // Discrete(n)
  std::vector<int> shape;       // Box
  std::vector<double> low, high;
  int flat_size() const {
    if (discrete) return 1;
    int s = 1;
    for (int d : shape) s *= d;
    return s;
  }
};

// What an env's action space offers an agent, as the capability an agent asks for
// (ComponentInfo::role_needs["env"]) and an env's registration declares (EnvInfo::provides).
inline constexpr std::string_view kDiscreteActions = "discrete_actions";      // Discrete(n)
inline constexpr std::string_view kContinuousActions = "continuous_actions";  // a Box

struct StepResult {
  double reward = 0.0;       // what the agent is trained on (shaped, where shaping is on)
  bool terminated = false;
  bool truncated = false;
  double true_reward = 0.0;  // the env's own (unshaped) reward; == reward without shaping
};

class Env {
 public:
  virtual ~Env() = default;

  const std::string& id() const { return id_; }
  const Space& observation_space() const { return obs_space_; }
  const Space& action_space() const { return act_space_; }
  int max_episode_steps() const { return max_episode_steps_; }
  int elapsed_steps() const { return elapsed_; }
  // True before the first reset and after terminated or truncated until the next reset.
  bool needs_reset() const { return needs_reset_; }

  // Gymnasium's reset(seed=...): a seed re-seeds np_random = default_rng(seed); no seed
  // continues np_random (the very first unseeded reset seeds from OS entropy, as Gymnasium).
  void reset(std::optional<std::uint64_t> seed, std::span<float> obs) {
    if (seed) {
      np_random_ = rng::Generator(*seed);
      seeded_ = true;
    } else if (!seeded_) {
      np_random_ = rng::Generator::from_entropy();
      seeded_ = true;
    }
    elapsed_ = 0;
    needs_reset_ = false;
    do_reset(np_random_, obs);
  }

  // Discrete(n) step; the caller guarantees 0 <= a < n (the protocol validates).
  StepResult step(int a, std::span<float> obs) {
    StepResult r = do_step_discrete(a, obs);
    return finish(r);
  }
  // Box step: the action is rounded to float32 (Gymnasium's Box dtype) and clipped to the
  // bounds the way the Gymnasium env itself clips (do_step_continuous receives it as given,
  // and clips as the ported source does).
  StepResult step(std::span<const float> a, std::span<float> obs) {
    StepResult r = do_step_continuous(a, obs);
    return finish(r);
  }

  // Box steps of several envs at once, as a vector env steps: results[k] = envs[k]->step(
  // actions[k], obs[k]) for every k, the same bits as those calls one after another. Envs of a
  // class that steps several of its envs together (BipedalWalker: their physics in lockstep,
  // envs/box2d/box2d23_lockstep.hpp) do so; any other envs step one by one.
  static void step_all(std::span<Env* const> envs, std::span<const std::span<const float>> actions,
                       std::span<const std::span<float>> obs, std::span<StepResult> results);

  void set_max_episode_steps(int n) { max_episode_steps_ = n; }

  // Checkpoint support (an env's physics cannot be serialised; an agent restores an episode by
  // replaying its actions from its reset): the generator as it is now, which the next unseeded
  // reset() consumes, and a reset that starts from such a saved generator. reset(seed) equals
  // reset_from(rng::Generator(seed)).
  const rng::Generator& generator() const { return np_random_; }
  void reset_from(const rng::Generator& g, std::span<float> obs) {
    np_random_ = g;
    seeded_ = true;
    elapsed_ = 0;
    needs_reset_ = false;
    do_reset(np_random_, obs);
  }

 protected:
  virtual void do_reset(rng::Generator& np_random, std::span<float> obs) = 0;
  virtual StepResult do_step_discrete(int, std::span<float>) {
    throw std::logic_error(id_ + " has a continuous action space");
  }
  virtual StepResult do_step_continuous(std::span<const float>, std::span<float>) {
    throw std::logic_error(id_ + " has a discrete action space");
  }
  // do_step_continuous of every env in `envs` (this one among them), out[k] for envs[k], the
  // same as calling it for k = 0, 1, ... in turn; false (doing nothing) if this class does not
  // step envs together or `envs` are not all of its class.
  virtual bool do_step_continuous_together(std::span<Env* const> /*envs*/,
                                           std::span<const std::span<const float>> /*actions*/,
                                           std::span<const std::span<float>> /*obs*/,
                                           std::span<StepResult> /*out*/) {
    return false;
  }

  std::string id_;
  Space obs_space_, act_space_;
  int max_episode_steps_ = 0;  // 0: no limit
  rng::Generator np_random_{0};

 private:
  StepResult finish(StepResult r) {
    ++elapsed_;
    // TimeLimit: truncated when the elapsed count reaches max_episode_steps.
    if (max_episode_steps_ > 0 && elapsed_ >= max_episode_steps_) r.truncated = true;
    if (r.terminated || r.truncated) needs_reset_ = true;
    return r;
  }
  int elapsed_ = 0;
  bool seeded_ = false;
  bool needs_reset_ = true;
};

inline void Env::step_all(std::span<Env* const> envs, std::span<const std::span<const float>> actions,
                          std::span<const std::span<float>> obs, std::span<StepResult> results) {
  if (envs.size() > 1 && envs[0]->do_step_continuous_together(envs, actions, obs, results)) {
    for (std::size_t k = 0; k < envs.size(); ++k) results[k] = envs[k]->finish(results[k]);
    return;
  }
  for (std::size_t k = 0; k < envs.size(); ++k) results[k] = envs[k]->step(actions[k], obs[k]);
}

}  // namespace erts::envs
