#include "components/torso/linear_heads.hpp"

namespace erts {

LinearHeads::LinearHeads(nn::Index in, const std::vector<NetRequest::Head>& heads,
                         rng::Generator& init) {
  heads_.reserve(heads.size());
  for (const NetRequest::Head& h : heads)
    heads_.emplace_back(nn::MLPConfig{.in = in, .out = h.out, .width = 0, .depth = 0,
                                      .output_gain = h.gain},
                        init);
}

void LinearHeads::forward(const Mat& features, std::vector<const Mat*>& outs) {
  for (auto& h : heads_) outs.push_back(&h.forward(features));
}

bool LinearHeads::backward(std::span<const Mat* const> d, Mat& dfeat) {
  bool first = true;
  for (std::size_t k = 0; k < heads_.size() && k < d.size(); ++k) {
    if (!d[k]) continue;
    heads_[k].backward(*d[k], first ? &dfeat : &dfeat_k_);
    if (!first) dfeat += dfeat_k_;
    first = false;
  }
  return !first;
}

void LinearHeads::infer(const float* features, nn::Index n, std::span<float* const> outs) {
  for (std::size_t k = 0; k < heads_.size() && k < outs.size(); ++k)
    if (outs[k]) heads_[k].infer(features, n, outs[k]);
}

void LinearHeads::append(std::vector<std::span<float>>& groups, bool grads) {
  for (auto& h : heads_) groups.push_back(grads ? h.grads() : h.params());
}

void LinearHeads::append(std::vector<std::span<const float>>& drawn) const {
  for (const auto& h : heads_) drawn.push_back(h.params());
}

void LinearHeads::zero_grad() {
  for (auto& h : heads_) h.zero_grad();
}

void LinearHeads::copy_from(const LinearHeads& src) {
  for (std::size_t k = 0; k < heads_.size(); ++k) heads_[k].copy_params_from(src.heads_[k]);
}

void LinearHeads::polyak_from(const LinearHeads& src, double rho) {
  for (std::size_t k = 0; k < heads_.size(); ++k) heads_[k].polyak_update(src.heads_[k], rho);
}

}  // namespace erts
