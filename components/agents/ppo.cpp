#include "components/agents/ppo.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <limits>
#include <numeric>

#include "components/nn/categorical.hpp"
#include "components/nn/checkpoint_state.hpp"
#include "components/nn/gaussian.hpp"
#include "components/replay/replay.hpp"
#include "components/agents/networks_builder.hpp"
#include "components/roles.hpp"
#include "components/torso/conv_torso.hpp"
#include "components/torso/lstm_torso.hpp"
#include "components/torso/mlp_torso.hpp"
#include "core/budget.hpp"
#include "core/error.hpp"
#include "core/spec_builders.hpp"
#include "envs/rng/shuffle.hpp"

namespace erts {
namespace {

using Cat = nn::Categorical<float>;
using Gau = nn::Gaussian<float>;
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
  Mat h0, c0, h0c, c0c;     // LSTM states entering step 0 (H x N); *c: the critic's own LSTM
  bool filled = false;
};

void check_finite(double v, const char* what, std::int64_t iter) {
  if (!std::isfinite(v))
    throw TrialFailure(std::string("ppo: non-finite ") + what + " at iteration " +
                       std::to_string(iter));
}

}  // namespace

struct PpoAgent::Impl {
  // Parts.
  std::unique_ptr<Objective> objective;
  std::unique_ptr<Advantage> advantage;
  std::unique_ptr<EntropyBonus> entropy;
  std::unique_ptr<Temperature> temperature;  // null: tau = 1
  Normalizer norm;
  bool prioritized = false;
  double alpha = 0.6, beta0 = 0.4, prio_eps = 1e-6;

  // Shapes.
  bool discrete = true;
  int obs_dim = 0, out_dim = 0, act_dim = 0;
  std::vector<float> act_low, act_high;

  // Networks.
  bool recurrent = false, shared = true;
  std::optional<nn::MLP<float>> actor, critic;
  std::optional<nn::LSTM<float>> lstm, lstm_c;
  std::optional<nn::ConvEncoder<float>> enc;  // torso conv: shared by the linear heads
  Mat dfeat_a, dfeat_c;                        // dL/d(features) from the actor and the critic
  // torso conv + a per-state temperature: it reads the encoder's features (the latent state,
  // stop-gradient), not the pixels: tau(s) from u(latent), its world model predicting the next
  // latent from the latent and the action. lat / next_lat: a rollout's, computed after it.
  Mat lat, next_lat;
  Vec eval_lat;
  // x's columns through the encoder in chunks of 64 (im2col of a 96 x 96 frame is ~0.4 MB a
  // sample), into out (features x cols); the same bits as one batch (conv.hpp).
  void encode(const Mat& x, Mat& out) {
    out.resize(enc->out(), x.cols());
    for (Eigen::Index j = 0; j < x.cols(); j += 64) {
      const Eigen::Index n = std::min<Eigen::Index>(64, x.cols() - j);
      out.middleCols(j, n) = enc->forward(x.middleCols(j, n));
    }
  }
  // What a per-state temperature reads for the last eval_outputs(): the latent with a conv torso.
  std::span<const float> eval_state() const {
    if (enc) return {eval_lat.data(), static_cast<std::size_t>(eval_lat.size())};
    return eval_obs;
  }
  std::vector<float> log_std, log_std_grad;
  std::vector<std::unique_ptr<nn::Adam<float>>> adams;  // actor, critic, log_std, lstm, lstm_c | enc

  // Evaluation scratch.
  std::vector<float> eval_obs;
  Vec eval_h, eval_c, eval_hc, eval_cc;
  Vec eval_lse, eval_act;

  double tau_at(std::span<const float> obs) {
    const double t = temperature ? temperature->tau_at(obs) : 1.0;
    if (!(t > 0) || !std::isfinite(t))
      throw TrialFailure("ppo: the temperature gave tau = " + std::to_string(t));
    return t;
  }

  // Policy outputs of one normalised observation for evaluation (advances the eval LSTM state).
  const Vec& eval_outputs(std::span<const float> raw) {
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

  std::vector<std::span<float>> param_groups() {
    std::vector<std::span<float>> g = {actor->params(), critic->params(),
                                       std::span<float>(log_std)};
    if (lstm) g.push_back(lstm->params());
    if (lstm_c) g.push_back(lstm_c->params());
    if (enc) g.push_back(enc->params());
    return g;
  }
  std::vector<std::span<float>> grad_groups() {
    std::vector<std::span<float>> g = {actor->grads(), critic->grads(),
                                       std::span<float>(log_std_grad)};
    if (lstm) g.push_back(lstm->grads());
    if (lstm_c) g.push_back(lstm_c->grads());
    if (enc) g.push_back(enc->grads());
    return g;
  }
  void zero_grad() {
    actor->zero_grad();
    critic->zero_grad();
    std::fill(log_std_grad.begin(), log_std_grad.end(), 0.f);
    if (lstm) lstm->zero_grad();
    if (lstm_c) lstm_c->zero_grad();
    if (enc) enc->zero_grad();
  }
  double clip_and_step(double max_norm, double lr) {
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

  // Minibatch scratch.
  Mat mb_obs, mb_act_c, lse, dout, dmean, dlse, dv, dhs_a, dhs_c, dcol, h0, c0, h0c, c0c;
  std::vector<int> mb_act_d;
  std::vector<float> mb_logp_old, mb_adv, mb_ret, mb_vold, mb_tau, mb_w, logp, ent, dlogp, dent;
  std::vector<std::uint8_t> mb_resets;

  struct Stats {
    double kl = 0, clip = 0, ent = 0, pg = 0, vl = 0, n = 0, grad_norm = 0, updates = 0;
    double mb_kl = 0, mb_n = 0;  // the last minibatch's approx_kl sum and size (target_kl)
  };

  // The loss of one gathered minibatch given the heads' outputs `out` (out_dim x m) and
  // values `v` (1 x m): fills dout and dv (dL/d outputs) and log_std_grad, adds to stats.
  void loss_grads(const Mat& out, const Mat& v, double vf_coef, bool norm_adv, Stats& st) {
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
};

PpoAgent::Config PpoAgent::Config::from(const ParamSet& p) {
  Config c;
  c.num_envs = static_cast<int>(p.get_int("num_envs"));
  c.num_steps = static_cast<int>(p.get_int("num_steps"));
  c.num_minibatches = static_cast<int>(p.get_int("num_minibatches"));
  c.update_epochs = static_cast<int>(p.get_int("update_epochs"));
  c.lr = p.get_double("lr");
  c.anneal_lr = p.get_bool("anneal_lr");
  c.adam_eps = p.get_double("adam_eps");
  c.max_grad_norm = p.get_double("max_grad_norm");
  c.norm_adv = p.get_bool("norm_adv");
  c.vf_coef = p.get_double("vf_coef");
  c.bootstrap_truncation = p.get_bool("bootstrap_truncation");
  c.replay_rollouts = static_cast<int>(p.get_int("replay_rollouts"));
  c.max_episodes = p.get_int("max_episodes");
  c.target_kl = p.get_double("target_kl");
  return c;
}

ComponentInfo PpoAgent::info() {
  ComponentInfo i;
  i.role = "agent";
  i.name = "ppo";
  i.doc = "PPO (Schulman et al. 2017), CleanRL-style, composed from torso, objective, "
          "advantage, entropy, replay, normalize and temperature; discrete or continuous";
  i.schema = {
      spec::integer("num_envs", "1", "envs stepped in turn in the trial's one thread; default: "
                                     "CleanRL ppo_continuous_action.py")
          .at_least(1),
      spec::integer("num_steps", "2048", "steps per env per rollout; default: CleanRL").at_least(1),
      spec::integer("num_minibatches", "32", "minibatches per epoch; default: CleanRL").at_least(1),
      spec::integer("update_epochs", "10", "epochs per rollout (vanilla_pg sets its own); "
                                           "default: CleanRL")
          .at_least(1),
      spec::real("lr", "3e-4", "Adam learning rate; default: CleanRL").above(0.0),
      spec::boolean("anneal_lr", "true", "anneal lr linearly to 0 over the budget; default: CleanRL"),
      spec::real("adam_eps", "1e-5", "Adam epsilon; default: CleanRL (torch's is 1e-8)").above(0.0),
      spec::real("max_grad_norm", "0.5", "global gradient-norm clip; default: CleanRL").above(0.0),
      spec::boolean("norm_adv", "true", "normalise advantages per minibatch; default: CleanRL"),
      spec::real("vf_coef", "0.5", "value-loss coefficient; default: CleanRL").at_least(0.0),
      spec::boolean("bootstrap_truncation", "true",
                    "a time-limit truncation bootstraps from V(final observation) instead of "
                    "ending the return (SB3; CleanRL treats it as terminal)")
          .departs("CleanRL's ppo.py and ppo_continuous_action.py: false (a time-limit "
                   "truncation ends the return as a termination does); set "
                   "agent.bootstrap_truncation: false to run CleanRL's algorithm"),
      spec::integer("replay_rollouts", "1",
                    "K: rollouts kept for replay prioritized (1: the current one only)")
          .at_least(1),
      spec::integer("max_episodes", "0",
                    "stop at the first iteration boundary once this many training episodes "
                    "have ended (the paper's Table 4: 400); budget.env_steps stays the cap; "
                    "0: no episode budget")
          .at_least(0),
      spec::real("target_kl", "0",
                 "stop a rollout's epochs once the last minibatch's approx_kl exceeds it "
                 "(CleanRL's --target-kl); default 0: off, as CleanRL's None")
          .at_least(0.0)
          .not_in_id_at_default(),
  };
  i.provides = [](const ParamSet&) {
    return std::vector<std::string>{std::string(signal_name(Signal::td_error)),
                                    std::string(signal_name(Signal::mean_abs_advantage)), "per_state"};
  };
  i.uses = {"torso",     "objective",   "advantage",   "entropy",    "replay",
            "normalize", "temperature", "world_model", "uncertainty"};
  i.role_types = {{"torso", {"mlp", "lstm", "conv"}}, {"replay", {"none", "prioritized"}}};
  i.role_defaults = {
      {"torso", {"mlp", {{"activation", "tanh"}}, "CleanRL ppo.py's tanh actor and critic"}},
      {"objective", {"ppo_clip", {}, "PPO's clipped surrogate, CleanRL ppo.py"}},
      {"advantage", {"gae", {}, "CleanRL ppo.py"}},
      {"entropy", {"none", {}, "CleanRL ppo_continuous_action.py's ent_coef 0"}},
      {"replay", {"none", {}, "on-policy PPO: the current rollout only"}},
  };
  i.check_roles = [](const ParamSet& p, const std::vector<RoleChoice>& roles)
      -> std::optional<RoleMisuse> {
    const std::int64_t n = p.get_int("num_envs"), t = p.get_int("num_steps"),
                       mb = p.get_int("num_minibatches");
    bool lstm = false;
    for (const auto& r : roles) lstm = lstm || (r.role == "torso" && r.type == "lstm");
    if (lstm && n % mb != 0)
      return RoleMisuse{"agent",
                        "agent ppo with torso lstm: num_envs (" + std::to_string(n) +
                            ") must be a multiple of num_minibatches (" + std::to_string(mb) +
                            "): a minibatch is a group of whole env rollouts",
                        p.where("num_minibatches")};
    if (!lstm && (n * t) % mb != 0)
      return RoleMisuse{"agent",
                        "agent ppo: num_envs x num_steps (" + std::to_string(n * t) +
                            ") must be a multiple of num_minibatches (" + std::to_string(mb) + ")",
                        p.where("num_minibatches")};
    return std::nullopt;
  };
  return i;
}

PpoAgent::PpoAgent(const Config& c, const BuildContext& b) : c_(c), b_(b) {}
PpoAgent::~PpoAgent() = default;

void PpoAgent::begin_episode() {
  if (!m_ || !m_->recurrent) return;
  m_->eval_h.setZero();
  m_->eval_c.setZero();
}

int PpoAgent::act(std::span<const float> obs, bool greedy, rng::Generator& g) {
  if (!m_->discrete) throw std::logic_error("ppo: act() on a continuous action space");
  const Vec& logits = m_->eval_outputs(obs);
  if (greedy) return Cat::argmax(logits);
  return Cat::sample(logits, static_cast<float>(m_->tau_at(m_->eval_state())), g);
}

void PpoAgent::act_continuous(std::span<const float> obs, bool greedy, rng::Generator& g,
                              std::span<float> action) {
  Impl& m = *m_;
  if (m.discrete) throw std::logic_error("ppo: act_continuous() on a discrete action space");
  const Vec& mean = m.eval_outputs(obs);
  m.eval_act.resize(m.act_dim);
  if (greedy) {
    m.eval_act = mean;
  } else {
    const float lt = std::log(static_cast<float>(m.tau_at(m.eval_state())));
    m.eval_lse.resize(m.act_dim);
    for (int d = 0; d < m.act_dim; ++d) m.eval_lse[d] = m.log_std[static_cast<std::size_t>(d)] + lt;
    Gau::sample(mean, m.eval_lse, g, m.eval_act);
  }
  for (int d = 0; d < m.act_dim; ++d)
    action[static_cast<std::size_t>(d)] = std::clamp(m.eval_act[d], m.act_low[static_cast<std::size_t>(d)],
                                                     m.act_high[static_cast<std::size_t>(d)]);
}

std::vector<double> PpoAgent::parameters() const {
  std::vector<double> out;
  if (!m_) return out;
  auto add = [&](std::span<const float> s) { out.insert(out.end(), s.begin(), s.end()); };
  if (m_->lstm) add(m_->lstm->params());
  if (m_->lstm_c) add(m_->lstm_c->params());
  if (m_->enc) add(m_->enc->params());
  add(m_->actor->params());
  add(m_->critic->params());
  add(m_->log_std);
  if (m_->temperature) {
    const auto t = m_->temperature->parameters();
    out.insert(out.end(), t.begin(), t.end());
  }
  return out;
}

void PpoAgent::train(TrialContext& ctx) {
  m_ = std::make_unique<Impl>();
  Impl& m = *m_;
  const TrialConfig& cfg = ctx.config();
  const ComponentRegistry& reg = ctx.registry();
  const Budget budget = parse_budget(cfg);
  const std::int64_t per_iter = static_cast<std::int64_t>(c_.num_envs) * c_.num_steps;
  if (budget.env_steps <= 0)
    throw BadInput("agent ppo needs budget.env_steps > 0");
  const std::int64_t n_iter = budget.env_steps / per_iter;
  if (n_iter <= 0)
    throw BadInput("agent ppo: budget.env_steps (" + std::to_string(budget.env_steps) +
                   ") is less than one rollout (num_envs x num_steps = " + std::to_string(per_iter) + ")");

  // Parts (defaults where a role is absent: ppo_clip, gae, no entropy bonus, no replay, no
  // normalisation, tau = 1).
  const int N = c_.num_envs, T = c_.num_steps;
  std::vector<std::unique_ptr<envs::Env>> envs;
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
  if (const auto* r = roles.find<Replay>(); r && r->type == "prioritized") {
    const ParamSet rp = *roles.params<Replay>();
    m.prioritized = true;
    m.alpha = rp.get_double("alpha");
    m.beta0 = rp.get_double("beta0");
    m.prio_eps = rp.get_double("eps");
  }
  if (const auto nc = roles.make_if_present<Normalizer::Config>())
    m.norm = Normalizer(*nc, m.obs_dim, N, m.advantage->gamma());
  const double gamma = m.advantage->gamma();

  // Networks, from the init stream: the LSTM(s) first, then the actor, then the critic.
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
  } networks(m, envs[0]->observation_space(), roles, ctx.stream(Stream::init));
  roles.make<Torso>()->build_with(networks);
  m.log_std.assign(static_cast<std::size_t>(m.act_dim), 0.f);  // CleanRL: zeros
  m.log_std_grad.assign(m.log_std.size(), 0.f);
  // The temperature (none: tau = 1). With a conv torso a per-state temperature (and its world
  // model and uncertainty net) is built on the encoder's features, the state it reads.
  {
    BuildContext tctx = roles.context();
    if (m.enc) tctx.obs_dim = static_cast<int>(m.enc->out());
    m.temperature = roles.make_if_present<Temperature>(tctx);
  }
  for (auto p : m.param_groups())
    m.adams.push_back(std::make_unique<nn::Adam<float>>(
        static_cast<nn::Index>(p.size()), nn::AdamConfig{.lr = c_.lr, .eps = c_.adam_eps}));

  rng::Generator env_rng = ctx.stream(Stream::env);
  rng::Generator explore = ctx.stream(Stream::explore);
  rng::Generator replay_rng = ctx.stream(Stream::replay);
  rng::Generator mb_rng = ctx.stream(Stream::minibatch);
  rng::Generator model_rng = ctx.stream(Stream::model);
  if (m.temperature) m.temperature->init(model_rng);
  std::vector<float> abs_adv_buf;

  TrialLog& log = ctx.log();
  Series& s_ret = log.series("return");
  Series& s_true = log.series("true_return");
  Series& s_len = log.series("length");
  Series& s_ep = log.series("episode");
  // Per episode (x = env steps at its end): how it ended. `finished`: terminated without the
  // -100 crash penalty of BipedalWalker and LunarLander (the walker reached the end of the
  // course); a terminated episode that is not finished fell (or crashed).
  Series& s_term = log.series("terminated");
  Series& s_trunc = log.series("truncated");
  Series& s_fin = log.series("finished");

  // Rollout storage: K rollouts in a ring.
  const int K = m.prioritized ? c_.replay_rollouts : 1;
  std::vector<Rollout> ring(static_cast<std::size_t>(K));
  const int H = m.recurrent ? static_cast<int>(m.lstm->hidden()) : 0;
  for (auto& r : ring) {
    const auto n = static_cast<std::size_t>(T * N);
    r.obs.resize(m.obs_dim, T * N);
    r.next_obs.resize(m.obs_dim, T * N);
    r.env_act.setZero(m.discrete ? m.out_dim : m.act_dim, T * N);
    if (m.discrete) r.act_d.resize(n); else r.act_c.resize(m.act_dim, T * N);
    for (auto* v : {&r.logp, &r.value, &r.reward, &r.tau, &r.adv, &r.ret}) v->resize(n);
    r.done.resize(n);
    r.start.resize(n);
  }

  // Env state.
  Mat cur(m.obs_dim, N);            // normalised current observations
  std::vector<float> raw(static_cast<std::size_t>(m.obs_dim)), tmp(raw.size());
  Mat h = Mat::Zero(H, N), c = Mat::Zero(H, N), hc = Mat::Zero(H, N), cc = Mat::Zero(H, N);
  std::vector<std::uint8_t> next_start(static_cast<std::size_t>(N), 1);
  std::vector<double> ep_ret(static_cast<std::size_t>(N), 0), ep_true(ep_ret), ep_len(ep_ret);
  // For checkpoints: each env's generator at its episode's reset and the actions since, so
  // that a resumed trial rebuilds the env by replaying them (Box2D worlds cannot be saved).
  std::vector<rng::Generator> reset_gen;
  std::vector<std::vector<float>> ep_actions(static_cast<std::size_t>(N)), last_raw(ep_actions);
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
  Mat out(m.out_dim, N), vals(1, N);
  Vec lp(std::max(m.out_dim, 1)), act(std::max(m.act_dim, 1)), lse(std::max(m.act_dim, 1));
  std::vector<float> env_act(static_cast<std::size_t>(m.act_dim));
  Vec th(H), tc2(H);
  std::vector<float> last_v(static_cast<std::size_t>(N));

  // Value of one normalised observation for env e from its current recurrent state (not
  // advanced): the truncation bootstrap and the rollout's last values.
  auto value_of = [&](std::span<const float> obs_n, int e) -> float {
    if (m.enc) {
      const Mat& f = m.enc->forward(nn::ConstMatMap<float>(obs_n.data(), m.obs_dim, 1));
      return m.critic->forward_single(std::span<const float>(f.data(), static_cast<std::size_t>(f.rows())))[0];
    }
    if (!m.recurrent) return m.critic->forward_single(obs_n)[0];
    if (m.shared) {
      th = h.col(e);
      tc2 = c.col(e);
      m.lstm->step_single(obs_n, th, tc2);
    } else {
      th = hc.col(e);
      tc2 = cc.col(e);
      m.lstm_c->step_single(obs_n, th, tc2);
    }
    return m.critic->forward_single(std::span<const float>(th.data(), th.size()))[0];
  };

  SumTree tree(m.prioritized ? static_cast<std::int64_t>(K) * (m.recurrent ? N : T * N) : 1);
  std::int64_t env_steps = 0, episodes = 0, start_iter = 0;
  int slot = 0;
  double best_r50 = -std::numeric_limits<double>::infinity();

  // --- Checkpoints (at iteration boundaries): the trial's whole state, described once. ---
  const std::string ckpt = ctx.checkpoint_path();
  const bool can_ckpt = !ckpt.empty() && (!m.temperature || m.temperature->checkpointable());
  std::int64_t next_iter = 0;  // the iteration a resumed trial starts at
  // The networks and the normaliser: also the best policy's checkpoint.
  nn::CheckpointState net_state;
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
  nn::CheckpointState state;
  state.add("ppo/iter", next_iter);
  state.add("ppo/env_steps", env_steps);
  state.add("ppo/episodes", episodes);
  state.add("ppo/slot", slot);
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
  state.add("h", h);
  state.add("c", c);
  state.add("hc", hc);
  state.add("cc", cc);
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
    Rollout& ro = ring[static_cast<std::size_t>(k)];
    const std::string p = "ring/" + std::to_string(k) + "/";
    state.add([&ro, p](nn::CheckpointWriter& w) { w.add_int(p + "filled", ro.filled ? 1 : 0); },
              [&ro, p](const nn::CheckpointReader& r) { ro.filled = r.read_int(p + "filled") != 0; });
    // K = 1: the next rollout overwrites it before use.
    nn::CheckpointState& kept = state.when([&ro, K] { return ro.filled && K > 1; });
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
    for (const auto& [n, mat] : {std::pair{"h0", &ro.h0}, {"c0", &ro.c0}, {"h0c", &ro.h0c}, {"c0c", &ro.c0c}})
      kept.add(p + n, *mat, H);
  }
  if (m.prioritized)
    state.add(
        [&](nn::CheckpointWriter& w) {
          std::vector<double> leaves(static_cast<std::size_t>(tree.size()));
          for (std::int64_t l = 0; l < tree.size(); ++l) leaves[static_cast<std::size_t>(l)] = tree.get(l);
          w.add("tree", std::span<const double>(leaves));
        },
        [&](const nn::CheckpointReader& r) {
          std::vector<double> leaves(static_cast<std::size_t>(tree.size()));
          r.read("tree", std::span<double>(leaves));
          for (std::int64_t l = 0; l < tree.size(); ++l) tree.set(l, leaves[static_cast<std::size_t>(l)]);
        });
  if (m.temperature)
    state.add([&](nn::CheckpointWriter& w) { w.add("temperature", std::span<const double>(m.temperature->state())); },
              [&](const nn::CheckpointReader& r) {
                std::vector<double> ts(r.size("temperature"));
                r.read("temperature", std::span<double>(ts));
                m.temperature->set_state(ts);
              });
  auto save = [&](std::int64_t iter) {
    next_iter = iter;
    nn::CheckpointWriter w;
    state.save(w);
    ctx.write_checkpoint(w);
  };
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
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t steps0 = env_steps;
  for (std::int64_t iter = start_iter; iter < n_iter; ++iter) {
    // Progress through the budget: env steps, or episodes when they are the budget (whichever
    // is further); the lr anneals linearly over it (CleanRL: over iterations).
    double progress = static_cast<double>(env_steps) / static_cast<double>(budget.env_steps);
    if (c_.max_episodes > 0)
      progress = std::max(progress, static_cast<double>(episodes) / static_cast<double>(c_.max_episodes));
    const double frac = c_.max_episodes > 0
                            ? 1.0 - std::min(progress, 1.0)
                            : 1.0 - static_cast<double>(iter) / static_cast<double>(n_iter);
    const double lr = c_.anneal_lr ? frac * c_.lr : c_.lr;
    if (m.temperature) m.temperature->set_progress(progress);
    Rollout& ro = ring[static_cast<std::size_t>(slot)];
    if (m.recurrent) {
      ro.h0 = h;
      ro.c0 = c;
      if (!m.shared) {
        ro.h0c = hc;
        ro.c0c = cc;
      }
    }
    // --- Rollout. ---
    for (int t = 0; t < T; ++t) {
      if (m.recurrent) {
        for (int e = 0; e < N; ++e) {
          if (next_start[static_cast<std::size_t>(e)]) {
            h.col(e).setZero();
            c.col(e).setZero();
            hc.col(e).setZero();
            cc.col(e).setZero();
          }
          const std::span<const float> o(cur.col(e).data(), static_cast<std::size_t>(m.obs_dim));
          m.lstm->step_single(o, h.col(e), c.col(e));
          if (!m.shared) m.lstm_c->step_single(o, hc.col(e), cc.col(e));
        }
        m.actor->infer(h.data(), N, out.data());
        m.critic->infer(m.shared ? h.data() : hc.data(), N, vals.data());
      } else if (m.enc) {
        const Mat& f = m.enc->forward(cur);
        m.actor->infer(f.data(), N, out.data());
        m.critic->infer(f.data(), N, vals.data());
        if (m.temperature && m.temperature->per_state()) m.lat = f;  // F x N, this step's latents
      } else {
        m.actor->infer(cur.data(), N, out.data());
        m.critic->infer(cur.data(), N, vals.data());
      }
      for (int e = 0; e < N; ++e) {
        const std::size_t i = static_cast<std::size_t>(t * N + e);
        const std::size_t ue = static_cast<std::size_t>(e);
        const std::span<const float> o =
            m.enc && m.temperature && m.temperature->per_state()
                ? std::span<const float>(m.lat.col(e).data(), static_cast<std::size_t>(m.lat.rows()))
                : std::span<const float>(cur.col(e).data(), static_cast<std::size_t>(m.obs_dim));
        const double tau = m.tau_at(o);
        const float ftau = static_cast<float>(tau);
        ro.obs.col(static_cast<Eigen::Index>(i)) = cur.col(e);
        ro.start[i] = next_start[ue];
        ro.value[i] = vals(0, e);
        ro.tau[i] = ftau;
        envs::Env& env = *envs[ue];
        envs::StepResult r;
        if (m.discrete) {
          const int a = Cat::sample(out.col(e), ftau, explore);
          Cat::log_probs(out.col(e), ftau, lp);
          ro.act_d[i] = a;
          ro.logp[i] = lp[a];
          ro.env_act.col(static_cast<Eigen::Index>(i)).setZero();
          ro.env_act(a, static_cast<Eigen::Index>(i)) = 1.f;
          ep_actions[ue].push_back(static_cast<float>(a));
          r = env.step(a, raw);
        } else {
          const float lt = std::log(ftau);
          for (int d = 0; d < m.act_dim; ++d) lse[d] = m.log_std[static_cast<std::size_t>(d)] + lt;
          Gau::sample(out.col(e), lse, explore, act);
          ro.act_c.col(static_cast<Eigen::Index>(i)) = act;
          float lpv = 0;
          Gau::log_prob(out.col(e), lse, act, std::span<float>(&lpv, 1));
          ro.logp[i] = lpv;
          for (int d = 0; d < m.act_dim; ++d) {
            const auto ud = static_cast<std::size_t>(d);
            env_act[ud] = std::clamp(act[d], m.act_low[ud], m.act_high[ud]);  // ClipAction
          }
          for (int d = 0; d < m.act_dim; ++d)
            ro.env_act(d, static_cast<Eigen::Index>(i)) = env_act[static_cast<std::size_t>(d)];
          ep_actions[ue].insert(ep_actions[ue].end(), env_act.begin(), env_act.end());
          r = env.step(std::span<const float>(env_act), raw);
        }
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
        if (r.truncated && !r.terminated && c_.bootstrap_truncation)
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
        ctx.on_env_steps(env_steps, *this);
      }
    }
    // --- Advantages and signals. ---
    for (int e = 0; e < N; ++e) {
      if (m.recurrent && next_start[static_cast<std::size_t>(e)]) {
        // The next observation begins an episode: its value comes from a zero state.
        h.col(e).setZero();
        c.col(e).setZero();
        hc.col(e).setZero();
        cc.col(e).setZero();
      }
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
    // A learning temperature sees the rollout (erts_per_state trains its models on it).
    if (m.temperature) {
      abs_adv_buf.resize(n);
      for (std::size_t i = 0; i < n; ++i) abs_adv_buf[i] = std::abs(ro.adv[i]);
      RolloutTransitions tr;
      tr.steps = T;
      tr.envs = N;
      tr.obs_dim = m.obs_dim;
      tr.act_dim = static_cast<int>(ro.env_act.rows());
      tr.obs = std::span<const float>(ro.obs.data(), static_cast<std::size_t>(ro.obs.size()));
      tr.next_obs = std::span<const float>(ro.next_obs.data(), static_cast<std::size_t>(ro.next_obs.size()));
      if (m.enc && m.temperature->per_state()) {
        // The latents of s_t and s_{t+1} under the encoder that acted (no update in between).
        m.encode(ro.obs, m.lat);
        m.encode(ro.next_obs, m.next_lat);
        tr.obs_dim = static_cast<int>(m.lat.rows());
        tr.obs = std::span<const float>(m.lat.data(), static_cast<std::size_t>(m.lat.size()));
        tr.next_obs = std::span<const float>(m.next_lat.data(), static_cast<std::size_t>(m.next_lat.size()));
      }
      tr.actions = std::span<const float>(ro.env_act.data(), static_cast<std::size_t>(ro.env_act.size()));
      tr.done = ro.done;
      tr.abs_advantage = abs_adv_buf;
      m.temperature->observe_rollout(tr, model_rng);
    }
    const double explained = var_ret == 0 ? std::numeric_limits<double>::quiet_NaN() : 1.0 - var_res / var_ret;
    check_finite(abs_adv, "advantage", iter);

    // --- Priorities of the new rollout's units. ---
    const int units_per = m.recurrent ? N : T * N;
    if (m.prioritized) {
      for (int u = 0; u < units_per; ++u) {
        double a = 0;
        if (m.recurrent) {
          for (int t = 0; t < T; ++t) a += std::abs(ro.adv[static_cast<std::size_t>(t * N + u)]);
          a /= T;
        } else {
          a = std::abs(ro.adv[static_cast<std::size_t>(u)]);
        }
        tree.set(static_cast<std::int64_t>(slot) * units_per + u, std::pow(a + m.prio_eps, m.alpha));
      }
    }

    // --- Update. ---
    const auto t_update = std::chrono::steady_clock::now();
    const int epochs = m.objective->epochs().value_or(c_.update_epochs);
    const int units_mb = units_per / c_.num_minibatches;
    const double beta = m.beta0 + (1.0 - m.beta0) * std::clamp(progress, 0.0, 1.0);
    int filled = 0;
    for (const auto& r : ring) filled += r.filled ? 1 : 0;
    std::vector<std::pair<int, int>> order(static_cast<std::size_t>(units_per));  // (slot, unit)
    std::vector<std::pair<int, int>> mb_units;
    std::vector<float> unit_w;
    Impl::Stats st;
    int epochs_run = 0;
    for (int epoch = 0; epoch < epochs; ++epoch) {
      ++epochs_run;
      if (!m.prioritized) {
        for (int u = 0; u < units_per; ++u) order[static_cast<std::size_t>(u)] = {slot, u};
        rng::shuffle(std::span(order), mb_rng);
      }
      for (int b = 0; b < c_.num_minibatches; ++b) {
        mb_units.clear();
        unit_w.clear();
        if (m.prioritized) {
          double wmax = 0;
          for (int k = 0; k < units_mb; ++k) {
            const std::int64_t leaf = tree.find(replay_rng.random() * tree.total());
            const double p = tree.get(leaf) / tree.total();
            const double w = std::pow(static_cast<double>(filled * units_per) * p, -beta);
            wmax = std::max(wmax, w);
            mb_units.push_back({static_cast<int>(leaf / units_per), static_cast<int>(leaf % units_per)});
            unit_w.push_back(static_cast<float>(w));
          }
          for (float& w : unit_w) w = static_cast<float>(w / wmax);
        } else {
          for (int k = 0; k < units_mb; ++k) {
            mb_units.push_back(order[static_cast<std::size_t>(b * units_mb + k)]);
            unit_w.push_back(1.f);
          }
        }
        // Gather. mlp: one column per sample unit; lstm: time-major, column t * E + j.
        const int E = static_cast<int>(mb_units.size());
        const int msz = m.recurrent ? E * T : E;
        const auto M = static_cast<std::size_t>(msz);
        m.mb_obs.resize(m.obs_dim, msz);
        if (m.discrete) m.mb_act_d.resize(M); else m.mb_act_c.resize(m.act_dim, msz);
        for (auto* v : {&m.mb_logp_old, &m.mb_adv, &m.mb_ret, &m.mb_vold, &m.mb_tau, &m.mb_w}) v->resize(M);
        m.mb_resets.resize(M);
        for (int col = 0; col < msz; ++col) {
          const int j = m.recurrent ? col % E : col;
          const int t = m.recurrent ? col / E : 0;
          const Rollout& src = ring[static_cast<std::size_t>(mb_units[static_cast<std::size_t>(j)].first)];
          const int unit = mb_units[static_cast<std::size_t>(j)].second;
          const std::size_t i = static_cast<std::size_t>(m.recurrent ? t * N + unit : unit);
          const auto uc = static_cast<std::size_t>(col);
          m.mb_obs.col(col) = src.obs.col(static_cast<Eigen::Index>(i));
          if (m.discrete) m.mb_act_d[uc] = src.act_d[i]; else m.mb_act_c.col(col) = src.act_c.col(static_cast<Eigen::Index>(i));
          m.mb_logp_old[uc] = src.logp[i];
          m.mb_adv[uc] = src.adv[i];
          m.mb_ret[uc] = src.ret[i];
          m.mb_vold[uc] = src.value[i];
          m.mb_tau[uc] = src.tau[i];
          m.mb_w[uc] = unit_w[static_cast<std::size_t>(j)];
          m.mb_resets[uc] = src.start[i];
        }
        m.zero_grad();
        if (m.recurrent) {
          m.h0.resize(H, E);
          m.c0.resize(H, E);
          m.h0c.resize(H, E);
          m.c0c.resize(H, E);
          for (int j = 0; j < E; ++j) {
            const Rollout& src = ring[static_cast<std::size_t>(mb_units[static_cast<std::size_t>(j)].first)];
            const int u = mb_units[static_cast<std::size_t>(j)].second;
            m.h0.col(j) = src.h0.col(u);
            m.c0.col(j) = src.c0.col(u);
            if (!m.shared) {
              m.h0c.col(j) = src.h0c.col(u);
              m.c0c.col(j) = src.c0c.col(u);
            }
          }
          const Mat& hs = m.lstm->forward(m.mb_obs, E, m.h0, m.c0, m.mb_resets);
          const Mat& o = m.actor->forward(hs);
          const Mat& v = m.shared ? m.critic->forward(hs)
                                  : m.critic->forward(m.lstm_c->forward(m.mb_obs, E, m.h0c, m.c0c, m.mb_resets));
          m.loss_grads(o, v, c_.vf_coef, c_.norm_adv, st);
          m.actor->backward(m.dout, &m.dhs_a);
          m.critic->backward(m.dv, &m.dhs_c);
          if (m.shared) {
            m.dhs_a += m.dhs_c;
            m.lstm->backward(m.dhs_a);
          } else {
            m.lstm->backward(m.dhs_a);
            m.lstm_c->backward(m.dhs_c);
          }
        } else if (m.enc) {
          const Mat& f = m.enc->forward(m.mb_obs);
          const Mat& o = m.actor->forward(f);
          const Mat& v = m.critic->forward(f);
          m.loss_grads(o, v, c_.vf_coef, c_.norm_adv, st);
          m.actor->backward(m.dout, &m.dfeat_a);
          m.critic->backward(m.dv, &m.dfeat_c);
          m.dfeat_a += m.dfeat_c;
          m.enc->backward(m.dfeat_a);
        } else {
          const Mat& o = m.actor->forward(m.mb_obs);
          const Mat& v = m.critic->forward(m.mb_obs);
          m.loss_grads(o, v, c_.vf_coef, c_.norm_adv, st);
          m.actor->backward(m.dout);
          m.critic->backward(m.dv);
        }
        st.grad_norm += m.clip_and_step(c_.max_grad_norm, lr);
        st.updates += 1;
      }
      // CleanRL's target_kl: the epochs stop once the last minibatch's approx_kl exceeds it.
      if (c_.target_kl > 0 && st.mb_n > 0 && st.mb_kl / st.mb_n > c_.target_kl) break;
    }
    // The policy update's wall time (kept out of the digest by its wall_ prefix): the per-state
    // cost split (bench/per_state_cost_bench.cpp) against a learning temperature's own wall_
    // curves.
    const double wall_update =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_update).count();
    check_finite(st.pg + st.vl, "loss", iter);
    const double x = static_cast<double>(env_steps);
    const double cnt = std::max(st.n, 1.0);
    log.series("approx_kl").add(x, st.kl / cnt);
    if (c_.target_kl > 0) log.series("update_epochs_run").add(x, epochs_run);
    log.series("clip_frac").add(x, st.clip / cnt);
    log.series("entropy").add(x, st.ent / cnt);
    log.series("policy_loss").add(x, st.pg / cnt);
    log.series("value_loss").add(x, st.vl / cnt);
    log.series("grad_norm").add(x, st.grad_norm / std::max(st.updates, 1.0));
    if (std::isfinite(explained)) log.series("explained_variance").add(x, explained);
    log.series("lr").add(x, lr);
    const double tau_mean = tau_sum / dn;
    log.series("tau").add(x, tau_mean);
    log.series("tau_std").add(x, std::sqrt(std::max(0.0, tau_sq / dn - tau_mean * tau_mean)));
    log.series("td_error").add(x, abs_td);
    log.series("mean_abs_adv").add(x, abs_adv);
    if (m.temperature) {
      m.temperature->observe(Signals{.td_error = abs_td, .mean_abs_advantage = abs_adv});
      if (m.temperature->driven_by()) log.series("signal").add(x, m.temperature->signal());
    }
    if (m.temperature) m.temperature->log(log, x);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log.series("sps").add(x, wall > 0 ? static_cast<double>(env_steps - steps0) / wall : 0.0);
    log.series("wall_policy_update_s").add(x, wall_update);
    slot = (slot + 1) % K;
    // The best policy by rolling-50 training return, and the latest state when one is due.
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
    if (c_.max_episodes > 0 && episodes >= c_.max_episodes) break;
    if (can_ckpt && iter + 1 < n_iter && ctx.checkpoint_due()) save(iter + 1);
  }
  for (double p : parameters())
    if (!std::isfinite(p)) throw TrialFailure("ppo: non-finite parameter after training");
}

void register_ppo(ComponentRegistry& reg) {
  reg.add<Agent>(PpoAgent::info(), [](const ParamSet& p, const BuildContext& b) {
    return std::make_unique<PpoAgent>(PpoAgent::Config::from(p), b);
  });
}

}  // namespace erts
