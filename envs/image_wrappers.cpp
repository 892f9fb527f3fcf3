#include "envs/image_wrappers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace erts::envs {

ImageObsWrapper::ImageObsWrapper(std::unique_ptr<Env> inner, const ImageWrapperConfig& cfg)
    : inner_(std::move(inner)), cfg_(cfg) {
  const Space& s = inner_->observation_space();
  if (s.discrete || s.shape.size() != 3)
    throw std::invalid_argument(inner_->id() + ": image wrappers need an H x W x C observation");
  if (cfg.frame_skip < 1 || cfg.frame_stack < 1 || cfg.resize < 0)
    throw std::invalid_argument("image wrappers: frame_skip and frame_stack >= 1, resize >= 0");
  id_ = inner_->id();
  h_ = s.shape[0];
  w_ = s.shape[1];
  c_ = s.shape[2];
  oh_ = cfg.resize > 0 ? cfg.resize : h_;
  ow_ = cfg.resize > 0 ? cfg.resize : w_;
  if (oh_ > h_ || ow_ > w_) throw std::invalid_argument("image wrappers: resize only shrinks");
  oc_ = cfg.grayscale ? 1 : c_;
  obs_space_.shape = {oh_, ow_, oc_ * cfg.frame_stack};
  const auto n = static_cast<std::size_t>(obs_space_.flat_size());
  obs_space_.low.assign(n, 0.0);
  obs_space_.high.assign(n, 255.0);
  act_space_ = inner_->action_space();
  max_episode_steps_ = 0;  // the inner env's TimeLimit ends the episode
  raw_.resize(static_cast<std::size_t>(h_ * w_ * c_));
  gray_.resize(static_cast<std::size_t>(h_ * w_ * oc_));
  frame_.resize(static_cast<std::size_t>(oh_ * ow_ * oc_));
  stack_.resize(n);
}

void ImageObsWrapper::process(bool reset, std::span<float> obs) {
  // Grayscale.
  const float* src = raw_.data();
  if (cfg_.grayscale) {
    for (int i = 0; i < h_ * w_; ++i) {
      const float* p = raw_.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(c_);
      gray_[static_cast<std::size_t>(i)] = std::nearbyint(0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]);
    }
    src = gray_.data();
  }
  // Area resize: output pixel (y, x) averages the input area [y*sy, (y+1)*sy) x [x*sx, (x+1)*sx)
  // with fractional weights at its borders.
  if (oh_ == h_ && ow_ == w_) {
    std::copy(src, src + frame_.size(), frame_.begin());
  } else {
    const double sy = double(h_) / oh_, sx = double(w_) / ow_;
    for (int y = 0; y < oh_; ++y) {
      const double y0 = y * sy, y1 = y0 + sy;
      for (int x = 0; x < ow_; ++x) {
        const double x0 = x * sx, x1 = x0 + sx;
        for (int ch = 0; ch < oc_; ++ch) {
          double sum = 0;
          for (int iy = static_cast<int>(y0); iy < h_ && iy < y1; ++iy) {
            const double wy = std::min<double>(iy + 1, y1) - std::max<double>(iy, y0);
            for (int ix = static_cast<int>(x0); ix < w_ && ix < x1; ++ix) {
              const double wx = std::min<double>(ix + 1, x1) - std::max<double>(ix, x0);
              sum += wy * wx * src[(static_cast<std::size_t>(iy) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(ix)) * static_cast<std::size_t>(oc_) + static_cast<std::size_t>(ch)];
            }
          }
          frame_[(static_cast<std::size_t>(y) * static_cast<std::size_t>(ow_) + static_cast<std::size_t>(x)) * static_cast<std::size_t>(oc_) + static_cast<std::size_t>(ch)] =
              static_cast<float>(std::nearbyint(sum / (sy * sx)));
        }
      }
    }
  }
  // Stack along channels, oldest first.
  const int k = cfg_.frame_stack, cs = oc_ * k;
  for (int p = 0; p < oh_ * ow_; ++p) {
    float* px = stack_.data() + static_cast<std::size_t>(p) * static_cast<std::size_t>(cs);
    const float* f = frame_.data() + static_cast<std::size_t>(p) * static_cast<std::size_t>(oc_);
    if (reset) {
      for (int j = 0; j < k; ++j) std::copy(f, f + oc_, px + j * oc_);
    } else {
      std::copy(px + oc_, px + cs, px);
      std::copy(f, f + oc_, px + cs - oc_);
    }
  }
  std::copy(stack_.begin(), stack_.end(), obs.begin());
}

void ImageObsWrapper::do_reset(rng::Generator& np_random, std::span<float> obs) {
  inner_->reset_from(np_random, raw_);
  np_random = inner_->generator();
  process(true, obs);
}

template <class Step>
StepResult ImageObsWrapper::repeat(Step&& step, std::span<float> obs) {
  StepResult total;
  for (int i = 0; i < cfg_.frame_skip; ++i) {
    const StepResult r = step();
    total.reward += r.reward;
    total.true_reward += r.true_reward;
    total.terminated = r.terminated;
    total.truncated = r.truncated;
    if (r.terminated || r.truncated) break;
  }
  np_random_ = inner_->generator();
  process(false, obs);
  return total;
}

StepResult ImageObsWrapper::do_step_discrete(int a, std::span<float> obs) {
  return repeat([&] { return inner_->step(a, raw_); }, obs);
}

StepResult ImageObsWrapper::do_step_continuous(std::span<const float> a, std::span<float> obs) {
  return repeat([&] { return inner_->step(a, raw_); }, obs);
}

}  // namespace erts::envs
