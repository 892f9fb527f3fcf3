#include "components/uncertainty/state_uncertainty_net.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/spec_builders.hpp"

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

StateUncertaintyNet::StateUncertaintyNet(const Config& c, int obs_dim)
    : c_(c),
      d_(obs_dim),
      mlp_({.in = obs_dim, .out = 1, .width = c.width, .depth = c.depth, .activation = c.activation},
           {.lr = c.lr}) {}

void StateUncertaintyNet::init(rng::Generator& g) { mlp_.init(g); }

double StateUncertaintyNet::train(std::span<const float> states, std::span<const float> targets,
                                  rng::Generator& g) {
  const std::size_t n = targets.size();
  if (states.size() != n * static_cast<std::size_t>(d_))
    throw std::invalid_argument("uncertainty state_uncertainty_net: states and targets differ in count");
  const nn::ConstMatMap<float> x(states.data(), d_, static_cast<nn::Index>(n));
  return mlp_.fit_passes(x, c_.epochs, c_.batch_size, g,
                         [&](const nn::Matrix<float>& z, std::span<const std::int64_t> cols,
                             nn::Matrix<float>& grad) {
                           bt_.resize(cols.size());
                           for (std::size_t j = 0; j < cols.size(); ++j)
                             bt_[j] = targets[static_cast<std::size_t>(cols[j])];
                           return loss<float>(z, std::span<const float>(bt_), &grad);
                         });
}

double StateUncertaintyNet::u(std::span<const float> s) { return softplus(net().forward_single(s)[0]); }

void StateUncertaintyNet::infer(std::span<const float> states, std::span<float> out) {
  const std::size_t n = out.size();
  z_.resize(n);
  net().infer(states.data(), static_cast<nn::Index>(n), z_.data());
  for (std::size_t j = 0; j < n; ++j) out[j] = static_cast<float>(softplus(z_[j]));
}

void register_uncertainties(ComponentRegistry& reg) {
  reg.add<StateUncertaintyNet>(StateUncertaintyNet::info(),
                               [](const ParamSet& p, const BuildContext& ctx) {
                                 return std::make_unique<StateUncertaintyNet>(
                                     StateUncertaintyNet::Config::from(p), ctx.obs_dim);
                               });
}

void StateUncertaintyNet::save(nn::FlatWriter& w) const { mlp_.save(w); }

void StateUncertaintyNet::load(nn::FlatReader& r) { mlp_.load(r); }

}  // namespace erts
