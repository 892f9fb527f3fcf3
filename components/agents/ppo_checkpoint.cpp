// ppo's checkpoints (at iteration boundaries): the trial's whole state described once (an
// nn::CheckpointState over the run's members), the resume from it, the periodic save, and the
// best policy's save.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "components/agents/ppo_run.hpp"
#include "core/error.hpp"

namespace erts::ppo {

void PpoRun::describe_checkpoint() {
  // The networks and the normaliser: also the best policy's checkpoint.
  {
    auto p = m.param_groups();
    for (std::size_t g = 0; g < p.size(); ++g) net_state.add("net/" + std::to_string(g), p[g]);
    net_state.add([&](nn::CheckpointWriter& w) { w.add("norm", std::span<const double>(m.norm.state())); },
                 [&](const nn::CheckpointReader& r) {
                   std::vector<double> ns(r.size("norm"));
                   r.read("norm", std::span<double>(ns));
                   if (!ns.empty()) m.norm.set_state(ns);
                 });
  }
  state.add("ppo/iter", next_iter);
  state.add("ppo/env_steps", env_steps);
  state.add("ppo/episodes", episodes);
  state.add("ppo/slot", ring.slot);
  state.add("ppo/best_r50", best_r50);
  state.add([&](nn::CheckpointWriter& w) { net_state.save(w); },
            [&](const nn::CheckpointReader& r) { net_state.load(r); });
  for (std::size_t g = 0; g < m.adams.size(); ++g) {
    nn::Adam<float>& adam = *m.adams[g];
    const std::string k = "adam/" + std::to_string(g) + "/";
    state.add(k + "m", adam.m());
    state.add(k + "v", adam.v());
    state.add([&adam, k](nn::CheckpointWriter& w) { w.add_int(k + "t", adam.step_count()); },
              [&adam, k](const nn::CheckpointReader& r) { adam.set_step_count(r.read_int(k + "t")); });
  }
  state.add("rng/env", env_rng);
  state.add("rng/explore", explore);
  state.add("rng/replay", replay_rng);
  state.add("rng/minibatch", mb_rng);
  state.add("rng/model", model_rng);
  state.add("cur", cur);
  // A recurrent network's states, each part by its name (lstm: h, c, and hc, cc of the
  // value's own LSTM).
  const std::vector<std::string> parts = m.recurrent ? m.rnet->state_names() : std::vector<std::string>{};
  for (std::size_t q = 0; q < parts.size(); ++q) state.add(parts[q], rstate[q]);
  state.add("next_start", next_start);
  state.add("ep_ret", ep_ret);
  state.add("ep_true", ep_true);
  state.add("ep_len", ep_len);
  for (int e = 0; e < N; ++e) {
    const std::string k = "env/" + std::to_string(e) + "/";
    const auto ue = static_cast<std::size_t>(e);
    state.add(k + "reset_gen", reset_gen[ue]);
    state.add(k + "actions", ep_actions[ue]);
    // An env is rebuilt, not loaded (Box2D worlds cannot be saved): its episode's reset, then
    // every action since, which must reach the saved observation.
    state.add([&, k, ue](nn::CheckpointWriter& w) { w.add(k + "last_raw", std::span<const float>(last_raw[ue])); },
              [&, k, e, ue](const nn::CheckpointReader& r) {
                std::vector<float> want(raw.size());
                r.read(k + "last_raw", std::span<float>(want));
                envs::Env& env = *envs[ue];
                env.reset_from(reset_gen[ue], raw);
                const std::size_t step = m.discrete ? 1 : static_cast<std::size_t>(m.act_dim);
                for (std::size_t a = 0; a < ep_actions[ue].size(); a += step) {
                  const envs::StepResult sr =
                      m.discrete ? env.step(static_cast<int>(ep_actions[ue][a]), raw)
                                 : env.step(std::span<const float>(ep_actions[ue].data() + a, step), raw);
                  if (sr.terminated || sr.truncated)
                    throw TrialFailure("ppo: checkpoint replay ended an episode early (env " + std::to_string(e) + ")");
                }
                if (want != raw)
                  throw TrialFailure("ppo: checkpoint replay of env " + std::to_string(e) +
                                     " does not reach the saved observation");
                last_raw[ue] = raw;
              });
  }
  for (int k = 0; k < K; ++k) {
    Rollout& ro = ring[k];
    const std::string p = "ring/" + std::to_string(k) + "/";
    state.add([&ro, p](nn::CheckpointWriter& w) { w.add_int(p + "filled", ro.filled ? 1 : 0); },
              [&ro, p](const nn::CheckpointReader& r) { ro.filled = r.read_int(p + "filled") != 0; });
    // K = 1: the next rollout overwrites it before use.
    nn::CheckpointState& kept = state.when([this, &ro] { return ro.filled && K > 1; });
    kept.add(p + "obs", ro.obs);
    kept.add(p + "next_obs", ro.next_obs);
    kept.add(p + "env_act", ro.env_act);
    kept.add(p + "act_c", ro.act_c);
    kept.add(p + "act_d", ro.act_d);
    for (const auto& [n, v] : {std::pair{"logp", &ro.logp}, {"value", &ro.value}, {"reward", &ro.reward},
                               {"tau", &ro.tau}, {"adv", &ro.adv}, {"ret", &ro.ret}})
      kept.add(p + n, *v);
    kept.add(p + "done", ro.done);
    kept.add(p + "start", ro.start);
    // A part's start state under its name with 0 after the first letter (lstm: h0, c0, h0c,
    // c0c, the keys earlier builds wrote, so their checkpoints resume).
    for (std::size_t q = 0; q < parts.size(); ++q)
      kept.add(p + parts[q].substr(0, 1) + "0" + parts[q].substr(1), ro.s0[q], H);
  }
  if (sampler.prioritized())
    state.add(
        [&](nn::CheckpointWriter& w) {
          std::vector<double> leaves(static_cast<std::size_t>(sampler.tree().size()));
          for (std::int64_t l = 0; l < sampler.tree().size(); ++l) leaves[static_cast<std::size_t>(l)] = sampler.tree().get(l);
          w.add("tree", std::span<const double>(leaves));
        },
        [&](const nn::CheckpointReader& r) {
          std::vector<double> leaves(static_cast<std::size_t>(sampler.tree().size()));
          r.read("tree", std::span<double>(leaves));
          for (std::int64_t l = 0; l < sampler.tree().size(); ++l) sampler.tree().set(l, leaves[static_cast<std::size_t>(l)]);
        });
  if (m.temperature)
    state.add([&](nn::CheckpointWriter& w) { w.add("temperature", std::span<const double>(m.temperature->state())); },
              [&](const nn::CheckpointReader& r) {
                std::vector<double> ts(r.size("temperature"));
                r.read("temperature", std::span<double>(ts));
                m.temperature->set_state(ts);
              });}

std::int64_t PpoRun::resume() {
  std::int64_t start_iter = 0;
  if (can_ckpt && std::filesystem::exists(ckpt)) {
    try {
      const nn::CheckpointReader r(ckpt);
      state.load(r);
      ctx.restore_state(r);
      start_iter = next_iter;
    } catch (const nn::CheckpointError& e) {
      throw TrialFailure(std::string("ppo: cannot resume from ") + ckpt + ": " + e.what());
    }
  }
  return start_iter;
}

void PpoRun::save(std::int64_t iter) {
  next_iter = iter;
  nn::CheckpointWriter w;
  state.save(w);
  ctx.write_checkpoint(w);
}

void PpoRun::save_best() {
  if (!ckpt.empty() && s_ret.y.size() >= 50) {
    double r50 = 0;
    for (std::size_t k = s_ret.y.size() - 50; k < s_ret.y.size(); ++k) r50 += s_ret.y[k];
    r50 /= 50;
    if (r50 > best_r50) {
      best_r50 = r50;
      std::filesystem::create_directories(std::filesystem::path(ckpt).parent_path());
      nn::CheckpointWriter w;
      net_state.save(w);
      w.add("best/rolling50_return", std::span<const double>(&r50, 1));
      w.add_int("best/env_steps", env_steps);
      w.write(ctx.best_checkpoint_path());
    }
  }
}

}  // namespace erts::ppo
