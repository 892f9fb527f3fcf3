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
  // The trunk's output layer is its last hidden layer: gain sqrt(2) as the others.
  const nn::MLPConfig t{.in = request.obs_size(), .out = config.width, .width = config.width,
                        .depth = config.depth - 1, .activation = config.activation,
                        .output_gain = 1.4142135623730951};
  nn::MLP<float> trunk(t, init);
  LinearHeads heads(config.width, request.heads, init);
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
  heads_.forward(features_, outs_);
}

void MlpSharedNet::backward(std::span<const Mat* const> d) {
  if (!heads_.backward(d, dfeat_)) return;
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
  heads_.infer(infer_features_.data(), n, outs);
}

const MlpSharedNet::Vec& MlpSharedNet::single(int head, std::span<const float> x) {
  single_features_ = trunk_.forward_single(x);
  activate(single_features_);
  return heads_[static_cast<std::size_t>(head)].forward_single(
      std::span<const float>(single_features_.data(), static_cast<std::size_t>(single_features_.size())));
}

std::vector<std::span<float>> MlpSharedNet::groups(bool grads) {
  std::vector<std::span<float>> g;
  heads_.append(g, grads);
  g.push_back(grads ? trunk_.grads() : trunk_.params());
  return g;
}

std::vector<std::span<const float>> MlpSharedNet::drawn() const {
  std::vector<std::span<const float>> p = {trunk_.params()};
  heads_.append(p);
  return p;
}

void MlpSharedNet::zero_grad() {
  trunk_.zero_grad();
  heads_.zero_grad();
}

void MlpSharedNet::copy_from(const FeedForwardNet& src) {
  const MlpSharedNet& s = same_torso<MlpSharedNet>(src);
  trunk_.copy_params_from(s.trunk_);
  heads_.copy_from(s.heads_);
}

void MlpSharedNet::polyak_from(const FeedForwardNet& src, double rho) {
  const MlpSharedNet& s = same_torso<MlpSharedNet>(src);
  trunk_.polyak_update(s.trunk_, rho);
  heads_.polyak_from(s.heads_, rho);
}

}  // namespace erts
