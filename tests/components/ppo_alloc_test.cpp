// ppo's rollout allocates nothing on the heap per env step (docs/performance.md): after a
// warm-up rollout, no heap allocation between two consecutive env steps of one rollout, for
// the mlp and lstm torsos, discrete (CartPole-v1) and continuous (Pendulum-v1, with
// normalize running). Measured through the context's on_env_steps, which ppo calls after every
// env step: the interval between two calls covers one env step and everything ppo does for it
// (the networks' forward pass for the next step, sampling, log-probs, normalisation, storing
// the transition). Excluded: intervals in which an episode ended (the per-episode curves grow,
// the env resets, a truncation is bootstrapped) and those in which an update ran (between the
// last step of a rollout and the first of the next). Every heap allocation of the process is
// counted (tests/common/alloc_counter.hpp).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "components/agents/agent.hpp"
#include "components/registry.hpp"
#include "envs/registry.hpp"
#include "envs/rng/seed_sequence.hpp"
#include "tests/components/dqn_test_context.hpp"

#include "tests/common/alloc_counter.hpp"

namespace erts {
namespace {

using erts::testing::heap_allocations;

// A TrialContext whose on_env_steps allocates nothing itself and counts the allocations
// since its previous call (TestContext records every call in a growing vector, which would
// be counted).
class AllocContext final : public TrialContext {
 public:
  AllocContext(TrialConfig config, std::int64_t budget, std::int64_t per_iter)
      : config_(std::move(config)), root_(1), budget_(budget), per_iter_(per_iter) {
    apply_role_defaults(config_, component_registry());  // as the runner does
  }

  const TrialConfig& config() const override { return config_; }
  const ComponentRegistry& registry() const override { return component_registry(); }
  std::unique_ptr<envs::Env> make_env() const override {
    const ComponentConfig& e = config_.at("env");
    return erts::testing::classic_envs().make(e.type, e.params, "test");
  }
  rng::Generator stream(Stream s) const override {
    return rng::Generator(root_.child(static_cast<std::uint32_t>(s)));
  }
  TrialLog& log() override { return log_; }
  bool on_env_steps(std::int64_t total, Agent&) override {
    const long now = heap_allocations();
    if (!lengths_) lengths_ = log_.find("length");  // created by train() before the rollout
    const std::size_t episodes = lengths_ ? lengths_->x.size() : 0;
    const bool after_update = prev_total_ > 0 && prev_total_ % per_iter_ == 0;
    const bool warm_up = total <= per_iter_;
    if (prev_total_ > 0 && !warm_up && !after_update && episodes == prev_episodes_) {
      ++measured;
      const long n = now - prev_count_;
      if (n > 0) {
        if (allocating == 0) first_allocating_step = total;
        ++allocating;
        allocations += n;
      }
    }
    prev_total_ = total;
    prev_episodes_ = episodes;
    prev_count_ = heap_allocations();  // this call's own work is not counted
    return total < budget_;
  }
  bool on_iteration(std::int64_t, std::int64_t total, Agent&) override { return total < budget_; }

  long measured = 0;       // intervals measured
  long allocating = 0;     // of which allocated
  long allocations = 0;    // allocations in those
  std::int64_t first_allocating_step = -1;

 private:
  TrialConfig config_;
  rng::SeedSequence root_;
  std::int64_t budget_, per_iter_;
  TrialLog log_;
  const Series* lengths_ = nullptr;
  std::int64_t prev_total_ = 0;
  std::size_t prev_episodes_ = 0;
  long prev_count_ = 0;
};

struct Case {
  const char* name;
  const char* env;
  const char* torso;
  bool normalize;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class PpoRolloutAllocations : public ::testing::TestWithParam<Case> {};

TEST_P(PpoRolloutAllocations, NoHeapAllocationPerEnvStep) {
  const Case& c = GetParam();
  const bool lstm = std::string(c.torso) == "lstm";
  const int N = 2, T = 64, iters = 3;
  const std::int64_t per_iter = N * T, budget = per_iter * iters;
  std::vector<std::pair<std::string, std::string>> kv = {
      {"env.type", c.env},
      {"agent.type", "ppo"},
      {"agent.num_envs", std::to_string(N)},
      {"agent.num_steps", std::to_string(T)},
      {"agent.num_minibatches", lstm ? "2" : "4"},
      {"agent.update_epochs", "2"},
      {"torso.type", c.torso},
      {"budget.env_steps", std::to_string(budget)}};
  if (lstm) kv.push_back({"torso.hidden", "32"});
  if (c.normalize) kv.push_back({"normalize.type", "running"});
  AllocContext ctx(erts::testing::make_config(kv), budget, per_iter);
  auto agent = component_registry().make<Agent>("agent", ctx.config().at("agent"), {});
  agent->train(ctx);

  // Enough steps were measured for the check to mean something (CartPole and Pendulum
  // episodes are longer than a few steps, so most intervals qualify).
  EXPECT_GT(ctx.measured, per_iter);
  EXPECT_EQ(ctx.allocating, 0) << ctx.allocations << " heap allocations in " << ctx.allocating
                               << " of " << ctx.measured
                               << " measured env-step intervals; first before env step "
                               << ctx.first_allocating_step;
}

INSTANTIATE_TEST_SUITE_P(
    Ppo, PpoRolloutAllocations,
    ::testing::Values(Case{"CartPoleMlp", "CartPole-v1", "mlp", false},
                      Case{"CartPoleLstm", "CartPole-v1", "lstm", false},
                      Case{"PendulumMlp", "Pendulum-v1", "mlp", true},
                      Case{"PendulumLstm", "Pendulum-v1", "lstm", true}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(PpoRolloutAllocations, CounterSeesAllocationsBetweenSteps) {
  // The context must see an allocation made between two env steps, or the test above proves
  // nothing.
  AllocContext ctx(TrialConfig{}, 1000, 10);
  struct Dummy final : Agent {
    void train(TrialContext&) override {}
    int act(std::span<const float>, bool, rng::Generator&) override { return 0; }
    std::vector<double> parameters() const override { return {}; }
  } dummy;
  for (std::int64_t t = 1; t <= 30; ++t) {
    if (t == 25) {
      std::vector<int>* v = new std::vector<int>(10);
      delete v;
    }
    ctx.on_env_steps(t, dummy);
  }
  EXPECT_EQ(ctx.allocating, 1);
  EXPECT_EQ(ctx.first_allocating_step, 25);
}

}  // namespace
}  // namespace erts
