// Torso conv's parameters, registry entry and feed-forward network: the encoder shared by a
// linear layer per head (components/torso/conv_torso.hpp).
#include "components/torso/conv_torso.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/config_fields.hpp"
#include "core/error.hpp"

namespace erts {

namespace {
const std::vector<Param<ConvTorso::Config>>& conv_torso_params() {
  static const std::vector<Param<ConvTorso::Config>> p = {
      param(&ConvTorso::Config::features, "features",
            "units of the dense layer; default: Nature DQN (512)")
          .at_least(1),
      param(&ConvTorso::Config::scale, "scale",
            "input multiplier; default 1/255 (CleanRL ppo_atari.py: x / 255.0)")
          .above(0)};
  return p;
}
}  // namespace

ConvTorso::Config ConvTorso::Config::from(const ParamSet& p) {
  return config_of(conv_torso_params(), p);
}

nn::ConvConfig ConvTorso::network(const std::vector<int>& shape, const std::string& where) const {
  if (shape.size() != 3)
    throw BadInput(where + ": torso conv needs image observations (a Box of shape H x W x C), got " +
                   std::to_string(shape.size()) + " dimension(s)");
  nn::ConvConfig c;
  c.height = shape[0];
  c.width = shape[1];
  c.channels = shape[2];
  c.features = config.features;
  c.input_scale = config.scale;
  const nn::Index k = c.layers[0].kernel;
  if (c.height < 36 || c.width < 36)
    throw BadInput(where + ": torso conv's Nature layers need images of at least 36 x 36, got " +
                   std::to_string(c.height) + " x " + std::to_string(c.width) + " (kernel " +
                   std::to_string(k) + ")");
  return c;
}

ComponentInfo ConvTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "conv";
  i.doc = "Nature-DQN conv encoder (32 8x8/4, 64 4x4/2, 64 3x3/1, dense; ReLU) for H x W x C images, "
          "shared by linear actor and critic heads (CleanRL ppo_atari.py)";
  i.schema = schema_of(conv_torso_params());
  i.provides = [](const ParamSet&) {
    return std::vector<std::string>{std::string(kFeedForwardTorso), std::string(kScalesItsInput)};
  };
  return i;
}

ConvTorso::ConvTorso() = default;

std::unique_ptr<FeedForwardNet> ConvTorso::feedforward(const NetRequest& request,
                                                       rng::Generator& init) const {
  nn::ConvEncoder<float> enc(network(request.obs_shape, request.where), init);
  LinearHeads heads(enc.out(), request.heads, init);
  return std::make_unique<ConvNet>(std::move(enc), std::move(heads));
}

void ConvNet::forward(const nn::MatIn<float>& x) {
  last_ = &enc_.forward(x);
  outs_.clear();
  heads_.forward(*last_, outs_);
}

void ConvNet::backward(std::span<const Mat* const> d) {
  if (heads_.backward(d, dfeat_)) enc_.backward(dfeat_);
}

void ConvNet::infer(const float* x, nn::Index n, std::span<float* const> outs) {
  const Mat& f = enc_.forward(nn::ConstMatMap<float>(x, enc_.in(), n));
  last_ = &f;
  heads_.infer(f.data(), n, outs);
}

const ConvNet::Vec& ConvNet::single(int head, std::span<const float> x) {
  last_ = &enc_.forward(nn::ConstMatMap<float>(x.data(), enc_.in(), 1));
  return heads_[static_cast<std::size_t>(head)].forward_single(
      std::span<const float>(last_->data(), static_cast<std::size_t>(last_->rows())));
}

// In chunks of 64 columns (im2col of a 96 x 96 frame is about 0.4 MB a sample); a column's
// features are the same bits in any batch (components/nn/conv.hpp).
void ConvNet::features_of(const Mat& x, Mat& out) {
  out.resize(enc_.out(), x.cols());
  for (Eigen::Index j = 0; j < x.cols(); j += 64) {
    const Eigen::Index n = std::min<Eigen::Index>(64, x.cols() - j);
    out.middleCols(j, n) = enc_.forward(x.middleCols(j, n));
  }
}

std::vector<std::span<float>> ConvNet::groups(bool grads) {
  std::vector<std::span<float>> g;
  heads_.append(g, grads);
  g.push_back(grads ? enc_.grads() : enc_.params());
  return g;
}

std::vector<std::span<const float>> ConvNet::drawn() const {
  std::vector<std::span<const float>> p = {enc_.params()};
  heads_.append(p);
  return p;
}

void ConvNet::zero_grad() {
  enc_.zero_grad();
  heads_.zero_grad();
}

void ConvNet::copy_from(const FeedForwardNet& src) {
  const ConvNet& s = same_torso<ConvNet>(src);
  heads_.copy_from(s.heads_);
  const auto from = s.enc_.params();
  std::copy(from.begin(), from.end(), enc_.params().begin());
}

// The heads by nn::MLP's Polyak update, the encoder in double (as Nature-DQN's target encoder
// has always been updated here): (1 - rho) * these + rho * its.
void ConvNet::polyak_from(const FeedForwardNet& src, double rho) {
  const ConvNet& s = same_torso<ConvNet>(src);
  heads_.polyak_from(s.heads_, rho);
  const auto from = s.enc_.params();
  const auto to = enc_.params();
  for (std::size_t i = 0; i < from.size(); ++i)
    to[i] = static_cast<float>((1.0 - rho) * double(to[i]) + rho * double(from[i]));
}

}  // namespace erts
