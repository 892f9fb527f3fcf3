// ppo's actor-critic: the networks per torso and their Adam groups, evaluation, and one
// minibatch's gather, forward and backward pass (mlp, lstm, conv) and loss.
#include "components/agents/ppo_actor_critic.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "components/agents/networks_builder.hpp"
#include "components/nn/categorical.hpp"
#include "components/nn/gaussian.hpp"
#include "components/torso/conv_torso.hpp"
#include "components/torso/lstm_torso.hpp"
#include "components/torso/mlp_torso.hpp"
#include "core/error.hpp"

namespace erts {
namespace {

using Cat = nn::Categorical<float>;
using Gau = nn::Gaussian<float>;
using Mat = ppo::Mat;
using Vec = ppo::Vec;
using Impl = PpoAgent::Impl;

// The torso's networks into the agent, from the init stream.
struct Networks final : NetworksBuilder {
  Impl& m;
  const envs::Space& obs_space;
  Networks(Impl& i, const envs::Space& s, const Roles& r, rng::Generator g)
      : NetworksBuilder(r, std::move(g)), m(i), obs_space(s) {}
  // Linear actor and critic heads on a torso's `in` features (lstm, conv), CleanRL's
  // layer_init: std 0.01 for the actor, 1 for the critic; the actor's drawn first.
  void linear_heads(int in) {
    nn::MLPConfig head{.in = in, .out = m.out_dim, .width = 0, .depth = 0,
                       .activation = nn::Activation::tanh, .init = nn::Init::orthogonal,
                       .hidden_gain = 1.4142135623730951, .output_gain = 0.01};
    m.actor.emplace(head, init);
    head.out = 1;
    head.output_gain = 1.0;
    m.critic.emplace(head, init);
  }
  // Separate actor and critic MLPs (CleanRL's continuous agent).
  void build(const MlpTorso& torso) override {
    nn::MLPConfig a = torso.network(m.obs_dim, m.out_dim);
    a.output_gain = 0.01;  // CleanRL: actor head layer_init(std=0.01)
    m.actor.emplace(a, init);
    nn::MLPConfig v = torso.network(m.obs_dim, 1);
    v.output_gain = 1.0;  // CleanRL: critic head layer_init(std=1.0)
    m.critic.emplace(v, init);
  }
  // One LSTM (or one each) and linear heads (CleanRL's recurrent agent).
  void build(const LstmTorso& lt) override {
    m.recurrent = true;
    m.shared = lt.config.shared_critic;
    m.lstm.emplace(lt.network(m.obs_dim), init);
    if (!m.shared) m.lstm_c.emplace(lt.network(m.obs_dim), init);
    const int H = lt.config.hidden;
    linear_heads(H);
    m.eval_h = Vec::Zero(H);
    m.eval_c = Vec::Zero(H);
  }
  // The shared encoder and linear heads on its features (CleanRL's ppo_atari.py).
  void build(const ConvTorso& ct) override {
    if (const auto np = roles.params<Normalizer::Config>(); np && np->get_bool("obs"))
      throw BadInput(roles.find<Normalizer::Config>()->where +
                     ": torso conv scales the pixels itself (torso.scale); normalising "
                     "them too (normalize.obs) would z-score each pixel first: set normalize.obs: false");
    m.enc.emplace(ct.network(obs_space.shape, roles.find<Torso>()->where), init);
    linear_heads(static_cast<int>(m.enc->out()));
  }
};

}  // namespace

void PpoAgent::Impl::build_networks(const envs::Space& obs_space, const Roles& roles,
                                    rng::Generator init) {
  Networks networks(*this, obs_space, roles, std::move(init));
  roles.make<Torso>()->build_with(networks);
  log_std.assign(static_cast<std::size_t>(act_dim), 0.f);  // CleanRL: zeros
  log_std_grad.assign(log_std.size(), 0.f);
}

void PpoAgent::Impl::make_adams(double lr, double eps) {
  for (auto p : param_groups())
    adams.push_back(std::make_unique<nn::Adam<float>>(
        static_cast<nn::Index>(p.size()), nn::AdamConfig{.lr = lr, .eps = eps}));
}

void PpoAgent::Impl::encode(const Mat& x, Mat& out) {
  out.resize(enc->out(), x.cols());
  for (Eigen::Index j = 0; j < x.cols(); j += 64) {
    const Eigen::Index n = std::min<Eigen::Index>(64, x.cols() - j);
    out.middleCols(j, n) = enc->forward(x.middleCols(j, n));
  }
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
  if (enc) {
    eval_lat = enc->forward(nn::ConstMatMap<float>(eval_obs.data(), obs_dim, 1)).col(0);
    return actor->forward_single(std::span<const float>(eval_lat.data(), static_cast<std::size_t>(eval_lat.size())));
  }
  if (!recurrent) return actor->forward_single(std::span<const float>(eval_obs));
  lstm->step_single(std::span<const float>(eval_obs), eval_h, eval_c);
  return actor->forward_single(std::span<const float>(eval_h.data(), eval_h.size()));
}

std::vector<std::span<float>> PpoAgent::Impl::groups(bool grads) {
  auto of = [grads](auto& net) { return grads ? net.grads() : net.params(); };
  std::vector<std::span<float>> g = {of(*actor), of(*critic),
                                     std::span<float>(grads ? log_std_grad : log_std)};
  if (lstm) g.push_back(of(*lstm));
  if (lstm_c) g.push_back(of(*lstm_c));
  if (enc) g.push_back(of(*enc));
  return g;
}

void PpoAgent::Impl::zero_grad() {
  actor->zero_grad();
  critic->zero_grad();
  std::fill(log_std_grad.begin(), log_std_grad.end(), 0.f);
  if (lstm) lstm->zero_grad();
  if (lstm_c) lstm_c->zero_grad();
  if (enc) enc->zero_grad();
}

double PpoAgent::Impl::clip_and_step(double max_norm, double lr) {
  auto g = grad_groups();
  // Up to five groups; empty spans for the missing ones keep one call shape.
  std::span<float> e;
  const double norm = nn::clip_grad_norm<float>(
      {g[0], g[1], g[2], g.size() > 3 ? g[3] : e, g.size() > 4 ? g[4] : e}, max_norm);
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
    forward_backward_lstm(ring, units, vf_coef, norm_adv, st);
  else if (enc)
    forward_backward_conv(vf_coef, norm_adv, st);
  else
    forward_backward_mlp(vf_coef, norm_adv, st);
}

// Each unit's rollout from its stored initial state, with the episode starts' resets; the
// shared LSTM gets the actor's and the critic's gradients summed.
void PpoAgent::Impl::forward_backward_lstm(const ppo::RolloutRing& ring,
                                           const std::vector<ppo::Unit>& mb_units,
                                           double vf_coef, bool norm_adv, Stats& st) {
  const int E = static_cast<int>(mb_units.size());
  const int H = static_cast<int>(lstm->hidden());
  h0.resize(H, E);
  c0.resize(H, E);
  h0c.resize(H, E);
  c0c.resize(H, E);
  for (int j = 0; j < E; ++j) {
    const ppo::Rollout& src = ring[mb_units[static_cast<std::size_t>(j)].first];
    const int u = mb_units[static_cast<std::size_t>(j)].second;
    h0.col(j) = src.h0.col(u);
    c0.col(j) = src.c0.col(u);
    if (!shared) {
      h0c.col(j) = src.h0c.col(u);
      c0c.col(j) = src.c0c.col(u);
    }
  }
  const Mat& hs = lstm->forward(mb_obs, E, h0, c0, mb_resets);
  const Mat& o = actor->forward(hs);
  const Mat& v = shared ? critic->forward(hs)
                        : critic->forward(lstm_c->forward(mb_obs, E, h0c, c0c, mb_resets));
  loss_grads(o, v, vf_coef, norm_adv, st);
  actor->backward(dout, &dhs_a);
  critic->backward(dv, &dhs_c);
  if (shared) {
    dhs_a += dhs_c;
    lstm->backward(dhs_a);
  } else {
    lstm->backward(dhs_a);
    lstm_c->backward(dhs_c);
  }
}

// The encoder gets the actor's and the critic's gradients summed.
void PpoAgent::Impl::forward_backward_conv(double vf_coef, bool norm_adv, Stats& st) {
  const Mat& f = enc->forward(mb_obs);
  const Mat& o = actor->forward(f);
  const Mat& v = critic->forward(f);
  loss_grads(o, v, vf_coef, norm_adv, st);
  actor->backward(dout, &dfeat_a);
  critic->backward(dv, &dfeat_c);
  dfeat_a += dfeat_c;
  enc->backward(dfeat_a);
}

void PpoAgent::Impl::forward_backward_mlp(double vf_coef, bool norm_adv, Stats& st) {
  const Mat& o = actor->forward(mb_obs);
  const Mat& v = critic->forward(mb_obs);
  loss_grads(o, v, vf_coef, norm_adv, st);
  actor->backward(dout);
  critic->backward(dv);
}

}  // namespace erts
