#include "components/replay/prioritized.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/config_fields.hpp"

namespace erts {

namespace {
using Config = PrioritizedReplay::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::capacity, "capacity", "transitions kept; default: CleanRL dqn.py buffer_size")
          .at_least(1),
      param(&Config::alpha, "alpha",
            "priority exponent; default: Schaul et al. 2016 (proportional)")
          .at_least(0.0),
      param(&Config::beta0, "beta0",
            "initial IS exponent, annealed linearly to 1 over the budget; "
            "default: Schaul et al. 2016 (proportional)")
          .at_least(0.0)
          .at_most(1.0),
      param(&Config::eps, "eps",
            "added to |TD| so no priority is zero; default: OpenAI "
            "baselines prioritized_replay_eps")
          .above(0.0)};
  return p;
}
}  // namespace

Config PrioritizedReplay::Config::from(const ParamSet& p) { return config_of(params(), p); }

PrioritizedReplay::PrioritizedReplay(const Config& c, int obs_dim)
    : c_(c), ring_(obs_dim, c.capacity), tree_(c.capacity), beta_(c.beta0) {}

std::int64_t PrioritizedReplay::add(std::span<const float> obs, int action, double reward,
                                    std::span<const float> next_obs, bool terminated) {
  const std::int64_t i = ring_.add(obs, action, reward, next_obs, terminated);
  tree_.set(i, std::pow(max_priority_, c_.alpha));
  return i;
}

void PrioritizedReplay::sample(int batch, rng::Generator& g, ReplayBatch& out) {
  if (ring_.size() == 0) throw std::logic_error("replay: sample from an empty buffer");
  out.resize(ring_.obs_dim(), batch);
  out.source = this;
  const double total = tree_.total();
  const double segment = total / batch;
  const auto n = static_cast<double>(ring_.size());
  double max_w = 0.0;
  for (int j = 0; j < batch; ++j) {
    const double mass = (g.random() + j) * segment;
    const std::int64_t i = tree_.find(mass);
    ring_.gather(i, j, out);
    const double p = tree_.get(i) / total;
    const double w = std::pow(n * p, -beta_);
    max_w = std::max(max_w, w);
    out.weight[static_cast<std::size_t>(j)] = static_cast<float>(w);
    out.index[static_cast<std::size_t>(j)] = i;
  }
  for (auto& w : out.weight) w = static_cast<float>(w / max_w);
}

void PrioritizedReplay::update_priorities(std::span<const std::int64_t> index,
                                          std::span<const double> abs_td) {
  if (index.size() != abs_td.size())
    throw std::invalid_argument("update_priorities: index and abs_td differ in length");
  for (std::size_t k = 0; k < index.size(); ++k) {
    if (!std::isfinite(abs_td[k])) throw std::invalid_argument("update_priorities: non-finite");
    const double p = std::abs(abs_td[k]) + c_.eps;
    max_priority_ = std::max(max_priority_, p);
    tree_.set(index[k], std::pow(p, c_.alpha));
  }
}

void PrioritizedReplay::set_progress(double progress) {
  beta_ = c_.beta0 + (1.0 - c_.beta0) * std::clamp(progress, 0.0, 1.0);
}

ComponentInfo PrioritizedReplay::info() {
  ComponentInfo i;
  i.role = "replay";
  i.name = "prioritized";
  i.doc = "proportional prioritized replay on a sum-tree, beta annealed to 1 (Schaul et al. 2016)";
  i.schema = schema_of(params());
  i.provides = [](const ParamSet&) { return std::vector<std::string>{std::string(kPrioritizedSampling)}; };
  return i;
}

}  // namespace erts
