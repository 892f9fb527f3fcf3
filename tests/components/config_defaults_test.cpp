// A component's parameters are declared once (core/config_fields.hpp): each key is bound to
// a member of its Config, and the schema's default text is printed from that member's
// initialiser. This checks, for every component with a Config, that the text reads back as the
// member: Config::from(the schema's defaults) == Config{}, so a manifest that leaves a key out
// runs what code that builds a Config by hand (tests, benchmarks) runs.
#include <gtest/gtest.h>

#include <string>

#include "components/advantage/advantage.hpp"
#include "components/agents/dqn.hpp"
#include "components/agents/grpo.hpp"
#include "components/agents/ppo.hpp"
#include "components/agents/reinforce.hpp"
#include "components/entropy/entropy.hpp"
#include "components/normalize/running.hpp"
#include "components/objective/objective.hpp"
#include "components/registry.hpp"
#include "components/replay/prioritized.hpp"
#include "components/replay/uniform.hpp"
#include "components/temperature/anneal.hpp"
#include "components/temperature/erts.hpp"
#include "components/temperature/erts_per_state.hpp"
#include "components/temperature/fixed.hpp"
#include "components/temperature/vdbe_softmax.hpp"
#include "components/torso/conv_torso.hpp"
#include "components/torso/lstm_torso.hpp"
#include "components/torso/mlp_torso.hpp"
#include "components/uncertainty/state_uncertainty_net.hpp"
#include "components/world_model/dynamics.hpp"

namespace erts {
namespace {

template <class Config>
void expect_defaults_agree(const std::string& role, const std::string& name) {
  SCOPED_TRACE(role + " " + name);
  const ComponentInfo& info = component_registry().info(role, name);
  const ParamSet p = ParamSet::parse(info.schema, {}, role + " " + name, "test");
  EXPECT_TRUE(Config::from(p) == Config{})
      << role << " " << name << ": its Config's member defaults differ from its schema's defaults";
}

TEST(ConfigDefaults, EveryComponentsStructDefaultsEqualItsSchemaDefaults) {
  expect_defaults_agree<DqnAgent::Config>("agent", "dqn");
  expect_defaults_agree<GrpoAgent::Config>("agent", "grpo");
  expect_defaults_agree<PpoAgent::Config>("agent", "ppo");
  expect_defaults_agree<ReinforceAgent::Config>("agent", "reinforce");
  expect_defaults_agree<MlpTorso::Config>("torso", "mlp");
  expect_defaults_agree<LstmTorso::Config>("torso", "lstm");
  expect_defaults_agree<ConvTorso::Config>("torso", "conv");
  expect_defaults_agree<UniformReplay::Config>("replay", "uniform");
  expect_defaults_agree<PrioritizedReplay::Config>("replay", "prioritized");
  expect_defaults_agree<FixedTemperature::Config>("temperature", "fixed");
  expect_defaults_agree<AnnealTemperature::Config>("temperature", "linear_anneal");
  expect_defaults_agree<AnnealTemperature::Config>("temperature", "exponential_anneal");
  expect_defaults_agree<VdbeSoftmaxTemperature::Config>("temperature", "vdbe_softmax");
  expect_defaults_agree<ErtsTemperature::Config>("temperature", "erts");
  expect_defaults_agree<ErtsPerStateTemperature::Config>("temperature", "erts_per_state");
  expect_defaults_agree<PpoClipObjective::Config>("objective", "ppo_clip");
  expect_defaults_agree<VanillaPgObjective::Config>("objective", "vanilla_pg");
  expect_defaults_agree<GaeAdvantage::Config>("advantage", "gae");
  expect_defaults_agree<MonteCarloAdvantage::Config>("advantage", "monte_carlo");
  expect_defaults_agree<EntropyBonus::Config>("entropy", "fixed");
  expect_defaults_agree<EntropyBonus::Config>("entropy", "tau_coupled");
  expect_defaults_agree<Normalizer::Config>("normalize", "running");
  expect_defaults_agree<DynamicsModel::Config>("world_model", "dynamics");
  expect_defaults_agree<StateUncertaintyNet::Config>("uncertainty", "state_uncertainty_net");
}

}  // namespace
}  // namespace erts
