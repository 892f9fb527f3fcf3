// The temperature schedules: the paper's final taus, Eq. 1, the ERTS window, the VDBE
// recursion, and the registry entries (schemas, aliases, needs, cross-key checks).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "components/registry.hpp"
#include "components/temperature/erts.hpp"
#include "components/temperature/fixed.hpp"
#include "components/temperature/linear_anneal.hpp"
#include "components/temperature/vdbe_softmax.hpp"
#include "core/error.hpp"

namespace {
using namespace erts;

ComponentConfig cfg(const std::string& type, std::map<std::string, std::string> kv) {
  ComponentConfig c;
  c.type = type;
  c.where = "m.yaml:3:5";
  for (auto& [k, v] : kv) c.params[k] = {v, "m.yaml:4:" + std::to_string(k.size())};
  return c;
}

std::unique_ptr<Temperature> make(const std::string& type,
                                  std::map<std::string, std::string> kv = {}, int n_actions = 2) {
  BuildContext ctx;
  ctx.n_actions = n_actions;
  return component_registry().make<Temperature>("temperature", cfg(type, std::move(kv)), ctx);
}

// The dqn agent's anneal clock (linear_anneal.hpp): (t - learning_starts) / budget.
double dqn_progress(double t, double learning_starts, double budget) {
  return (t - learning_starts) / budget;
}

TEST(Fixed, IsConstant) {
  auto t = make("fixed", {{"tau", "0.1"}});
  EXPECT_DOUBLE_EQ(t->tau(), 0.1);
  t->set_progress(0.7);
  t->observe(5.0);
  EXPECT_DOUBLE_EQ(t->tau(), 0.1);
  EXPECT_TRUE(std::isnan(t->signal()));
  EXPECT_DOUBLE_EQ(make("fixed")->tau(), 1.0);
}

TEST(LinearAnneal, Table1EndsAt0195) {
  auto t = make("linear_anneal", {{"tau_start", "2.0"}, {"tau_end", "0.1"}});
  EXPECT_DOUBLE_EQ(t->tau(), 2.0);
  t->set_progress(dqn_progress(10000, 500, 10000));
  EXPECT_NEAR(t->tau(), 0.195, 1e-12);
  // Printed to three decimals as the paper does.
  EXPECT_EQ(std::lround(t->tau() * 1000), 195);
}

TEST(LinearAnneal, Table2EndsAt0293) {
  auto t = make("linear_anneal", {{"tau_start", "3.0"}, {"tau_end", "0.2"}});
  t->set_progress(dqn_progress(15000, 500, 15000));
  EXPECT_EQ(std::lround(t->tau() * 1000), 293);
  EXPECT_NEAR(t->tau(), 3.0 - 2.8 * (14500.0 / 15000.0), 1e-12);
}

TEST(LinearAnneal, ClampsAndIsLinear) {
  auto t = make("linear_anneal", {{"tau_start", "2.0"}, {"tau_end", "0.1"}});
  t->set_progress(dqn_progress(200, 500, 10000));  // before learning_starts
  EXPECT_DOUBLE_EQ(t->tau(), 2.0);
  t->set_progress(0.5);
  EXPECT_DOUBLE_EQ(t->tau(), 2.0 - 0.95);
  t->set_progress(3.0);
  EXPECT_DOUBLE_EQ(t->tau(), 0.1);
}

TEST(ExponentialAnneal, GeometricBetweenExactEndsAndClamped) {
  auto t = make("exponential_anneal", {{"tau_start", "2.0"}, {"tau_end", "0.1"}});
  EXPECT_DOUBLE_EQ(t->tau(), 2.0);
  t->set_progress(-1.0);  // before learning_starts
  EXPECT_EQ(t->tau(), 2.0);
  t->set_progress(0.5);  // the geometric mean of the ends
  EXPECT_NEAR(t->tau(), std::sqrt(2.0 * 0.1), 1e-15);
  t->set_progress(0.25);  // a constant ratio per unit of progress
  const double q1 = t->tau();
  t->set_progress(0.75);
  EXPECT_NEAR(t->tau() / std::sqrt(0.2), std::sqrt(0.2) / q1, 1e-12);
  t->set_progress(1.0);
  EXPECT_EQ(t->tau(), 0.1);
  t->set_progress(3.0);
  EXPECT_EQ(t->tau(), 0.1);
  // A checkpoint restores tau exactly; the ends must be positive.
  auto u = make("exponential_anneal", {{"tau_start", "2.0"}, {"tau_end", "0.1"}});
  u->set_state(t->state());
  EXPECT_EQ(u->tau(), 0.1);
  EXPECT_THROW(make("exponential_anneal", {{"tau_end", "0"}}), BadInput);
}

TEST(Erts, Eq1Values) {
  // at d = kappa tau is mid-range; d = 0 gives tau_min; d -> inf approaches tau_max
  EXPECT_DOUBLE_EQ(ErtsTemperature::eq1(2.0, 2.0, 0.1, 2.0), 1.05);
  EXPECT_DOUBLE_EQ(ErtsTemperature::eq1(0.0, 2.0, 0.1, 2.0), 0.1);
  EXPECT_NEAR(ErtsTemperature::eq1(1e12, 2.0, 0.1, 2.0), 2.0, 1e-9);
  // d = 0.5, kappa = 0.5 on Table 2's range [0.2, 3.0]: 1.6; d = 1.5: 0.2 + 2.8 * 0.75
  EXPECT_DOUBLE_EQ(ErtsTemperature::eq1(0.5, 0.5, 0.2, 3.0), 1.6);
  EXPECT_DOUBLE_EQ(ErtsTemperature::eq1(1.5, 0.5, 0.2, 3.0), 0.2 + 2.8 * 0.75);
}

TEST(Erts, TauMaxUntilFirstObservationThenWindowMean) {
  auto t = make("erts", {{"kappa", "2.0"}, {"window", "3"}});
  EXPECT_DOUBLE_EQ(t->tau(), 2.0);
  EXPECT_TRUE(std::isnan(t->signal()));
  t->observe(1.0);
  EXPECT_DOUBLE_EQ(t->signal(), 1.0);
  EXPECT_DOUBLE_EQ(t->tau(), ErtsTemperature::eq1(1.0, 2.0, 0.1, 2.0));
  t->observe(2.0);
  EXPECT_DOUBLE_EQ(t->signal(), 1.5);
  t->observe(6.0);
  EXPECT_DOUBLE_EQ(t->signal(), 3.0);
  t->observe(4.0);  // 1.0 leaves the window: mean of 2, 6, 4
  EXPECT_DOUBLE_EQ(t->signal(), 4.0);
  t->observe(0.0);  // mean of 6, 4, 0
  EXPECT_NEAR(t->signal(), 10.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(t->tau(), ErtsTemperature::eq1(t->signal(), 2.0, 0.1, 2.0));
}

TEST(Erts, DefaultWindowIs100) {
  auto t = make("erts");
  for (int i = 0; i < 100; ++i) t->observe(1.0);
  EXPECT_DOUBLE_EQ(t->signal(), 1.0);
  for (int i = 0; i < 99; ++i) t->observe(3.0);
  EXPECT_DOUBLE_EQ(t->signal(), (1.0 + 99 * 3.0) / 100.0);
  t->observe(3.0);
  EXPECT_DOUBLE_EQ(t->signal(), 3.0);
}

TEST(Erts, AliasesAreTheSameClassWithTheSignalFixed) {
  const auto& reg = component_registry();
  for (auto [name, signal] : {std::pair<std::string, std::string>{"erts_variance", "reward_std"},
                              {"erts_advantage", "mean_abs_advantage"}}) {
    const auto& info = reg.info("temperature", name);
    EXPECT_EQ(info.alias_of, "erts");
    ParamSet p = reg.validate("temperature", cfg(name, {{"kappa", "50"}}));
    EXPECT_EQ(info.needs(p), std::vector<std::string>{signal});
    auto t = make(name, {{"kappa", "50"}});
    auto* e = dynamic_cast<ErtsTemperature*>(t.get());
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(signal_name(e->config().signal), signal);
    EXPECT_EQ(e->driven_by(), parse_signal(signal));
    // the alias fixes the signal: no key for it
    EXPECT_THROW(reg.validate("temperature", cfg(name, {{"signal", "td_error"}})), BadInput);
  }
  const auto& erts = reg.info("temperature", "erts");
  EXPECT_EQ(erts.needs(reg.validate("temperature", cfg("erts", {}))),
            std::vector<std::string>{"td_error"});
  EXPECT_EQ(erts.needs(reg.validate("temperature", cfg("erts", {{"signal", "reward_std"}}))),
            std::vector<std::string>{"reward_std"});
}

TEST(Erts, BadParametersAreBadInput) {
  const auto& reg = component_registry();
  EXPECT_THROW(reg.validate("temperature", cfg("erts", {{"kappa", "0"}})), BadInput);
  EXPECT_THROW(reg.validate("temperature", cfg("erts", {{"kappa", "-1"}})), BadInput);
  EXPECT_THROW(reg.validate("temperature", cfg("erts", {{"window", "0"}})), BadInput);
  EXPECT_THROW(reg.validate("temperature", cfg("erts", {{"signal", "loss"}})), BadInput);
  try {
    reg.validate("temperature", cfg("erts", {{"tau_min", "3.0"}, {"tau_max", "2.0"}}));
    FAIL() << "tau_min > tau_max accepted";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("m.yaml:4:7: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tau_min (3) must not exceed tau_max (2)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(make("erts", {{"tau_min", "2.5"}}), BadInput);  // default tau_max 2.0
  EXPECT_NO_THROW(make("erts", {{"tau_min", "2.0"}, {"tau_max", "2.0"}}));
}

TEST(Vdbe, Recursion) {
  auto t = make("vdbe_softmax", {{"tau_min", "0.2"}, {"tau_max", "3.0"}, {"sigma", "2.0"}},
                /*n_actions=*/3);
  auto* v = dynamic_cast<VdbeSoftmaxTemperature*>(t.get());
  ASSERT_NE(v, nullptr);
  EXPECT_DOUBLE_EQ(v->delta(), 1.0 / 3.0);  // auto: 1/|A|
  EXPECT_DOUBLE_EQ(t->tau(), 3.0);          // u0 = 1
  double u = 1.0;
  for (double d : {0.0, 1.0, 4.0, 0.5, 10.0}) {
    t->observe(d);
    u = (1.0 - 1.0 / 3.0) * u + (1.0 / 3.0) * (1.0 - std::exp(-d / 2.0));
    EXPECT_DOUBLE_EQ(v->u(), u);
    EXPECT_DOUBLE_EQ(t->tau(), 0.2 + 2.8 * u);
    EXPECT_DOUBLE_EQ(t->signal(), d);
  }
  // zero error drives u (and tau) geometrically to the bottom: u = (2/3)^n after n zeros
  auto z = make("vdbe_softmax", {}, 2);
  for (int i = 0; i < 10; ++i) z->observe(0.0);
  EXPECT_NEAR(z->tau(), 0.1 + 1.9 * std::pow(0.5, 10), 1e-15);
}

TEST(Vdbe, ExplicitDeltaAndChecks) {
  auto t = make("vdbe_softmax", {{"delta", "0.1"}, {"u0", "0"}}, 2);
  EXPECT_DOUBLE_EQ(t->tau(), 0.1);
  t->observe(1.0);
  EXPECT_DOUBLE_EQ(t->tau(), 0.1 + 1.9 * 0.1 * (1.0 - std::exp(-1.0)));
  const auto& reg = component_registry();
  EXPECT_THROW(reg.validate("temperature", cfg("vdbe_softmax", {{"delta", "1.5"}})), BadInput);
  EXPECT_THROW(reg.validate("temperature", cfg("vdbe_softmax", {{"sigma", "0"}})), BadInput);
  EXPECT_THROW(reg.validate("temperature", cfg("vdbe_softmax", {{"tau_min", "5"}})), BadInput);
  EXPECT_EQ(reg.info("temperature", "vdbe_softmax").needs(
                reg.validate("temperature", cfg("vdbe_softmax", {}))),
            std::vector<std::string>{"td_error"});
}

TEST(Registry, EveryTemperatureIsRegisteredWithDocumentedDefaults) {
  const auto& reg = component_registry();
  for (const char* n :
       {"fixed", "linear_anneal", "vdbe_softmax", "erts", "erts_variance", "erts_advantage"}) {
    ASSERT_TRUE(reg.has("temperature", n)) << n;
    for (const auto& s : reg.info("temperature", n).schema) {
      EXPECT_FALSE(s.doc.empty()) << n << "." << s.name;
      EXPECT_FALSE(s.def.empty()) << n << "." << s.name;
    }
  }
}

}  // namespace
