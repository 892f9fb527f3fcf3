// The `normalize` role, component `running`: observation and reward normalisation as
// Gymnasium's NormalizeObservation / NormalizeReward wrappers do it (CleanRL's
// ppo_continuous_action.py wraps every env in both, then clips at +-10), with one set of
// statistics shared by a trial's envs (SB3's VecNormalize; CleanRL keeps one per env).
//
//   obs:    running mean/var of every observation seen in training (updated before use),
//           o' = clip((o - mean) / sqrt(var + eps), -clip_obs, clip_obs)
//   reward: per env G = G gamma (1 - terminated) + r; running var of G over all envs;
//           r' = clip(r / sqrt(var_G + eps), -clip_reward, clip_reward)
// Statistics use Gymnasium's RunningMeanStd (mean 0, var 1, count 1e-4 at the start; Chan's
// parallel update) in double. Evaluation normalises with the statistics without updating them.
// The statistics are part of the agent's state (state() / set_state(), for checkpoints).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "components/registry.hpp"

namespace erts {

struct RunningMeanStd {
  std::vector<double> mean, var;
  double count = 1e-4;
  explicit RunningMeanStd(std::size_t n = 0) : mean(n, 0.0), var(n, 1.0) {}
  // One sample (batch of one: batch_var 0).
  template <class T>
  void update(std::span<const T> x) {
    const double tot = count + 1.0;
    for (std::size_t i = 0; i < mean.size(); ++i) {
      const double delta = static_cast<double>(x[i]) - mean[i];
      mean[i] = mean[i] + delta * 1.0 / tot;
      const double m2 = var[i] * count + delta * delta * count * 1.0 / tot;
      var[i] = m2 / tot;
    }
    count = tot;
  }
};

class Normalizer {
 public:
  struct Config {
    bool obs = true;
    bool reward = true;
    double clip_obs = 10.0;     // CleanRL's TransformObservation clip
    double clip_reward = 10.0;  // CleanRL's TransformReward clip
    double epsilon = 1e-8;      // Gymnasium's wrappers
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  Normalizer() = default;  // off: passes everything through
  Normalizer(const Config& c, int obs_dim, int num_envs, double gamma)
      : c_(c), on_(true), gamma_(gamma), obs_rms_(static_cast<std::size_t>(obs_dim)), ret_rms_(1),
        ret_acc_(static_cast<std::size_t>(num_envs), 0.0) {}

  bool normalizes_obs() const { return on_ && c_.obs; }
  bool normalizes_reward() const { return on_ && c_.reward; }
  // Training: update the statistics with raw, then write the normalised observation.
  void observe_obs(std::span<const float> raw, std::span<float> out) {
    if (normalizes_obs()) obs_rms_.update(raw);
    apply_obs(raw, out);
  }
  // Normalise with the current statistics (evaluation, the truncation bootstrap).
  void apply_obs(std::span<const float> raw, std::span<float> out) const;
  // Training: env e's reward after a step that terminated (or not).
  double reward(int env, double r, bool terminated);

  // Flattened state for checkpoints: obs mean, obs var, obs count, ret var, ret count, ret acc.
  std::vector<double> state() const;
  void set_state(std::span<const double> s);

 private:
  Config c_;
  bool on_ = false;
  double gamma_ = 0.99;
  RunningMeanStd obs_rms_, ret_rms_;
  std::vector<double> ret_acc_;
};

void register_normalizers(ComponentRegistry& reg);

template <>
struct RoleOf<Normalizer::Config> {
  static constexpr std::string_view name = "normalize";
};

}  // namespace erts
