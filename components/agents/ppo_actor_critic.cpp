// ppo's actor-critic: the networks of its torso and their Adam groups, evaluation, and one
// minibatch's gather, forward and backward pass (feed-forward, recurrent) and loss.
#include "components/agents/ppo_actor_critic.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "components/nn/categorical.hpp"
#include "components/nn/gaussian.hpp"
#include "core/error.hpp"

namespace erts {
namespace {

using Cat = nn::Categorical<float>;
using Gau = nn::Gaussian<float>;
using Mat = ppo::Mat;
using Vec = ppo::Vec;
using Impl = PpoAgent::Impl;

}  // namespace

void PpoAgent::Impl::build_networks(const envs::Space& obs_space, const Roles& roles,
                                    rng::Generator init) {
  if (const auto np = roles.params<Normalizer::Config>();
      np && np->get_bool("obs") && roles.provides<Torso>(kScalesItsInput))
    throw BadInput(roles.find<Normalizer::Config>()->where + ": torso " + roles.find<Torso>()->type +
                   " scales its input itself (torso.scale); normalising it too (normalize.obs) "
                   "would z-score each input first: set normalize.obs: false");
  // The policy's head (CleanRL's layer_init std 0.01) and the value head (std 1), in that order.
  const NetRequest request{.obs_shape = obs_space.shape,
                           .heads = {{.out = out_dim, .gain = 0.01}, {.out = 1, .gain = 1.0}},
                           .where = roles.find<Torso>()->where};
  const auto torso = roles.make<Torso>();
  recurrent = roles.provides<Torso>(kRecurrentTorso);
  if (recurrent) {
    rnet = torso->recurrent(request, init);
    eval_rstate = rnet->zero_state(1);
  } else {
    net = torso->feedforward(request, init);
  }
  log_std.assign(static_cast<std::size_t>(act_dim), 0.f);  // CleanRL: zeros
  log_std_grad.assign(log_std.size(), 0.f);
}

void PpoAgent::Impl::make_adams(double lr, double eps) {
  for (auto p : param_groups())
    adams.push_back(std::make_unique<nn::Adam<float>>(
        static_cast<nn::Index>(p.size()), nn::AdamConfig{.lr = lr, .eps = eps}));
}

double PpoAgent::Impl::tau_at(std::span<const float> obs) {
  const double t = per_state ? per_state->tau_at(obs) : temperature ? temperature->tau() : 1.0;
  if (!(t > 0) || !std::isfinite(t))
    throw TrialFailure("ppo: the temperature gave tau = " + std::to_string(t));
  return t;
}

const PpoAgent::Impl::Vec& PpoAgent::Impl::eval_outputs(std::span<const float> raw) {
  eval_obs.resize(raw.size());
  norm.apply_obs(raw, eval_obs);
  if (net) return net->single(0, std::span<const float>(eval_obs));
  return rnet->step_single(std::span<const float>(eval_obs), eval_rstate, 0);
}

std::vector<std::span<float>> PpoAgent::Impl::groups(bool grads) {
  const std::span<float> ls(grads ? log_std_grad : log_std);
  std::vector<std::span<float>> g = net ? net->groups(grads) : rnet->groups(grads);
  g.insert(g.begin() + (net ? net->heads() : rnet->heads()), ls);
  return g;
}

void PpoAgent::Impl::zero_grad() {
  std::fill(log_std_grad.begin(), log_std_grad.end(), 0.f);
  if (net)
    net->zero_grad();
  else
    rnet->zero_grad();
}

double PpoAgent::Impl::clip_and_step(double max_norm, double lr) {
  auto g = grad_groups();
  const double norm = nn::clip_grad_norm<float>(std::span(g), max_norm);
  auto p = param_groups();
  for (std::size_t i = 0; i < p.size(); ++i) {
    adams[i]->set_lr(lr);
    adams[i]->step(p[i], g[i]);
  }
  return norm;
}

void PpoAgent::Impl::loss_grads(const Mat& out, const Mat& v, double vf_coef, bool norm_adv, Stats& st) {
  st.mb_kl = 0;
  st.mb_n = 0;
  const Eigen::Index m = out.cols();
  const auto M = static_cast<std::size_t>(m);
  // Per-minibatch advantage normalisation (CleanRL: mean, unbiased std, + 1e-8).
  std::vector<float>& adv = mb_adv;
  if (norm_adv && M > 1) {
    double mean = 0, var = 0;
    for (float a : adv) mean += a;
    mean /= static_cast<double>(M);
    for (float a : adv) var += (a - mean) * (a - mean);
    const double sd = std::sqrt(var / static_cast<double>(M - 1));
    for (float& a : adv) a = static_cast<float>((a - mean) / (sd + 1e-8));
  }
  logp.resize(M);
  ent.resize(M);
  dlogp.resize(M);
  dent.resize(M);
  if (discrete) {
    for (Eigen::Index j = 0; j < m; ++j) {
      const auto col = out.middleCols(j, 1);
      const std::size_t u = static_cast<std::size_t>(j);
      Cat::log_prob(col, std::span<const int>(&mb_act_d[u], 1), mb_tau[u],
                    std::span<float>(&logp[u], 1));
      Cat::entropy(col, mb_tau[u], std::span<float>(&ent[u], 1));
    }
  } else {
    lse.resize(act_dim, m);
    for (Eigen::Index j = 0; j < m; ++j) {
      const float lt = std::log(mb_tau[static_cast<std::size_t>(j)]);
      for (int d = 0; d < act_dim; ++d) lse(d, j) = log_std[static_cast<std::size_t>(d)] + lt;
    }
    Gau::log_prob(out, lse, mb_act_c, logp);
    Gau::entropy(lse, ent);
  }
  const double inv_m = 1.0 / static_cast<double>(m);
  const auto vclip = objective->value_clip();
  const double clip = objective->clip();
  dv.resize(1, m);
  for (std::size_t j = 0; j < M; ++j) {
    double g = 0, gv = 0;
    const double pg = objective->loss(logp[j], mb_logp_old[j], adv[j], &g);
    const double vl = value_loss(v(0, static_cast<Eigen::Index>(j)), mb_vold[j], mb_ret[j], vclip, &gv);
    const double coef = entropy->coef(mb_tau[j]);
    const double w = mb_w[j];
    dlogp[j] = static_cast<float>(w * g * inv_m);
    dent[j] = static_cast<float>(-w * coef * inv_m);
    dv(0, static_cast<Eigen::Index>(j)) = static_cast<float>(w * vf_coef * gv * inv_m);
    const double logratio = static_cast<double>(logp[j]) - mb_logp_old[j];
    const double ratio = std::exp(logratio);
    st.kl += (ratio - 1.0) - logratio;  // CleanRL's approx_kl (Schulman's k3)
    st.mb_kl += (ratio - 1.0) - logratio;
    st.mb_n += 1;
    st.clip += clip > 0 && std::abs(ratio - 1.0) > clip ? 1.0 : 0.0;
    st.ent += ent[j];
    st.pg += pg;
    st.vl += vl;
    st.n += 1;
  }
  if (discrete) {
    dout.resize(out_dim, m);
    for (Eigen::Index j = 0; j < m; ++j) {
      const std::size_t u = static_cast<std::size_t>(j);
      Cat::backward(out.middleCols(j, 1), std::span<const int>(&mb_act_d[u], 1), mb_tau[u],
                    std::span<const float>(&dlogp[u], 1), std::span<const float>(&dent[u], 1),
                    dcol);
      dout.col(j) = dcol.col(0);
    }
  } else {
    Gau::backward(out, lse, mb_act_c, dlogp, dent, dout, dlse);
    for (int d = 0; d < act_dim; ++d) {
      double s = 0;
      for (Eigen::Index j = 0; j < m; ++j) s += dlse(d, j);
      log_std_grad[static_cast<std::size_t>(d)] += static_cast<float>(s);
    }
  }
}

void PpoAgent::Impl::gather(const ppo::RolloutRing& ring, const std::vector<ppo::Unit>& mb_units,
                            const std::vector<float>& unit_w, int T, int N) {
  const int E = static_cast<int>(mb_units.size());
  const int msz = recurrent ? E * T : E;
  const auto M = static_cast<std::size_t>(msz);
  mb_obs.resize(obs_dim, msz);
  if (discrete) mb_act_d.resize(M); else mb_act_c.resize(act_dim, msz);
  for (auto* v : {&mb_logp_old, &mb_adv, &mb_ret, &mb_vold, &mb_tau, &mb_w}) v->resize(M);
  mb_resets.resize(M);
  for (int col = 0; col < msz; ++col) {
    const int j = recurrent ? col % E : col;
    const int t = recurrent ? col / E : 0;
    const ppo::Rollout& src = ring[mb_units[static_cast<std::size_t>(j)].first];
    const int unit = mb_units[static_cast<std::size_t>(j)].second;
    const std::size_t i = static_cast<std::size_t>(recurrent ? t * N + unit : unit);
    const auto uc = static_cast<std::size_t>(col);
    mb_obs.col(col) = src.obs.col(static_cast<Eigen::Index>(i));
    if (discrete) mb_act_d[uc] = src.act_d[i]; else mb_act_c.col(col) = src.act_c.col(static_cast<Eigen::Index>(i));
    mb_logp_old[uc] = src.logp[i];
    mb_adv[uc] = src.adv[i];
    mb_ret[uc] = src.ret[i];
    mb_vold[uc] = src.value[i];
    mb_tau[uc] = src.tau[i];
    mb_w[uc] = unit_w[static_cast<std::size_t>(j)];
    mb_resets[uc] = src.start[i];
  }
}

void PpoAgent::Impl::forward_backward(const ppo::RolloutRing& ring,
                                      const std::vector<ppo::Unit>& units, double vf_coef,
                                      bool norm_adv, Stats& st) {
  zero_grad();
  if (recurrent)
    forward_backward_recurrent(ring, units, vf_coef, norm_adv, st);
  else
    forward_backward_feedforward(vf_coef, norm_adv, st);
}

// Each unit's rollout from its stored start state, with the episode starts' resets.
void PpoAgent::Impl::forward_backward_recurrent(const ppo::RolloutRing& ring,
                                                const std::vector<ppo::Unit>& mb_units,
                                                double vf_coef, bool norm_adv, Stats& st) {
  const auto E = static_cast<nn::Index>(mb_units.size());
  if (mb_s0.empty()) mb_s0 = rnet->zero_state(E);
  for (Mat& part : mb_s0) part.resize(rnet->state_rows(), E);
  for (nn::Index j = 0; j < E; ++j) {
    const ppo::Rollout& src = ring[mb_units[static_cast<std::size_t>(j)].first];
    const int u = mb_units[static_cast<std::size_t>(j)].second;
    for (std::size_t p = 0; p < mb_s0.size(); ++p) mb_s0[p].col(j) = src.s0[p].col(u);
  }
  rnet->forward(mb_obs, E, mb_s0, mb_resets);
  loss_grads(rnet->out(0), rnet->out(1), vf_coef, norm_adv, st);
  const Mat* const d[] = {&dout, &dv};
  rnet->backward(d);
}

// The network's backward pass gets both heads' gradients (conv: summed into the encoder).
void PpoAgent::Impl::forward_backward_feedforward(double vf_coef, bool norm_adv, Stats& st) {
  net->forward(mb_obs);
  loss_grads(net->out(0), net->out(1), vf_coef, norm_adv, st);
  const Mat* const d[] = {&dout, &dv};
  net->backward(d);
}

}  // namespace erts
