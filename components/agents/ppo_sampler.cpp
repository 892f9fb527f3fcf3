// ppo's minibatch unit samplers: uniform shuffled passes and prioritized units.
#include "components/agents/ppo_sampler.hpp"

#include <algorithm>
#include <cmath>

#include "envs/rng/shuffle.hpp"

namespace erts::ppo {

UnitSampler::UnitSampler(const Config& c, int K, int T, int N, bool recurrent)
    : c_(c),
      T_(T),
      N_(N),
      units_per_(recurrent ? N : T * N),
      recurrent_(recurrent),
      tree_(c.prioritized ? static_cast<std::int64_t>(K) * (recurrent ? N : T * N) : 1) {}

void UnitSampler::set_priorities(int slot, const Rollout& ro) {
  if (!c_.prioritized) return;
  const int T = T_, N = N_;
  for (int u = 0; u < units_per_; ++u) {
    double a = 0;
    if (recurrent_) {
      for (int t = 0; t < T; ++t) a += std::abs(ro.adv[static_cast<std::size_t>(t * N + u)]);
      a /= T;
    } else {
      a = std::abs(ro.adv[static_cast<std::size_t>(u)]);
    }
    tree_.set(static_cast<std::int64_t>(slot) * units_per_ + u, std::pow(a + c_.eps, c_.alpha));
  }
}

void UnitSampler::begin_update(int slot, int filled, double progress) {
  slot_ = slot;
  filled_ = filled;
  beta_ = c_.beta0 + (1.0 - c_.beta0) * std::clamp(progress, 0.0, 1.0);
  order_.resize(static_cast<std::size_t>(units_per_));
}

void UnitSampler::begin_epoch(rng::Generator& mb_rng) {
  if (c_.prioritized) return;
  for (int u = 0; u < units_per_; ++u) order_[static_cast<std::size_t>(u)] = {slot_, u};
  rng::shuffle(std::span(order_), mb_rng);
}

void UnitSampler::draw(int b, int units_mb, rng::Generator& replay_rng) {
  const int units_per = units_per_;
  mb_units_.clear();
  unit_w_.clear();
  if (c_.prioritized) {
    double wmax = 0;
    for (int k = 0; k < units_mb; ++k) {
      const std::int64_t leaf = tree_.find(replay_rng.random() * tree_.total());
      const double p = tree_.get(leaf) / tree_.total();
      const double w = std::pow(static_cast<double>(filled_ * units_per) * p, -beta_);
      wmax = std::max(wmax, w);
      mb_units_.push_back({static_cast<int>(leaf / units_per), static_cast<int>(leaf % units_per)});
      unit_w_.push_back(static_cast<float>(w));
    }
    for (float& w : unit_w_) w = static_cast<float>(w / wmax);
  } else {
    for (int k = 0; k < units_mb; ++k) {
      mb_units_.push_back(order_[static_cast<std::size_t>(b * units_mb + k)]);
      unit_w_.push_back(1.f);
    }
  }
}

}  // namespace erts::ppo
