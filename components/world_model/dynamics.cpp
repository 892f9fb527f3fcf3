#include "components/world_model/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/config_fields.hpp"

namespace erts {

namespace {
constexpr double kPrioEps = 1e-3;  // added to a priority so that no transition starves

using Config = DynamicsModel::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::width, "width", "units per hidden layer").at_least(1),
      param(&Config::depth, "depth", "hidden layers (0: one affine map)").at_least(0),
      choice(&Config::activation, "activation", nn::activation_choices(), "hidden activation"),
      param(&Config::lr, "lr", "Adam learning rate (Adam's default)").above(0.0),
      param(&Config::epochs, "epochs", "samples drawn per rollout, in rollout sizes").at_least(1),
      param(&Config::batch_size, "batch_size", "transitions per Adam step").at_least(1),
      param(&Config::horizon, "horizon", "H: steps of the chained error (the paper, Sec. 6)")
          .at_least(1),
      param(&Config::prioritized, "prioritized",
            "sample training transitions proportional to the model's own last error "
            "(independent of the policy's replay role)"),
      param(&Config::rollouts, "rollouts", "rollouts of transitions kept for training").at_least(1),
  };
  return p;
}
}  // namespace

Config DynamicsModel::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo DynamicsModel::info() {
  ComponentInfo i;
  i.role = "world_model";
  i.name = "dynamics";
  i.doc = "MLP predicting s' - s from (s, a), trained each rollout on the last `rollouts` "
          "rollouts; its signal is the H-step chained prediction error (mean over the chain of "
          "the RMS over state dims, in the policy's observation units)";
  i.schema = schema_of(params());
  i.provides = [](const ParamSet&) { return std::vector<std::string>{"world_model"}; };
  return i;
}

DynamicsModel::DynamicsModel(const Config& c, int obs_dim, int act_dim)
    : c_(c),
      d_(obs_dim),
      a_(act_dim),
      mlp_({.in = obs_dim + act_dim, .out = obs_dim, .width = c.width, .depth = c.depth,
            .activation = c.activation},
           {.lr = c.lr}) {
  if (obs_dim <= 0 || act_dim <= 0)
    throw std::invalid_argument("world_model dynamics: obs_dim and act_dim must be positive");
}

void DynamicsModel::init(rng::Generator& g) { mlp_.init(g); }

double DynamicsModel::train(const RolloutTransitions& r, rng::Generator& g) {
  if (r.obs_dim != d_ || r.act_dim != a_)
    throw std::invalid_argument("world_model dynamics: transition sizes differ from the model's");
  const std::int64_t n = static_cast<std::int64_t>(r.steps) * r.envs;
  if (cap_ == 0) {
    cap_ = n * c_.rollouts;
    // Zeros until the ring fills: a checkpoint holds the whole ring, and the same run's
    // checkpoint is then the same bytes.
    x_.setZero(d_ + a_, cap_);
    y_.setZero(d_, cap_);
    if (c_.prioritized) tree_.emplace(cap_);
  }
  // The new transitions join the ring.
  last_start_ = next_;
  last_n_ = n;
  for (std::int64_t k = 0; k < n; ++k) {
    const auto col = static_cast<nn::Index>(next_);
    const std::size_t u = static_cast<std::size_t>(k);
    for (int i = 0; i < d_; ++i) {
      const float s = r.obs[u * static_cast<std::size_t>(d_) + static_cast<std::size_t>(i)];
      x_(i, col) = s;
      y_(i, col) = r.next_obs[u * static_cast<std::size_t>(d_) + static_cast<std::size_t>(i)] - s;
    }
    for (int i = 0; i < a_; ++i)
      x_(d_ + i, col) = r.actions[u * static_cast<std::size_t>(a_) + static_cast<std::size_t>(i)];
    if (tree_) tree_->set(next_, max_prio_);
    next_ = (next_ + 1) % cap_;
    size_ = std::min(size_ + 1, cap_);
  }
  // Minibatches: prioritized draws, or shuffled passes over the ring.
  nn::ShuffledPasses passes;
  auto next = [&]() -> std::int64_t {
    if (tree_) return tree_->find(g.random() * tree_->total());
    return passes.next(size_, g);
  };
  auto loss = [&](const nn::Matrix<float>& pred, std::span<const std::int64_t> cols,
                  nn::Matrix<float>& grad) {
    by_.resize(d_, pred.cols());
    for (nn::Index j = 0; j < pred.cols(); ++j)
      by_.col(j) = y_.col(static_cast<nn::Index>(cols[static_cast<std::size_t>(j)]));
    const double l = mse(pred, by_, &grad);
    if (tree_) {
      for (nn::Index j = 0; j < pred.cols(); ++j) {
        const double rms = std::sqrt((pred.col(j) - by_.col(j)).cast<double>().squaredNorm() / d_);
        const double p = rms + kPrioEps;
        tree_->set(cols[static_cast<std::size_t>(j)], p);
        max_prio_ = std::max(max_prio_, p);
      }
    }
    return l;
  };
  return mlp_.fit_drawn(x_, n * c_.epochs, c_.batch_size, next, loss);
}

void DynamicsModel::chained_errors(const RolloutTransitions& r, std::vector<float>& out) {
  const int T = r.steps, N = r.envs, H = c_.horizon;
  const std::size_t n = static_cast<std::size_t>(T) * static_cast<std::size_t>(N);
  const std::size_t d = static_cast<std::size_t>(d_), a = static_cast<std::size_t>(a_);
  out.assign(n, 0.f);
  std::vector<double> sum(n, 0.0);
  std::vector<int> len(n, 0);
  // Active chains: the column c = t * N + e each started at; all start at k = 0.
  std::vector<std::size_t> active(n);
  for (std::size_t c = 0; c < n; ++c) active[c] = c;
  s_.assign(r.obs.begin(), r.obs.begin() + static_cast<std::ptrdiff_t>(n * d));  // s^_0 = s_t
  const bool own = last_start_ >= 0 && last_n_ == static_cast<std::int64_t>(n) && tree_;
  for (int k = 0; k < H && !active.empty(); ++k) {
    const std::size_t m = active.size();
    in_.resize(m * (d + a));
    pred_.resize(m * d);
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t c = active[j];
      const std::size_t at = c + static_cast<std::size_t>(k) * static_cast<std::size_t>(N);
      std::copy_n(&s_[c * d], d, &in_[j * (d + a)]);
      std::copy_n(&r.actions[at * a], a, &in_[j * (d + a) + d]);
    }
    net().infer(in_.data(), static_cast<nn::Index>(m), pred_.data());
    std::size_t kept = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t c = active[j];
      const std::size_t at = c + static_cast<std::size_t>(k) * static_cast<std::size_t>(N);
      double sq = 0;
      for (std::size_t i = 0; i < d; ++i) {
        float& s = s_[c * d + i];
        s = s + pred_[j * d + i];
        const double e = static_cast<double>(s) - static_cast<double>(r.next_obs[at * d + i]);
        sq += e * e;
      }
      const double rms = std::sqrt(sq / static_cast<double>(d));
      sum[c] += rms;
      len[c] += 1;
      if (k == 0 && own) {
        // The one-step error of this rollout's transition: its priority in the ring.
        const double p = rms + kPrioEps;
        tree_->set((last_start_ + static_cast<std::int64_t>(c)) % cap_, p);
        max_prio_ = std::max(max_prio_, p);
      }
      // The chain goes on while the episode does and the rollout has a next step.
      const bool next_in_rollout = at + static_cast<std::size_t>(N) < n;
      if (!r.done[at] && next_in_rollout) active[kept++] = c;
    }
    active.resize(kept);
  }
  for (std::size_t c = 0; c < n; ++c) out[c] = static_cast<float>(sum[c] / len[c]);
}

void register_world_models(ComponentRegistry& reg) {
  reg.add<DynamicsModel>(DynamicsModel::info(), [](const ParamSet& p, const BuildContext& ctx) {
    const int act = ctx.n_actions > 0 ? ctx.n_actions : ctx.action_dim;
    return std::make_unique<DynamicsModel>(DynamicsModel::Config::from(p), ctx.obs_dim, act);
  });
}

void DynamicsModel::save(nn::FlatWriter& w) const {
  mlp_.save(w);
  for (const std::int64_t v : {cap_, size_, next_, last_start_, last_n_}) w.put_scalar(static_cast<double>(v));
  w.put_scalar(max_prio_);
  w.put(std::span<const float>(x_.data(), static_cast<std::size_t>(x_.size())));
  w.put(std::span<const float>(y_.data(), static_cast<std::size_t>(y_.size())));
  std::vector<double> leaves;
  if (tree_)
    for (std::int64_t l = 0; l < tree_->size(); ++l) leaves.push_back(tree_->get(l));
  w.put(std::span<const double>(leaves));
}

void DynamicsModel::load(nn::FlatReader& r) {
  mlp_.load(r);
  for (std::int64_t* v : {&cap_, &size_, &next_, &last_start_, &last_n_}) *v = r.get_int();
  max_prio_ = r.get_scalar();
  // The ring is sized by the first rollout it saw (train()): size it as saved.
  x_.resize(d_ + a_, cap_);
  y_.resize(d_, cap_);
  tree_.reset();
  if (c_.prioritized && cap_ > 0) tree_.emplace(cap_);
  r.get(std::span<float>(x_.data(), static_cast<std::size_t>(x_.size())));
  r.get(std::span<float>(y_.data(), static_cast<std::size_t>(y_.size())));
  std::vector<double> leaves;
  r.get_vector(leaves);
  if (tree_) {
    if (static_cast<std::int64_t>(leaves.size()) != tree_->size())
      throw std::invalid_argument("checkpoint state: the world model's priorities have another size");
    for (std::int64_t l = 0; l < tree_->size(); ++l) tree_->set(l, leaves[static_cast<std::size_t>(l)]);
  }
}

}  // namespace erts
