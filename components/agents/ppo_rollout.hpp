// ppo's rollout storage: one rollout of T steps x N envs (sample i = t * N + e), and the ring
// of the last K rollouts that the update draws its minibatch units from (K = 1 unless replay
// is prioritized).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "components/nn/tensor.hpp"

namespace erts::ppo {

using Mat = nn::Matrix<float>;
using Vec = nn::Vector<float>;

// One rollout of T steps x N envs; sample i = t * N + e.
struct Rollout {
  Mat obs;                  // obs_dim x T*N, normalised as the networks saw them
  Mat next_obs;             // obs_dim x T*N: s_{t+1} (the final observation at an episode end)
  Mat env_act;              // the action sent to the env (Box: clipped; Discrete: one-hot)
  std::vector<int> act_d;   // discrete actions
  Mat act_c;                // act_dim x T*N, the unclipped sampled actions
  std::vector<float> logp, value, reward, tau, adv, ret;
  std::vector<std::uint8_t> done, start;  // done: episode ended after step t; start: obs t begins one
  std::vector<Mat> s0;      // a recurrent network's states entering step 0 (its parts, H x N)
  bool filled = false;
};

// K rollouts; `slot` is the one the next rollout fills.
struct RolloutRing {
  std::vector<Rollout> rollouts;
  int slot = 0;

  RolloutRing() = default;
  // env_act_rows: the env action's rows (Discrete: the number of actions, one-hot).
  RolloutRing(int K, int T, int N, int obs_dim, int env_act_rows, int act_dim, bool discrete)
      : rollouts(static_cast<std::size_t>(K)) {
    for (auto& r : rollouts) {
      const auto n = static_cast<std::size_t>(T * N);
      r.obs.resize(obs_dim, T * N);
      r.next_obs.resize(obs_dim, T * N);
      r.env_act.setZero(env_act_rows, T * N);
      if (discrete) r.act_d.resize(n); else r.act_c.resize(act_dim, T * N);
      for (auto* v : {&r.logp, &r.value, &r.reward, &r.tau, &r.adv, &r.ret}) v->resize(n);
      r.done.resize(n);
      r.start.resize(n);
    }
  }

  int size() const { return static_cast<int>(rollouts.size()); }
  Rollout& current() { return rollouts[static_cast<std::size_t>(slot)]; }
  const Rollout& operator[](int k) const { return rollouts[static_cast<std::size_t>(k)]; }
  Rollout& operator[](int k) { return rollouts[static_cast<std::size_t>(k)]; }
  // How many rollouts hold data.
  int filled() const {
    int f = 0;
    for (const auto& r : rollouts) f += r.filled ? 1 : 0;
    return f;
  }
  void advance() { slot = (slot + 1) % size(); }
};

}  // namespace erts::ppo
