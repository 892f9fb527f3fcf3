#include "components/uncertainty/state_uncertainty_net.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/spec_builders.hpp"
#include "envs/rng/shuffle.hpp"

namespace erts {

StateUncertaintyNet::Config StateUncertaintyNet::Config::from(const ParamSet& p) {
  Config c;
  c.width = static_cast<int>(p.get_int("width"));
  c.depth = static_cast<int>(p.get_int("depth"));
  c.activation = nn::activation_from_name(p.get_string("activation"));
  c.lr = p.get_double("lr");
  c.epochs = static_cast<int>(p.get_int("epochs"));
  c.batch_size = static_cast<int>(p.get_int("batch_size"));
  return c;
}

ComponentInfo StateUncertaintyNet::info() {
  ComponentInfo i;
  i.role = "uncertainty";
  i.name = "state_uncertainty_net";
  i.doc = "MLP u(s) = softplus(z(s)) regressing the world model's chained error from s alone "
          "(squared error), trained each rollout on the rollout's states";
  i.schema = {
      spec::integer("width", "64", "units per hidden layer").at_least(1),
      spec::integer("depth", "2", "hidden layers").at_least(0),
      spec::choice("activation", "relu", {"relu", "tanh"}, "hidden activation"),
      spec::real("lr", "1e-3", "Adam learning rate (Adam's default)").above(0.0),
      spec::integer("epochs", "2", "passes over the rollout's states per rollout").at_least(1),
      spec::integer("batch_size", "256", "states per Adam step").at_least(1),
  };
  i.needs = [](const ParamSet&) { return std::vector<std::string>{"world_model"}; };
  i.provides = [](const ParamSet&) { return std::vector<std::string>{"uncertainty"}; };
  return i;
}

namespace {
nn::MLPConfig network(const StateUncertaintyNet::Config& c, int d) {
  nn::MLPConfig m;
  m.in = d;
  m.out = 1;
  m.width = c.width;
  m.depth = c.depth;
  m.activation = c.activation;
  return m;
}
}  // namespace

StateUncertaintyNet::StateUncertaintyNet(const Config& c, int obs_dim)
    : c_(c), d_(obs_dim), net_(network(c, obs_dim)), adam_(net_.param_count(), nn::AdamConfig{.lr = c.lr}) {}

void StateUncertaintyNet::init(rng::Generator& g) { net_.init(g); }

double StateUncertaintyNet::train(std::span<const float> states, std::span<const float> targets,
                                  rng::Generator& g) {
  const std::size_t n = targets.size();
  if (states.size() != n * static_cast<std::size_t>(d_))
    throw std::invalid_argument("uncertainty state_uncertainty_net: states and targets differ in count");
  if (n == 0) return 0.0;
  const std::size_t B = std::min<std::size_t>(static_cast<std::size_t>(c_.batch_size), n);
  order_.resize(n);
  double sum = 0;
  int batches = 0;
  for (int epoch = 0; epoch < c_.epochs; ++epoch) {
    for (std::size_t i = 0; i < n; ++i) order_[i] = i;
    rng::shuffle(std::span(order_), g);
    for (std::size_t start = 0; start < n; start += B) {
      const std::size_t m = std::min(B, n - start);
      bx_.resize(d_, static_cast<nn::Index>(m));
      bt_.resize(m);
      for (std::size_t j = 0; j < m; ++j) {
        const std::size_t src = order_[start + j];
        std::copy_n(&states[src * static_cast<std::size_t>(d_)], d_, bx_.col(static_cast<nn::Index>(j)).data());
        bt_[j] = targets[src];
      }
      const nn::Matrix<float>& z = net_.forward(bx_);
      sum += loss<float>(z, std::span<const float>(bt_), &grad_);
      ++batches;
      net_.zero_grad();
      net_.backward(grad_);
      adam_.step(net_.params(), net_.grads());
    }
  }
  return sum / batches;
}

double StateUncertaintyNet::u(std::span<const float> s) { return softplus(net_.forward_single(s)[0]); }

void StateUncertaintyNet::infer(std::span<const float> states, std::span<float> out) {
  const std::size_t n = out.size();
  z_.resize(n);
  net_.infer(states.data(), static_cast<nn::Index>(n), z_.data());
  for (std::size_t j = 0; j < n; ++j) out[j] = static_cast<float>(softplus(z_[j]));
}

void register_uncertainties(ComponentRegistry& reg) {
  reg.add<StateUncertaintyNet>(StateUncertaintyNet::info(),
                               [](const ParamSet& p, const BuildContext& ctx) {
                                 return std::make_unique<StateUncertaintyNet>(
                                     StateUncertaintyNet::Config::from(p), ctx.obs_dim);
                               });
}

void StateUncertaintyNet::save(nn::FlatWriter& w) const {
  w.put(std::span<const float>(net_.params()));
  w.put(adam_.m());
  w.put(adam_.v());
  w.put_scalar(static_cast<double>(adam_.step_count()));
}

void StateUncertaintyNet::load(nn::FlatReader& r) {
  r.get(net_.params());
  r.get(adam_.m());
  r.get(adam_.v());
  adam_.set_step_count(r.get_int());
}

}  // namespace erts
