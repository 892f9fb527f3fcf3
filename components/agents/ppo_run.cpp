// ppo's training run: its setup (parts, networks, envs, streams) and the steps of one
// iteration (schedule, rollout, advantages and signals, update, log).
#include "components/agents/ppo_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "components/nn/categorical.hpp"
#include "components/nn/gaussian.hpp"
#include "components/replay/replay.hpp"
#include "components/roles.hpp"
#include "core/error.hpp"

namespace erts::ppo {
namespace {

using Cat = nn::Categorical<float>;
using Gau = nn::Gaussian<float>;

void check_finite(double v, const char* what, std::int64_t iter) {
  if (!std::isfinite(v))
    throw TrialFailure(std::string("ppo: non-finite ") + what + " at iteration " +
                       std::to_string(iter));
}

}  // namespace

PpoRun::PpoRun(Agent& agent, const PpoAgent::Config& config, Impl& m, TrialContext& ctx)
    : agent(agent),
      config(config),
      m(m),
      ctx(ctx),
      budget(parse_budget(ctx.config())),
      env_rng(ctx.stream(Stream::env)),
      explore(ctx.stream(Stream::explore)),
      replay_rng(ctx.stream(Stream::replay)),
      mb_rng(ctx.stream(Stream::minibatch)),
      model_rng(ctx.stream(Stream::model)),
      log(ctx.log()),
      s_ret(log.series("return")),
      s_true(log.series("true_return")),
      s_len(log.series("length")),
      s_ep(log.series("episode")),
      s_term(log.series("terminated")),
      s_trunc(log.series("truncated")),
      s_fin(log.series("finished")) {
  const TrialConfig& cfg = ctx.config();
  const ComponentRegistry& reg = ctx.registry();
  per_iter = static_cast<std::int64_t>(config.num_envs) * config.num_steps;
  if (budget.env_steps <= 0)
    throw BadInput("agent ppo needs budget.env_steps > 0");
  n_iter = budget.env_steps / per_iter;
  if (n_iter <= 0)
    throw BadInput("agent ppo: budget.env_steps (" + std::to_string(budget.env_steps) +
                   ") is less than one rollout (num_envs x num_steps = " + std::to_string(per_iter) + ")");

  // Parts (defaults where a role is absent: ppo_clip, gae, no entropy bonus, no replay, no
  // normalisation, tau = 1).
  N = config.num_envs;
  T = config.num_steps;
  for (int e = 0; e < N; ++e) envs.push_back(ctx.make_env());
  const envs::Space& as = envs[0]->action_space();
  m.discrete = as.discrete;
  m.obs_dim = envs[0]->observation_space().flat_size();
  m.act_dim = m.discrete ? 0 : as.flat_size();
  m.out_dim = m.discrete ? as.n : m.act_dim;
  for (int d = 0; d < m.act_dim; ++d) {
    m.act_low.push_back(static_cast<float>(as.low[static_cast<std::size_t>(d)]));
    m.act_high.push_back(static_cast<float>(as.high[static_cast<std::size_t>(d)]));
  }
  const Roles roles(BuildContext{.obs_dim = m.obs_dim, .n_actions = m.discrete ? as.n : 0,
                                 .action_dim = m.act_dim, .config = &cfg, .registry = &reg});
  // objective, advantage, entropy and torso are always there: a configuration that leaves one
  // out has the agent's role default (i.role_defaults, applied when the trial is resolved).
  m.objective = roles.make<Objective>();
  m.advantage = roles.make<Advantage>();
  m.entropy = roles.make<EntropyBonus>();
  // The replay role under ppo describes how the update samples rollout units: uniformly
  // (none) or by priority (prioritized's alpha, beta0, eps); no transition buffer is built.
  UnitSampler::Config units;
  if (roles.provides<Replay>(kPrioritizedSampling)) {
    const ParamSet rp = *roles.params<Replay>();
    units.prioritized = true;
    units.alpha = rp.get_double("alpha");
    units.beta0 = rp.get_double("beta0");
    units.eps = rp.get_double("eps");
  }
  if (const auto nc = roles.make_if_present<Normalizer::Config>())
    m.norm = Normalizer(*nc, m.obs_dim, N, m.advantage->gamma());
  gamma = m.advantage->gamma();

  // Networks, from the init stream.
  m.build_networks(envs[0]->observation_space(), roles, ctx.stream(Stream::init));
  // The temperature (none: tau = 1). On a network whose heads share features (conv's
  // encoder) a per-state temperature (and its world model and uncertainty net) is built on
  // those features, the state it reads.
  {
    BuildContext tctx = roles.context();
    if (m.reads_features()) tctx.obs_dim = static_cast<int>(m.net->features());
    m.temperature = roles.make_if_present<Temperature>(tctx);
  }
  m.make_adams(config.lr, config.adam_eps);

  m.per_state = m.temperature ? m.temperature->per_state() : nullptr;
  if (m.per_state) m.per_state->init(model_rng);

  // Rollout storage: K rollouts in a ring.
  K = units.prioritized ? config.replay_rollouts : 1;
  ring = RolloutRing(K, T, N, m.obs_dim, m.discrete ? m.out_dim : m.act_dim, m.act_dim, m.discrete);
  H = m.recurrent ? static_cast<int>(m.rnet->state_rows()) : 0;
  if (m.recurrent)
    for (Rollout& ro : ring.rollouts) ro.s0 = m.rnet->zero_state(N);

  // Env state.
  cur.resize(m.obs_dim, N);
  raw.resize(static_cast<std::size_t>(m.obs_dim));
  tmp.resize(raw.size());
  if (m.recurrent) rstate = m.rnet->zero_state(N);
  next_start.assign(static_cast<std::size_t>(N), 1);
  ep_ret.assign(static_cast<std::size_t>(N), 0);
  ep_true = ep_ret;
  ep_len = ep_ret;
  ep_actions.resize(static_cast<std::size_t>(N));
  last_raw = ep_actions;
  const std::uint64_t base_seed = static_cast<std::uint64_t>(env_rng.integers(0, 1LL << 31));
  for (int e = 0; e < N; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    reset_gen.emplace_back(base_seed + static_cast<std::uint64_t>(e));  // = reset(seed)
    envs[ue]->reset_from(reset_gen[ue], raw);
    last_raw[ue] = raw;
    const int cap = envs[ue]->max_episode_steps() > 0 ? envs[ue]->max_episode_steps() : 1000;
    ep_actions[ue].reserve(static_cast<std::size_t>(cap * std::max(m.act_dim, 1)));
    m.norm.observe_obs(raw, std::span<float>(cur.col(e).data(), raw.size()));
  }
  out.resize(m.out_dim, N);
  vals.resize(1, N);
  lp.resize(std::max(m.out_dim, 1));
  act.resize(std::max(m.act_dim, 1));
  lse.resize(std::max(m.act_dim, 1));
  acts_all.resize(static_cast<std::size_t>(N * m.act_dim));
  raws_all.resize(static_cast<std::size_t>(N * m.obs_dim));
  env_ptrs.clear();
  act_views.clear();
  raw_views.clear();
  for (int e = 0; e < N; ++e) {
    env_ptrs.push_back(envs[static_cast<std::size_t>(e)].get());
    act_views.push_back(std::span<const float>(acts_all).subspan(
        static_cast<std::size_t>(e * m.act_dim), static_cast<std::size_t>(m.act_dim)));
    raw_views.push_back(std::span<float>(raws_all).subspan(static_cast<std::size_t>(e * m.obs_dim),
                                                           static_cast<std::size_t>(m.obs_dim)));
  }
  results.resize(static_cast<std::size_t>(N));
  last_v.resize(static_cast<std::size_t>(N));

  sampler = UnitSampler(units, K, T, N, m.recurrent);
  best_r50 = -std::numeric_limits<double>::infinity();

  ckpt = ctx.checkpoint_path();
  can_ckpt = !ckpt.empty() && (!m.temperature || m.temperature->checkpointable());
  describe_checkpoint();
}

float PpoRun::value_of(std::span<const float> obs_n, int e) {
  if (m.net) return m.net->single(1, obs_n)[0];
  return m.rnet->peek(obs_n, rstate, e, 1)[0];
}

void PpoRun::start_clock() {
  t0 = std::chrono::steady_clock::now();
  steps0 = env_steps;
}

Schedule PpoRun::schedule(std::int64_t iter) {
  // Progress through the budget: env steps, or episodes when they are the budget (whichever
  // is further); the lr anneals linearly over it (CleanRL: over iterations).
  double progress = static_cast<double>(env_steps) / static_cast<double>(budget.env_steps);
  if (config.max_episodes > 0)
    progress = std::max(progress, static_cast<double>(episodes) / static_cast<double>(config.max_episodes));
  const double frac = config.max_episodes > 0
                          ? 1.0 - std::min(progress, 1.0)
                          : 1.0 - static_cast<double>(iter) / static_cast<double>(n_iter);
  const double lr = config.anneal_lr ? frac * config.lr : config.lr;
  if (m.temperature) m.temperature->set_progress(progress);
  return Schedule{.progress = progress, .lr = lr};
}

void PpoRun::collect_rollout() {
  Rollout& ro = ring.current();
  // A recurrent network's states entering the rollout, from which the update recomputes it.
  if (m.recurrent) ro.s0 = rstate;
  for (int t = 0; t < T; ++t) {
    policy_outputs();
    if (m.discrete) {
      for (int e = 0; e < N; ++e) step_env(ro, t, e);
      continue;
    }
    for (int e = 0; e < N; ++e) {
      const float ftau = record_state(ro, t, e);
      choose_box_action(ro, t, e, ftau, std::span<float>(acts_all).subspan(
          static_cast<std::size_t>(e * m.act_dim), static_cast<std::size_t>(m.act_dim)));
    }
    envs::Env::step_all(env_ptrs, act_views, raw_views, results);
    for (int e = 0; e < N; ++e)
      after_step(ro, t, e, results[static_cast<std::size_t>(e)], raw_views[static_cast<std::size_t>(e)]);
  }
}

void PpoRun::policy_outputs() {
  float* const heads[] = {out.data(), vals.data()};
  if (m.recurrent) {
    m.rnet->step(cur, rstate, next_start, heads);
  } else {
    m.net->infer(cur.data(), N, heads);
    if (m.per_state && m.reads_features()) m.lat = m.net->last_features();  // F x N, this step's
  }
}

float PpoRun::record_state(Rollout& ro, int t, int e) {
  const std::size_t i = static_cast<std::size_t>(t * N + e);
  const std::size_t ue = static_cast<std::size_t>(e);
  const std::span<const float> o =
      m.reads_features() && m.per_state
          ? std::span<const float>(m.lat.col(e).data(), static_cast<std::size_t>(m.lat.rows()))
          : std::span<const float>(cur.col(e).data(), static_cast<std::size_t>(m.obs_dim));
  const double tau = m.tau_at(o);
  const float ftau = static_cast<float>(tau);
  ro.obs.col(static_cast<Eigen::Index>(i)) = cur.col(e);
  ro.start[i] = next_start[ue];
  ro.value[i] = vals(0, e);
  ro.tau[i] = ftau;
  return ftau;
}

void PpoRun::choose_box_action(Rollout& ro, int t, int e, float ftau, std::span<float> to) {
  const std::size_t i = static_cast<std::size_t>(t * N + e);
  const std::size_t ue = static_cast<std::size_t>(e);
  const float lt = std::log(ftau);
  for (int d = 0; d < m.act_dim; ++d) lse[d] = m.log_std[static_cast<std::size_t>(d)] + lt;
  Gau::sample(out.col(e), lse, explore, act);
  ro.act_c.col(static_cast<Eigen::Index>(i)) = act;
  float lpv = 0;
  Gau::log_prob(out.col(e), lse, act, std::span<float>(&lpv, 1));
  ro.logp[i] = lpv;
  for (int d = 0; d < m.act_dim; ++d) {
    const auto ud = static_cast<std::size_t>(d);
    to[ud] = std::clamp(act[d], m.act_low[ud], m.act_high[ud]);  // ClipAction
  }
  for (int d = 0; d < m.act_dim; ++d)
    ro.env_act(d, static_cast<Eigen::Index>(i)) = to[static_cast<std::size_t>(d)];
  ep_actions[ue].insert(ep_actions[ue].end(), to.begin(), to.end());
}

void PpoRun::step_env(Rollout& ro, int t, int e) {
  const std::size_t i = static_cast<std::size_t>(t * N + e);
  const std::size_t ue = static_cast<std::size_t>(e);
  const float ftau = record_state(ro, t, e);
  const int a = Cat::sample(out.col(e), ftau, explore);
  Cat::log_probs(out.col(e), ftau, lp);
  ro.act_d[i] = a;
  ro.logp[i] = lp[a];
  ro.env_act.col(static_cast<Eigen::Index>(i)).setZero();
  ro.env_act(a, static_cast<Eigen::Index>(i)) = 1.f;
  ep_actions[ue].push_back(static_cast<float>(a));
  const envs::StepResult r = envs[ue]->step(a, raw);
  after_step(ro, t, e, r, raw);
}

void PpoRun::after_step(Rollout& ro, int t, int e, const envs::StepResult& r, std::span<float> raw) {
  const std::size_t i = static_cast<std::size_t>(t * N + e);
  const std::size_t ue = static_cast<std::size_t>(e);
  envs::Env& env = *envs[ue];
  ++env_steps;
  ep_ret[ue] += r.reward;
  ep_true[ue] += r.true_reward;
  ep_len[ue] += 1;
  double rew = m.norm.reward(e, r.reward, r.terminated);
  const bool done = r.terminated || r.truncated;
  if (done) {
    m.norm.apply_obs(raw, tmp);
    ro.next_obs.col(static_cast<Eigen::Index>(i)) =
        Eigen::Map<const Vec>(tmp.data(), static_cast<Eigen::Index>(tmp.size()));
  }
  if (r.truncated && !r.terminated && config.bootstrap_truncation)
    rew += gamma * static_cast<double>(value_of(tmp, e));
  ro.reward[i] = static_cast<float>(rew);
  ro.done[i] = done ? 1 : 0;
  next_start[ue] = done ? 1 : 0;
  if (done) {
    const double x = static_cast<double>(env_steps);
    s_ret.add(x, ep_ret[ue]);
    s_true.add(x, ep_true[ue]);
    s_len.add(x, ep_len[ue]);
    s_ep.add(static_cast<double>(episodes++), x);
    s_term.add(x, r.terminated ? 1.0 : 0.0);
    s_trunc.add(x, r.truncated && !r.terminated ? 1.0 : 0.0);
    s_fin.add(x, r.terminated && r.true_reward > -100.0 ? 1.0 : 0.0);
    ep_ret[ue] = ep_true[ue] = ep_len[ue] = 0;
    reset_gen[ue] = env.generator();
    ep_actions[ue].clear();
    env.reset(std::nullopt, raw);
  }
  std::copy(raw.begin(), raw.end(), last_raw[ue].begin());
  m.norm.observe_obs(raw, std::span<float>(cur.col(e).data(), raw.size()));
  if (!done) ro.next_obs.col(static_cast<Eigen::Index>(i)) = cur.col(e);
  ctx.on_env_steps(env_steps, agent);
}

RolloutSignals PpoRun::compute_advantages(std::int64_t iter) {
  Rollout& ro = ring.current();
  for (int e = 0; e < N; ++e) {
    // The next observation begins an episode: its value comes from a zero state.
    if (m.recurrent && next_start[static_cast<std::size_t>(e)]) RecurrentNet::reset(rstate, e);
    last_v[static_cast<std::size_t>(e)] =
        value_of(std::span<const float>(cur.col(e).data(), static_cast<std::size_t>(m.obs_dim)), e);
  }
  RolloutView view{T, N, ro.reward, ro.value, ro.done, last_v};
  m.advantage->compute(view, ro.adv, ro.ret);
  ro.filled = true;
  double abs_td = 0, abs_adv = 0, tau_sum = 0, tau_sq = 0, var_ret = 0, var_res = 0, mean_ret = 0,
         mean_res = 0;
  const std::size_t n = ro.adv.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t e = i % static_cast<std::size_t>(N);
    const double v_next = i + static_cast<std::size_t>(N) < n ? ro.value[i + static_cast<std::size_t>(N)]
                                                              : last_v[e];
    abs_td += std::abs(ro.reward[i] + gamma * v_next * (ro.done[i] ? 0.0 : 1.0) - ro.value[i]);
    abs_adv += std::abs(ro.adv[i]);
    tau_sum += ro.tau[i];
    tau_sq += static_cast<double>(ro.tau[i]) * ro.tau[i];
    mean_ret += ro.ret[i];
    mean_res += ro.ret[i] - ro.value[i];
  }
  const double dn = static_cast<double>(n);
  abs_td /= dn;
  abs_adv /= dn;
  mean_ret /= dn;
  mean_res /= dn;
  for (std::size_t i = 0; i < n; ++i) {
    var_ret += (ro.ret[i] - mean_ret) * (ro.ret[i] - mean_ret);
    const double res = ro.ret[i] - ro.value[i];
    var_res += (res - mean_res) * (res - mean_res);
  }
  // A per-state temperature sees the rollout (erts_per_state trains its models on it).
  if (m.per_state) {
    abs_adv_buf.resize(n);
    for (std::size_t i = 0; i < n; ++i) abs_adv_buf[i] = std::abs(ro.adv[i]);
    RolloutTransitions tr;
    tr.steps = T;
    tr.envs = N;
    tr.obs_dim = m.obs_dim;
    tr.act_dim = static_cast<int>(ro.env_act.rows());
    tr.obs = std::span<const float>(ro.obs.data(), static_cast<std::size_t>(ro.obs.size()));
    tr.next_obs = std::span<const float>(ro.next_obs.data(), static_cast<std::size_t>(ro.next_obs.size()));
    if (m.reads_features()) {
      // The latents of s_t and s_{t+1} under the network that acted (no update in between).
      m.net->features_of(ro.obs, m.lat);
      m.net->features_of(ro.next_obs, m.next_lat);
      tr.obs_dim = static_cast<int>(m.lat.rows());
      tr.obs = std::span<const float>(m.lat.data(), static_cast<std::size_t>(m.lat.size()));
      tr.next_obs = std::span<const float>(m.next_lat.data(), static_cast<std::size_t>(m.next_lat.size()));
    }
    tr.actions = std::span<const float>(ro.env_act.data(), static_cast<std::size_t>(ro.env_act.size()));
    tr.done = ro.done;
    tr.abs_advantage = abs_adv_buf;
    m.per_state->observe_rollout(tr, model_rng);
  }
  const double explained = var_ret == 0 ? std::numeric_limits<double>::quiet_NaN() : 1.0 - var_res / var_ret;
  check_finite(abs_adv, "advantage", iter);
  return RolloutSignals{.abs_td = abs_td, .abs_adv = abs_adv, .tau_sum = tau_sum, .tau_sq = tau_sq,
                        .explained = explained, .n = dn};
}

UpdateStats PpoRun::update(const Schedule& s) {
  // Priorities of the new rollout's units.
  sampler.set_priorities(ring.slot, ring.current());

  const auto t_update = std::chrono::steady_clock::now();
  const int epochs = m.objective->epochs().value_or(config.update_epochs);
  const int units_mb = sampler.units_per_rollout() / config.num_minibatches;
  sampler.begin_update(ring.slot, ring.filled(), s.progress);
  UpdateStats up;
  Impl::Stats& st = up.st;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    ++up.epochs_run;
    sampler.begin_epoch(mb_rng);
    for (int b = 0; b < config.num_minibatches; ++b) {
      sampler.draw(b, units_mb, replay_rng);
      m.gather(ring, sampler.units(), sampler.weights(), T, N);
      m.forward_backward(ring, sampler.units(), config.vf_coef, config.norm_adv, st);
      st.grad_norm += m.clip_and_step(config.max_grad_norm, s.lr);
      st.updates += 1;
    }
    // CleanRL's target_kl: the epochs stop once the last minibatch's approx_kl exceeds it.
    if (config.target_kl > 0 && st.mb_n > 0 && st.mb_kl / st.mb_n > config.target_kl) break;
  }
  // The policy update's wall time (kept out of the digest by its wall_ prefix): the per-state
  // cost split (bench/per_state_cost_bench.cpp) against a learning temperature's own wall_
  // curves.
  up.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_update).count();
  return up;
}

void PpoRun::log_iteration(std::int64_t iter, const Schedule& s, const RolloutSignals& sig,
                           const UpdateStats& up) {
  const Impl::Stats& st = up.st;
  check_finite(st.pg + st.vl, "loss", iter);
  const double x = static_cast<double>(env_steps);
  const double cnt = std::max(st.n, 1.0);
  log.series("approx_kl").add(x, st.kl / cnt);
  if (config.target_kl > 0) log.series("update_epochs_run").add(x, up.epochs_run);
  log.series("clip_frac").add(x, st.clip / cnt);
  log.series("entropy").add(x, st.ent / cnt);
  log.series("policy_loss").add(x, st.pg / cnt);
  log.series("value_loss").add(x, st.vl / cnt);
  log.series("grad_norm").add(x, st.grad_norm / std::max(st.updates, 1.0));
  if (std::isfinite(sig.explained)) log.series("explained_variance").add(x, sig.explained);
  log.series("lr").add(x, s.lr);
  const double tau_mean = sig.tau_sum / sig.n;
  log.series("tau").add(x, tau_mean);
  log.series("tau_std").add(x, std::sqrt(std::max(0.0, sig.tau_sq / sig.n - tau_mean * tau_mean)));
  log.series("td_error").add(x, sig.abs_td);
  log.series("mean_abs_adv").add(x, sig.abs_adv);
  if (m.temperature) {
    m.temperature->observe(Signals{.td_error = sig.abs_td, .mean_abs_advantage = sig.abs_adv});
    if (m.temperature->driven_by()) log.series("signal").add(x, m.temperature->signal());
  }
  if (m.per_state) m.per_state->log(log, x);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log.series("sps").add(x, wall > 0 ? static_cast<double>(env_steps - steps0) / wall : 0.0);
  log.series("wall_policy_update_s").add(x, up.wall_s);
}

}  // namespace erts::ppo
