#include "components/torso/mlp_shared_torso.hpp"

#include "components/nn/kernels.hpp"
#include "core/config_fields.hpp"

namespace erts {

namespace {
const std::vector<Param<MlpSharedTorso::Config>>& params() {
  static const std::vector<Param<MlpSharedTorso::Config>> p = {
      param(&MlpSharedTorso::Config::width, "width",
            "units per hidden layer of the shared trunk; default: SB3 net_arch [64, 64]")
          .at_least(1),
      param(&MlpSharedTorso::Config::depth, "depth",
            "hidden layers of the shared trunk; default: SB3 net_arch [64, 64]")
          .at_least(1),
      choice(&MlpSharedTorso::Config::activation, "activation", nn::activation_choices(),
             "hidden activation; default tanh (CleanRL ppo.py's actor and critic)")};
  return p;
}
}  // namespace

MlpSharedTorso::Config MlpSharedTorso::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo MlpSharedTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "mlp_shared";
  i.doc = "one MLP trunk shared by the agent's heads, a linear layer each (ppo: one network for "
          "actor and critic, SB3's share_features_extractor; Andrychowicz et al. 2021)";
  i.schema = schema_of(params());
  i.provides = [](const ParamSet&) { return std::vector<std::string>{std::string(kFeedForwardTorso)}; };
  return i;
}

std::unique_ptr<FeedForwardNet> MlpSharedTorso::feedforward(const NetRequest& request,
                                                            rng::Generator& init) const {
  int in = 1;
  for (int d : request.obs_shape) in *= d;
  // The trunk's output layer is its last hidden layer: gain sqrt(2) as the others.
  const nn::MLPConfig t{.in = in, .out = config.width, .width = config.width,
                        .depth = config.depth - 1, .activation = config.activation,
                        .output_gain = 1.4142135623730951};
  nn::MLP<float> trunk(t, init);
  std::vector<nn::MLP<float>> heads;
  heads.reserve(request.heads.size());
  for (const NetRequest::Head& h : request.heads)
    heads.emplace_back(nn::MLPConfig{.in = config.width, .out = h.out, .width = 0, .depth = 0,
                                     .output_gain = h.gain},
                       init);
  return std::make_unique<MlpSharedNet>(std::move(trunk), std::move(heads), config.activation);
}

template <class M>
void MlpSharedNet::activate(M& m) const {
  if (act_ == nn::Activation::tanh)
    nn::kernel::tanh(m.size(), m.data());
  else
    m = m.cwiseMax(0.0f);
}

void MlpSharedNet::forward(const nn::MatIn<float>& x) {
  features_ = trunk_.forward(x);
  activate(features_);
  outs_.clear();
  for (auto& h : heads_) outs_.push_back(&h.forward(features_));
}

void MlpSharedNet::backward(std::span<const Mat* const> d) {
  bool first = true;
  for (std::size_t k = 0; k < heads_.size() && k < d.size(); ++k) {
    if (!d[k]) continue;
    heads_[k].backward(*d[k], first ? &dfeat_ : &dfeat_k_);
    if (!first) dfeat_ += dfeat_k_;
    first = false;
  }
  if (first) return;
  // Through the trunk's last activation: tanh' = 1 - a^2, relu' = [a > 0].
  if (act_ == nn::Activation::tanh)
    dfeat_.array() *= 1.0f - features_.array().square();
  else
    nn::kernel::relu_backward(dfeat_.size(), dfeat_.data(), features_.data());
  trunk_.backward(dfeat_);
}

void MlpSharedNet::infer(const float* x, nn::Index n, std::span<float* const> outs) {
  infer_features_.resize(trunk_.out(), n);
  trunk_.infer(x, n, infer_features_.data());
  activate(infer_features_);
  for (std::size_t k = 0; k < heads_.size() && k < outs.size(); ++k)
    if (outs[k]) heads_[k].infer(infer_features_.data(), n, outs[k]);
}

const MlpSharedNet::Vec& MlpSharedNet::single(int head, std::span<const float> x) {
  single_features_ = trunk_.forward_single(x);
  activate(single_features_);
  return heads_[static_cast<std::size_t>(head)].forward_single(
      std::span<const float>(single_features_.data(), static_cast<std::size_t>(single_features_.size())));
}

std::vector<std::span<float>> MlpSharedNet::groups(bool grads) {
  std::vector<std::span<float>> g;
  for (auto& h : heads_) g.push_back(grads ? h.grads() : h.params());
  g.push_back(grads ? trunk_.grads() : trunk_.params());
  return g;
}

std::vector<std::span<const float>> MlpSharedNet::drawn() const {
  std::vector<std::span<const float>> p = {trunk_.params()};
  for (const auto& h : heads_) p.push_back(h.params());
  return p;
}

void MlpSharedNet::zero_grad() {
  trunk_.zero_grad();
  for (auto& h : heads_) h.zero_grad();
}

void MlpSharedNet::copy_from(const FeedForwardNet& src) {
  const MlpSharedNet& s = same_torso<MlpSharedNet>(src);
  trunk_.copy_params_from(s.trunk_);
  for (std::size_t k = 0; k < heads_.size(); ++k) heads_[k].copy_params_from(s.heads_[k]);
}

void MlpSharedNet::polyak_from(const FeedForwardNet& src, double rho) {
  const MlpSharedNet& s = same_torso<MlpSharedNet>(src);
  trunk_.polyak_update(s.trunk_, rho);
  for (std::size_t k = 0; k < heads_.size(); ++k) heads_[k].polyak_update(s.heads_[k], rho);
}

}  // namespace erts
