// Typed roles: a role is bound to its interface once (RoleOf), the registry refuses a
// component registered or built under another role, Roles builds a trial's components by
// interface, a torso builds the network of its kind, and a temperature reads the signal
// it is driven by from the agent's Signals; an agent asks what a component provides, never its
// name.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>

#include "components/objective/objective.hpp"
#include "components/registry.hpp"
#include "components/replay/replay.hpp"
#include "components/roles.hpp"
#include "components/temperature/erts.hpp"
#include "components/temperature/signals.hpp"
#include "components/temperature/temperature.hpp"
#include "components/torso/conv_torso.hpp"
#include "components/torso/lstm_torso.hpp"
#include "components/torso/mlp_torso.hpp"
#include "core/error.hpp"

namespace {
using namespace erts;

ComponentConfig component(const std::string& type, std::map<std::string, std::string> kv = {}) {
  ComponentConfig c;
  c.type = type;
  c.where = "m.yaml:3:5";
  for (auto& [k, v] : kv) c.params[k] = {v, "m.yaml:4:7"};
  return c;
}

TEST(Roles, EachInterfaceIsBoundToOneRole) {
  EXPECT_EQ(RoleOf<Temperature>::name, "temperature");
  EXPECT_EQ(RoleOf<Torso>::name, "torso");
  EXPECT_EQ(RoleOf<Objective>::name, "objective");
  // Every registered component of a bound role is built as that role's interface: the
  // registry's own entries pass add<T>'s check (it would have thrown on start-up).
  for (const ComponentInfo* i : component_registry().all()) EXPECT_FALSE(i->role.empty());
}

TEST(Roles, TheRegistryRefusesATypeUnderAnotherRole) {
  ComponentRegistry reg;
  ComponentInfo i;
  i.role = "torso";
  i.name = "fixed";
  EXPECT_THROW(reg.add<Temperature>(i, [](const ParamSet&, const BuildContext&) {
                 return std::unique_ptr<Temperature>();
               }),
               std::logic_error);
  EXPECT_THROW(component_registry().make<Temperature>("torso", component("mlp"), BuildContext{}),
               std::logic_error);
}

TEST(Roles, BuildsATrialsComponentsByInterface) {
  TrialConfig cfg;
  cfg["temperature"] = component("erts", {{"kappa", "2"}, {"signal", "reward_std"}});
  cfg["objective"] = component("ppo_clip");
  const Roles roles(BuildContext{.obs_dim = 4, .n_actions = 2, .config = &cfg,
                                 .registry = &component_registry()});
  EXPECT_TRUE(roles.has<Temperature>());
  EXPECT_FALSE(roles.has<Torso>());
  EXPECT_EQ(roles.make_if_present<Torso>(), nullptr);
  EXPECT_THROW(roles.make<Torso>(), BadInput);
  const auto t = roles.make<Temperature>();
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->driven_by(), Signal::reward_std);
  EXPECT_DOUBLE_EQ(roles.params<Temperature>()->get_double("kappa"), 2.0);
  EXPECT_FALSE(roles.params<Torso>().has_value());
  EXPECT_NE(roles.make<Objective>(), nullptr);
  EXPECT_THROW(Roles(BuildContext{.config = &cfg}), std::logic_error);  // no registry
}

// A torso built by role builds the network of its kind with the heads asked for, and refuses
// the other kind: the guard behind the agents' role_needs.
TEST(Roles, ATorsoBuildsTheNetworkOfItsKind) {
  TrialConfig cfg;
  const Roles roles(BuildContext{.config = &cfg, .registry = &component_registry()});
  const NetRequest request{.obs_shape = {4}, .heads = {{.out = 2, .gain = 0.01}, {.out = 1, .gain = 1.0}},
                           .where = "torso"};
  rng::Generator g(1);
  cfg["torso"] = component("lstm", {{"hidden", "16"}});
  const auto rnet = roles.make<Torso>()->recurrent(request, g);
  EXPECT_EQ(rnet->state_rows(), 16);
  EXPECT_EQ(rnet->heads(), 2);
  EXPECT_TRUE(roles.provides<Torso>(kRecurrentTorso));
  EXPECT_THROW(roles.make<Torso>()->feedforward(request, g), std::logic_error);
  cfg["torso"] = component("mlp", {{"width", "8"}});
  const auto net = roles.make<Torso>()->feedforward(request, g);
  EXPECT_EQ(net->in(), 4);
  EXPECT_EQ(net->outputs(0), 2);
  EXPECT_TRUE(roles.provides<Torso>(kFeedForwardTorso));
  EXPECT_THROW(roles.make<Torso>()->recurrent(request, g), std::logic_error);
}

TEST(Roles, AnAgentAsksWhatAComponentProvidesNotWhichItIs) {
  TrialConfig cfg;
  const Roles roles(BuildContext{.config = &cfg, .registry = &component_registry()});
  EXPECT_FALSE(roles.provides<Replay>(kPrioritizedSampling));  // no replay role
  cfg["replay"] = component("uniform");
  EXPECT_FALSE(roles.provides<Replay>(kPrioritizedSampling));
  cfg["replay"] = component("prioritized", {{"alpha", "0.7"}});
  EXPECT_TRUE(roles.provides<Replay>(kPrioritizedSampling));
  cfg["torso"] = component("lstm");
  EXPECT_TRUE(roles.provides<Torso>(kRecurrentTorso));
  cfg["torso"] = component("mlp");
  EXPECT_FALSE(roles.provides<Torso>(kRecurrentTorso));
  EXPECT_TRUE((RoleChoice{"torso", "lstm", {std::string(kRecurrentTorso)}}.has(kRecurrentTorso)));
  EXPECT_FALSE((RoleChoice{"torso", "mlp", {}}.has(kRecurrentTorso)));
}

TEST(Signals, ATemperatureObservesOnlyTheSignalItIsDrivenBy) {
  for (const Signal s : {Signal::td_error, Signal::reward_std, Signal::mean_abs_advantage}) {
    EXPECT_EQ(parse_signal(signal_name(s)), s);
    ErtsTemperature::Config c;
    c.signal = s;
    c.window = 1;
    ErtsTemperature t(c);
    Signals all{.td_error = 1.0, .reward_std = 2.0, .mean_abs_advantage = 3.0};
    t.observe(all);
    EXPECT_DOUBLE_EQ(t.signal(), all[s]);
  }
  EXPECT_THROW(parse_signal("reward"), std::invalid_argument);
  // A schedule is driven by none and ignores what it is shown.
  auto fixed = component_registry().make<Temperature>(component("fixed", {{"tau", "0.5"}}),
                                                      BuildContext{});
  EXPECT_FALSE(fixed->driven_by().has_value());
  fixed->observe(Signals{.td_error = 10});
  EXPECT_DOUBLE_EQ(fixed->tau(), 0.5);
}

}  // namespace
