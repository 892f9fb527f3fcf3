#include "components/uncertainty/state_uncertainty_net.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/config_fields.hpp"

namespace erts {

namespace {
using Config = StateUncertaintyNet::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      param(&Config::width, "width", "units per hidden layer").at_least(1),
      param(&Config::depth, "depth", "hidden layers").at_least(0),
      choice(&Config::activation, "activation", nn::activation_choices(), "hidden activation"),
      param(&Config::lr, "lr", "Adam learning rate (Adam's default)").above(0.0),
      param(&Config::epochs, "epochs", "passes over the rollout's states per rollout").at_least(1),
      param(&Config::batch_size, "batch_size", "states per Adam step").at_least(1),
  };
  return p;
}
}  // namespace

Config StateUncertaintyNet::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo StateUncertaintyNet::info() {
  ComponentInfo i;
  i.role = "uncertainty";
  i.name = "state_uncertainty_net";
  i.doc = "MLP u(s) = softplus(z(s)) regressing the world model's chained error from s alone "
          "(squared error), trained each rollout on the rollout's states";
  i.schema = schema_of(params());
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
