#include "components/replay/uniform.hpp"

#include <stdexcept>

#include "core/config_fields.hpp"

namespace erts {

namespace {
using Config = UniformReplay::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::capacity, "capacity", "transitions kept; default: CleanRL dqn.py buffer_size")
          .at_least(1)};
  return p;
}
}  // namespace

Config UniformReplay::Config::from(const ParamSet& p) { return config_of(params(), p); }

void UniformReplay::sample(int batch, rng::Generator& g, ReplayBatch& out) {
  if (ring_.size() == 0) throw std::logic_error("replay: sample from an empty buffer");
  out.resize(ring_.obs_dim(), batch);
  out.source = this;
  for (int j = 0; j < batch; ++j) {
    const std::int64_t i = g.integers(0, ring_.size());
    ring_.gather(i, j, out);
    out.weight[static_cast<std::size_t>(j)] = 1.0f;
    out.index[static_cast<std::size_t>(j)] = i;
  }
}

ComponentInfo UniformReplay::info() {
  ComponentInfo i;
  i.role = "replay";
  i.name = "uniform";
  i.doc = "ring buffer, uniform sampling with replacement (Mnih et al. 2015; CleanRL dqn.py)";
  i.schema = schema_of(params());
  return i;
}

}  // namespace erts
