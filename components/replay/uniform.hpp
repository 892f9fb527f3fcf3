// `uniform`: experience replay with uniform sampling (Mnih et al. 2015; CleanRL dqn.py's
// ReplayBuffer from SB3). Indices are drawn with replacement, integers(0, size), one per
// transition, from the trial's replay stream.
#pragma once
#include "components/registry.hpp"
#include "components/replay/replay.hpp"

namespace erts {

class UniformReplay final : public Replay {
 public:
  struct Config {
    std::int64_t capacity = 10000;  // CleanRL dqn.py buffer_size
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  UniformReplay(const Config& c, int obs_dim) : ring_(obs_dim, c.capacity) {}

  std::int64_t add(std::span<const float> obs, int action, double reward,
                   std::span<const float> next_obs, bool terminated) override {
    return ring_.add(obs, action, reward, next_obs, terminated);
  }
  std::int64_t size() const override { return ring_.size(); }
  std::int64_t capacity() const override { return ring_.capacity(); }
  void sample(int batch, rng::Generator& g, ReplayBatch& out) override;

 private:
  TransitionRing ring_;
};

}  // namespace erts
