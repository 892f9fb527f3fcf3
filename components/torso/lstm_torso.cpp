// Torso lstm's parameters and registry entry (components/torso/lstm_torso.hpp).
#include "components/torso/lstm_torso.hpp"

#include <memory>

#include "core/config_fields.hpp"

namespace erts {

namespace {
const std::vector<Param<LstmTorso::Config>>& lstm_torso_params() {
  static const std::vector<Param<LstmTorso::Config>> p = {
      param(&LstmTorso::Config::hidden, "hidden",
            "LSTM units; default: CleanRL ppo_atari_lstm.py (128)")
          .at_least(1),
      param(&LstmTorso::Config::bptt, "bptt",
            "truncated BPTT length in steps (0: the whole rollout, as CleanRL)")
          .at_least(0),
      param(&LstmTorso::Config::shared_critic, "shared_critic",
            "actor and critic share the LSTM (CleanRL); false gives the critic its own"),
  };
  return p;
}
}  // namespace

LstmTorso::Config LstmTorso::Config::from(const ParamSet& p) {
  return config_of(lstm_torso_params(), p);
}

ComponentInfo LstmTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "lstm";
  i.doc = "one LSTM layer (recurrent PPO as CleanRL's ppo_atari_lstm.py); linear heads on top";
  i.schema = schema_of(lstm_torso_params());
  i.provides = [](const ParamSet&) { return std::vector<std::string>{std::string(kRecurrentTorso)}; };
  return i;
}

LstmTorso::LstmTorso() = default;

std::unique_ptr<RecurrentNet> LstmTorso::recurrent(const NetRequest& request,
                                                   rng::Generator& init) const {
  const int in = request.obs_size();
  nn::LSTM<float> lstm(network(in), init);
  std::optional<nn::LSTM<float>> own;
  if (!config.shared_critic && request.heads.size() >= 2) own.emplace(network(in), init);
  LinearHeads heads(config.hidden, request.heads, init);
  return std::make_unique<LstmNet>(std::move(lstm), std::move(own), std::move(heads));
}

std::vector<std::string> LstmNet::state_names() const {
  if (own_) return {"h", "c", "hc", "cc"};
  return {"h", "c"};
}

void LstmNet::step(const Mat& x, State& s, std::span<const std::uint8_t> reset,
                   std::span<float* const> outs) {
  const nn::Index n = x.cols();
  for (nn::Index e = 0; e < n; ++e)
    if (reset[static_cast<std::size_t>(e)]) RecurrentNet::reset(s, e);
  // every env's step at once: each column is what step_single gives it alone
  lstm_.step_batch(x.data(), n, s[0].data(), s[1].data());
  if (own_) own_->step_batch(x.data(), n, s[2].data(), s[3].data());
  for (std::size_t k = 0; k < heads_.size() && k < outs.size(); ++k)
    if (outs[k]) heads_[k].infer((own(k) ? s[2] : s[0]).data(), n, outs[k]);
}

const LstmNet::Vec& LstmNet::peek(std::span<const float> x, const State& s, nn::Index e, int head) {
  const std::size_t k = static_cast<std::size_t>(head);
  const std::size_t p = own(k) ? 2 : 0;
  th_ = s[p].col(e);
  tc_ = s[p + 1].col(e);
  (own(k) ? *own_ : lstm_).step_single(x, th_, tc_);
  return heads_[k].forward_single(std::span<const float>(th_.data(), static_cast<std::size_t>(th_.size())));
}

// Advances only the LSTM head k reads (ppo evaluates the policy, head 0, alone).
const LstmNet::Vec& LstmNet::step_single(std::span<const float> x, State& s, int head) {
  const std::size_t k = static_cast<std::size_t>(head);
  const std::size_t p = own(k) ? 2 : 0;
  (own(k) ? *own_ : lstm_).step_single(x, s[p].col(0), s[p + 1].col(0));
  return heads_[k].forward_single(std::span<const float>(s[p].data(), static_cast<std::size_t>(s[p].rows())));
}

void LstmNet::forward(const Mat& x, nn::Index sequences, const State& s0,
                      std::span<const std::uint8_t> resets) {
  const Mat& hs = lstm_.forward(x, sequences, s0[0], s0[1], resets);
  const Mat* hs_own = own_ ? &own_->forward(x, sequences, s0[2], s0[3], resets) : nullptr;
  outs_.clear();
  for (std::size_t k = 0; k < heads_.size(); ++k) outs_.push_back(&heads_[k].forward(own(k) ? *hs_own : hs));
}

// The heads on the shared LSTM get their dL/dh summed (in head order) into its backward pass.
void LstmNet::backward(std::span<const Mat* const> d) {
  bool first = true;
  for (std::size_t k = 0; k < heads_.size() && k < d.size(); ++k) {
    if (!d[k]) continue;
    if (own(k)) {
      heads_[k].backward(*d[k], &dh_own_);
      own_->backward(dh_own_);
      continue;
    }
    heads_[k].backward(*d[k], first ? &dh_ : &dhk_);
    if (!first) dh_ += dhk_;
    first = false;
  }
  if (!first) lstm_.backward(dh_);
}

std::vector<std::span<float>> LstmNet::groups(bool grads) {
  std::vector<std::span<float>> g;
  heads_.append(g, grads);
  g.push_back(grads ? lstm_.grads() : lstm_.params());
  if (own_) g.push_back(grads ? own_->grads() : own_->params());
  return g;
}

std::vector<std::span<const float>> LstmNet::drawn() const {
  std::vector<std::span<const float>> p = {lstm_.params()};
  if (own_) p.push_back(own_->params());
  heads_.append(p);
  return p;
}

void LstmNet::zero_grad() {
  lstm_.zero_grad();
  if (own_) own_->zero_grad();
  heads_.zero_grad();
}

}  // namespace erts
