#include "components/normalize/running.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/config_fields.hpp"

namespace erts {

namespace {
using Config = Normalizer::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::obs, "obs", "normalise observations (CleanRL ppo_continuous_action.py)"),
      param(&Config::reward, "reward",
            "scale rewards by the running std of the discounted return (CleanRL)"),
      param(&Config::clip_obs, "clip_obs", "clip normalised observations to +-this (CleanRL)")
          .above(0.0),
      param(&Config::clip_reward, "clip_reward", "clip scaled rewards to +-this (CleanRL)")
          .above(0.0),
  };
  return p;
}
}  // namespace

Config Normalizer::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo Normalizer::info() {
  ComponentInfo i;
  i.role = "normalize";
  i.name = "running";
  i.doc = "running mean/std normalisation of observations and rewards (Gymnasium's "
          "NormalizeObservation / NormalizeReward, statistics shared across envs)";
  i.schema = schema_of(params());
  return i;
}

void Normalizer::apply_obs(std::span<const float> raw, std::span<float> out) const {
  if (!normalizes_obs()) {
    std::copy(raw.begin(), raw.end(), out.begin());
    return;
  }
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const double z = (static_cast<double>(raw[i]) - obs_rms_.mean[i]) /
                     std::sqrt(obs_rms_.var[i] + c_.epsilon);
    out[i] = static_cast<float>(std::clamp(z, -c_.clip_obs, c_.clip_obs));
  }
}

double Normalizer::reward(int env, double r, bool terminated) {
  if (!normalizes_reward()) return r;
  double& g = ret_acc_[static_cast<std::size_t>(env)];
  g = g * gamma_ * (terminated ? 0.0 : 1.0) + r;
  ret_rms_.update(std::span<const double>(&g, 1));
  const double s = r / std::sqrt(ret_rms_.var[0] + c_.epsilon);
  return std::clamp(s, -c_.clip_reward, c_.clip_reward);
}

std::vector<double> Normalizer::state() const {
  std::vector<double> s = obs_rms_.mean;
  s.insert(s.end(), obs_rms_.var.begin(), obs_rms_.var.end());
  s.push_back(obs_rms_.count);
  s.push_back(ret_rms_.mean.empty() ? 0.0 : ret_rms_.mean[0]);
  s.push_back(ret_rms_.var.empty() ? 1.0 : ret_rms_.var[0]);
  s.push_back(ret_rms_.count);
  s.insert(s.end(), ret_acc_.begin(), ret_acc_.end());
  return s;
}

void Normalizer::set_state(std::span<const double> s) {
  const std::size_t n = obs_rms_.mean.size(), m = ret_acc_.size();
  if (s.size() != 2 * n + 4 + m) throw std::invalid_argument("Normalizer::set_state: wrong size");
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) obs_rms_.mean[i] = s[k++];
  for (std::size_t i = 0; i < n; ++i) obs_rms_.var[i] = s[k++];
  obs_rms_.count = s[k++];
  if (ret_rms_.mean.empty()) ret_rms_ = RunningMeanStd(1);
  ret_rms_.mean[0] = s[k++];
  ret_rms_.var[0] = s[k++];
  ret_rms_.count = s[k++];
  for (std::size_t i = 0; i < m; ++i) ret_acc_[i] = s[k++];
}

void register_normalizers(ComponentRegistry& reg) {
  reg.add<Normalizer::Config>(Normalizer::info(), [](const ParamSet& p, const BuildContext&) {
    return std::make_unique<Normalizer::Config>(Normalizer::Config::from(p));
  });
}

}  // namespace erts
