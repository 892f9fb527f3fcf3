// One ppo training run: the loop's state (envs, rollout ring, unit sampler, generators,
// counters, the checkpoint state) and its steps, which PpoAgent::train calls in turn for each
// iteration: schedule, collect_rollout, compute_advantages, update, log_iteration, save_best.
#pragma once
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "components/agents/ppo.hpp"
#include "components/agents/ppo_actor_critic.hpp"
#include "components/agents/ppo_rollout.hpp"
#include "components/agents/ppo_sampler.hpp"
#include "components/nn/checkpoint_state.hpp"
#include "core/budget.hpp"
#include "envs/env.hpp"
#include "envs/rng/generator.hpp"

namespace erts::ppo {

using Impl = PpoAgent::Impl;

// An iteration's schedule: the progress through the budget and the learning rate.
struct Schedule {
  double progress = 0, lr = 0;
};

// What an iteration's advantages tell the log and the temperature (sums over the rollout's n
// samples, or means).
struct RolloutSignals {
  double abs_td = 0, abs_adv = 0, tau_sum = 0, tau_sq = 0, explained = 0, n = 0;
};

// An iteration's update: its loss statistics, the epochs it ran, its wall time.
struct UpdateStats {
  Impl::Stats st;
  int epochs_run = 0;
  double wall_s = 0;
};

struct PpoRun {
  // The parts, networks and env state of a new trial (the init stream draws the networks).
  PpoRun(Agent& agent, const PpoAgent::Config& config, Impl& m, TrialContext& ctx);
  PpoRun(const PpoRun&) = delete;  // the checkpoint state refers to the members
  PpoRun& operator=(const PpoRun&) = delete;

  // The trial's checkpoint, if there is one, read back; returns the iteration to start at.
  std::int64_t resume();
  // sps (env steps per second) counts from here.
  void start_clock();
  Schedule schedule(std::int64_t iter);
  // num_steps steps of num_envs envs into the ring's current rollout.
  void collect_rollout();
  // The rollout's advantages and returns, and the signals it gives.
  RolloutSignals compute_advantages(std::int64_t iter);
  // The epochs of minibatch updates over the ring's units.
  UpdateStats update(const Schedule& s);
  void log_iteration(std::int64_t iter, const Schedule& s, const RolloutSignals& sig,
                     const UpdateStats& up);
  // The best policy by rolling-50 training return, when it improves.
  void save_best();
  // The latest state, to resume at iteration `iter`.
  void save(std::int64_t iter);

  Agent& agent;
  const PpoAgent::Config& config;
  Impl& m;
  TrialContext& ctx;
  Budget budget;
  std::int64_t per_iter = 0, n_iter = 0;
  int N = 0, T = 0, H = 0, K = 1;
  double gamma = 0;
  std::vector<std::unique_ptr<envs::Env>> envs;

  rng::Generator env_rng, explore, replay_rng, mb_rng, model_rng;
  std::vector<float> abs_adv_buf;

  TrialLog& log;
  Series &s_ret, &s_true, &s_len, &s_ep;
  // Per episode (x = env steps at its end): how it ended. `finished`: terminated without the
  // -100 crash penalty of BipedalWalker and LunarLander (the walker reached the end of the
  // course); a terminated episode that is not finished fell (or crashed).
  Series &s_term, &s_trunc, &s_fin;

  // Rollout storage: K rollouts in a ring, and the units the update draws from it.
  RolloutRing ring;
  UnitSampler sampler;

  // Env state.
  Mat cur;  // normalised current observations
  std::vector<float> raw, tmp;
  RecurrentNet::State rstate;  // a recurrent network's states of the N envs (its parts, H x N)
  std::vector<std::uint8_t> next_start;
  std::vector<double> ep_ret, ep_true, ep_len;
  // For checkpoints: each env's generator at its episode's reset and the actions since, so
  // that a resumed trial rebuilds the env by replaying them (Box2D worlds cannot be saved).
  std::vector<rng::Generator> reset_gen;
  std::vector<std::vector<float>> ep_actions, last_raw;
  // Rollout scratch.
  Mat out, vals;
  Vec lp, act, lse;
  // A Box env's step of every env at once (envs::Env::step_all: the walkers' physics in
  // lockstep): each env's action and observation, and their views.
  std::vector<float> acts_all, raws_all;
  std::vector<envs::Env*> env_ptrs;
  std::vector<std::span<const float>> act_views;
  std::vector<std::span<float>> raw_views;
  std::vector<envs::StepResult> results;
  std::vector<float> last_v;

  std::int64_t env_steps = 0, episodes = 0;
  double best_r50 = 0;
  std::chrono::steady_clock::time_point t0;
  std::int64_t steps0 = 0;

  // Checkpoints (at iteration boundaries): the trial's whole state, described once.
  std::string ckpt;
  bool can_ckpt = false;
  std::int64_t next_iter = 0;  // the iteration a resumed trial starts at
  nn::CheckpointState net_state;  // the networks and the normaliser: also the best policy's
  nn::CheckpointState state;

 private:
  // Fills net_state and state (ppo_checkpoint.cpp).
  void describe_checkpoint();
  // The policy's outputs (out) and values (vals) for the N current observations; an lstm
  // first advances each env's state (reset where an episode starts).
  void policy_outputs();
  // Env e's step t of rollout ro with a Discrete action space: its action from the explore
  // stream, the env's step, the transition stored, the episode's end logged (and the env
  // reset). A Box action space steps every env at once (collect_rollout): the actions of all,
  // Env::step_all, the transitions of all, each in env order: the same bits as env by env
  // (nothing an env's transition changes is read by another env's action).
  void step_env(Rollout& ro, int t, int e);
  // step_env's parts: the state and tau recorded (returns tau), a Box action chosen into
  // `to`, and what follows the env's step (raw: the env's new observation).
  float record_state(Rollout& ro, int t, int e);
  void choose_box_action(Rollout& ro, int t, int e, float tau, std::span<float> to);
  void after_step(Rollout& ro, int t, int e, const envs::StepResult& r, std::span<float> raw);
  // Value of one normalised observation for env e from its current recurrent state (not
  // advanced): the truncation bootstrap and the rollout's last values.
  float value_of(std::span<const float> obs_n, int e);
};

}  // namespace erts::ppo
