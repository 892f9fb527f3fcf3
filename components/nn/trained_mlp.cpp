#include "components/nn/trained_mlp.hpp"

namespace erts::nn {

TrainedMLP::TrainedMLP(const MLPConfig& net, const AdamConfig& adam)
    : net_(net), adam_(net_.param_count(), adam) {}

void TrainedMLP::save(FlatWriter& w) const {
  w.put(net_.params());
  w.put(adam_.m());
  w.put(adam_.v());
  w.put_scalar(static_cast<double>(adam_.step_count()));
}

void TrainedMLP::load(FlatReader& r) {
  r.get(net_.params());
  r.get(adam_.m());
  r.get(adam_.v());
  adam_.set_step_count(r.get_int());
}

}  // namespace erts::nn
