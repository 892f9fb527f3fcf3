#include "components/replay/replay.hpp"

#include <stdexcept>

namespace erts {

void ReplayBatch::resize(int obs_dim, int batch) {
  if (obs.rows() != obs_dim || obs.cols() != batch) {
    obs.resize(obs_dim, batch);
    next_obs.resize(obs_dim, batch);
  }
  const auto b = static_cast<std::size_t>(batch);
  action.resize(b);
  reward.resize(b);
  terminated.resize(b);
  weight.resize(b);
  index.resize(b);
  serial.resize(b);
}

TransitionRing::TransitionRing(int obs_dim, std::int64_t capacity)
    : obs_dim_(obs_dim),
      capacity_(capacity),
      obs_(obs_dim, capacity),
      next_obs_(obs_dim, capacity),
      action_(static_cast<std::size_t>(capacity)),
      reward_(static_cast<std::size_t>(capacity)),
      terminated_(static_cast<std::size_t>(capacity)),
      serial_(static_cast<std::size_t>(capacity), -1) {
  if (obs_dim <= 0 || capacity <= 0)
    throw std::invalid_argument("replay: obs_dim and capacity must be positive");
}

std::int64_t TransitionRing::add(std::span<const float> obs, int action, double reward,
                                 std::span<const float> next_obs, bool terminated) {
  if (static_cast<int>(obs.size()) != obs_dim_ || static_cast<int>(next_obs.size()) != obs_dim_)
    throw std::invalid_argument("replay: observation size != obs_dim");
  const std::int64_t i = next_;
  for (int k = 0; k < obs_dim_; ++k) {
    obs_(k, i) = obs[static_cast<std::size_t>(k)];
    next_obs_(k, i) = next_obs[static_cast<std::size_t>(k)];
  }
  const auto u = static_cast<std::size_t>(i);
  action_[u] = action;
  reward_[u] = static_cast<float>(reward);
  terminated_[u] = terminated ? 1.0f : 0.0f;
  serial_[u] = added_++;
  next_ = (next_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
  return i;
}

void TransitionRing::gather(std::int64_t i, int j, ReplayBatch& out) const {
  out.obs.col(j) = obs_.col(i);
  out.next_obs.col(j) = next_obs_.col(i);
  const auto u = static_cast<std::size_t>(i), v = static_cast<std::size_t>(j);
  out.action[v] = action_[u];
  out.reward[v] = reward_[u];
  out.terminated[v] = terminated_[u];
  out.serial[v] = serial_[u];
}

}  // namespace erts
