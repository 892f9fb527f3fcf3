// PPO with torso conv on CarRacing-v3's pixels (render fast, grayscale, resized to 48 x 48: a
// twelfth of the full 96 x 96 x 3 frame, so the test stays short under the sanitizers), with a
// fixed temperature and with per-state ERTS on the encoder's latent: short trials run, their
// curves and parameters are finite, and a second run, checkpointing every iteration and killed
// once a checkpoint exists, resumes to the first run's digests (the encoder and its Adam state,
// the latent world model and uncertainty net are in the checkpoint; the trial the kill does not
// reach runs whole). A torso conv on a flat observation is refused with the env's shape. dqn
// (a linear Q head) and grpo (a linear logit layer) on the encoder run deterministically.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;
using erts_test::q;

const char* kManifest = R"(study: ppo-conv
base:
  env: {id: CarRacing-v3, render: fast, grayscale: true, resize: 48}
  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 4, update_epochs: 2}
  torso: {type: conv, features: 64}
  budget: {env_steps: 512}
design:
  type: variants
  variants:
    "conv": {}
    "conv + per-state ERTS on the latent":
      {temperature: {type: erts_per_state, tau_min: 0.5, tau_max: 1.5, kappa: 0.5},
       world_model: {type: dynamics, width: 32}, uncertainty: {type: state_uncertainty_net, width: 32}}
seeds: 1
eval: {every: 0}
metrics: [mean(return)]
)";

TEST(PpoConv, RunsDeterministicallyAndResumesExactly) {
  const fs::path dir = erts_test::fresh_dir("ppo_conv");
  fs::create_directories(dir);
  const std::string m = (dir / "m.yaml").string();
  std::ofstream(m) << kManifest;
  auto a = erts_test::run_erts("run " + q(m) + " --out " + q((dir / "a").string()) + " --jobs 2");
  ASSERT_EQ(a.rc, 0) << a.err;
  const auto da = erts_test::digests((dir / "a").string());
  ASSERT_EQ(da.size(), 2u);
  for (const auto& [k, v] : da) EXPECT_NE(v, "failed") << k;
  // The per-state temperature learned on the latent: its world model's loss and a spread of
  // tau(s) over the rollout's states.
  for (const auto& t : erts::study::load_results((dir / "a").string()).trials) {
    if (t.cell == "conv") continue;
    const auto* loss = t.log.find("model_loss");
    const auto* spread = t.log.find("tau_s_std");
    ASSERT_TRUE(loss && spread && !loss->y.empty() && !spread->y.empty());
    EXPECT_GT(spread->y.back(), 0.0);
    for (double v : loss->y) EXPECT_TRUE(std::isfinite(v));
  }
  // Another run, checkpointing every iteration, killed once a checkpoint exists (polled: a
  // sanitizer build is slow), resumed: the first run's digests, the killed trial's and the
  // other's, which runs whole with checkpoints.
  const std::string c = (dir / "c").string();
  const std::string run_c = "run " + q(m) + " --out " + q(c) + " --jobs 1 --checkpoint-every 0";
  const bool had_checkpoint = erts_test::run_erts_until(
      {"run", m, "--out", c, "--jobs", "1", "--checkpoint-every", "0"},
      [&] {
        std::error_code ec;
        for (const auto& e : fs::recursive_directory_iterator(c + "/checkpoints", ec))
          if (e.path().filename() == "latest.ckpt") return true;
        return false;
      },
      600);
  const auto rest = erts_test::run_erts(run_c);
  ASSERT_EQ(rest.rc, 0) << rest.err;
  EXPECT_EQ(erts_test::digests(c), da);
  EXPECT_TRUE(had_checkpoint) << "no kill landed while a checkpoint existed: the resume was not tested";
  fs::remove_all(dir);
}

// DQN with torso conv on CarRacing-v3's discrete actions (48 x 48 grayscale, render fast): the
// encoder and its target copy train, deterministically.
// Runs the manifest `text` (one trial) twice into fresh folders: the trial finishes, with the
// same digest both times and at least `min_loss_points` loss points, each finite.
void expect_a_deterministic_trial(const std::string& name, const std::string& text,
                                  std::size_t min_loss_points) {
  const fs::path dir = erts_test::fresh_dir(name);
  fs::create_directories(dir);
  const std::string m = (dir / "m.yaml").string();
  std::ofstream(m) << text;
  auto a = erts_test::run_erts("run " + q(m) + " --out " + q((dir / "a").string()) + " --jobs 1");
  ASSERT_EQ(a.rc, 0) << a.err;
  auto b = erts_test::run_erts("run " + q(m) + " --out " + q((dir / "b").string()) + " --jobs 1");
  ASSERT_EQ(b.rc, 0) << b.err;
  const auto da = erts_test::digests((dir / "a").string());
  ASSERT_EQ(da.size(), 1u);
  EXPECT_NE(da.begin()->second, "failed");
  EXPECT_EQ(da, erts_test::digests((dir / "b").string()));
  const auto r = erts::study::load_results((dir / "a").string());
  const auto* loss = r.trials.at(0).log.find("loss");
  ASSERT_TRUE(loss && loss->y.size() >= min_loss_points);
  for (double v : loss->y) EXPECT_TRUE(std::isfinite(v));
  fs::remove_all(dir);
}

TEST(DqnConv, RunsDeterministically) {
  expect_a_deterministic_trial("dqn_conv", R"(study: dqn-conv
base:
  env: {id: CarRacing-v3, continuous: false, render: fast, grayscale: true, resize: 48, frame_stack: 2}
  agent: {type: dqn, learning_starts: 200, batch: 16, target_update: 100, train_freq: 4}
  torso: {type: conv, features: 64}
  replay: {type: uniform, capacity: 1000}
  temperature: {type: fixed, tau: 1.0}
  budget: {env_steps: 800}
design: {type: variants, variants: {"dqn conv": {}}}
seeds: 1
eval: {every: 0}
metrics: [mean(return)]
)", 1);
}

// grpo takes any feed-forward torso: its policy on the conv encoder (a linear logit layer).
TEST(GrpoConv, RunsDeterministically) {
  expect_a_deterministic_trial("grpo_conv", R"(study: grpo-conv
base:
  env: {id: CarRacing-v3, continuous: false, render: fast, grayscale: true, resize: 48,
        frame_stack: 2, max_episode_steps: 40}
  agent: {type: grpo, group_size: 2, minibatch: 32, epochs: 2}
  torso: {type: conv, features: 64}
  temperature: {type: fixed, tau: 1.0}
  budget: {iterations: 3}
design: {type: variants, variants: {"grpo conv": {}}}
seeds: 1
eval: {every: 0}
metrics: [mean(return)]
)", 3);
}

// Runs kManifest edited by `edit` and expects the run to fail with `message` (stderr or report).
void expect_refused(const std::string& tag, const std::function<void(std::string&)>& edit,
                    const std::string& message) {
  const fs::path dir = erts_test::fresh_dir(tag);
  fs::create_directories(dir);
  const std::string m = (dir / "m.yaml").string();
  std::string text = kManifest;
  edit(text);
  std::ofstream(m) << text;
  auto r = erts_test::run_erts("run " + q(m) + " --out " + q((dir / "a").string()) + " --jobs 2");
  EXPECT_NE(r.rc, 0);
  const std::string all = r.err + erts_test::slurp((dir / "a" / "report.md").string());
  EXPECT_NE(all.find(message), std::string::npos) << all;
  fs::remove_all(dir);
}

TEST(PpoConv, NormalisedPixelsAreRefused) {
  expect_refused("ppo_conv_norm",
                 [](std::string& t) { t.replace(t.find("  torso:"), 0, "  normalize: {type: running}\n"); },
                 "torso conv scales its input itself");
}

TEST(PpoConv, AFlatObservationIsRefused) {
  expect_refused("ppo_conv_flat",
                 [](std::string& t) {
                   const std::string env = "CarRacing-v3, render: fast, grayscale: true, resize: 48";
                   t.replace(t.find(env), env.size(), "CartPole-v1");
                 },
                 "torso conv needs image observations (a Box of shape H x W x C), got 1 dimension(s)");
}

}  // namespace

