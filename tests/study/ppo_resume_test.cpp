// A long ppo trial killed mid-way (SIGKILL, several times) resumes from its latest checkpoint
// and ends with the same digest as an unbroken run: networks, Adam, normaliser, every random
// stream, the rollout ring and sum tree (prioritized, K = 2), the LSTM states, the curves and
// the evaluation schedule and a learning temperature (erts_per_state: its world model, ring
// and uncertainty net) are saved, and each env is rebuilt by replaying its episode's
// actions from its reset generator (BipedalWalker-v3: a Box2D world cannot be saved).
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <optional>
#include <span>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "components/nn/checkpoint.hpp"
#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;

const char* kManifest = R"(study: ppo-resume
base:
  env: {id: CartPole-v1}
  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 2, update_epochs: 2}
  budget: {env_steps: 40960}
design:
  type: variants
  variants:
    "lstm prioritized K=2 cartpole":
      {torso: {type: lstm, hidden: 16}, replay: {type: prioritized}, agent.replay_rollouts: 2,
       entropy: {type: tau_coupled}, temperature: {type: erts, signal: td_error, window: 5}}
    "per-state erts pendulum":
      {env: {id: Pendulum-v1}, normalize: {type: running}, budget.env_steps: 20480,
       temperature: {type: erts_per_state, kappa: 0.5, tau_min: 0.5, tau_max: 1.5},
       world_model: {type: dynamics, width: 16}, uncertainty: {type: state_uncertainty_net, width: 16}}
    "mlp normalized walker":
      {env: {id: BipedalWalker-v3}, normalize: {type: running}, budget.env_steps: 20480,
       agent.num_steps: 256}
seeds: 1
eval: {every: 4096, episodes: 1, policy: behaviour}
metrics: [peak(eval_return)]
)";

// Writes `text` to dir/m.yaml and runs it unbroken into dir/unbroken (no checkpoint written);
// returns the manifest's path.
fs::path manifest_run_unbroken(const fs::path& dir, const std::string& text) {
  fs::create_directories(dir);
  const fs::path manifest = dir / "m.yaml";
  std::ofstream(manifest) << text;
  const auto whole = erts_test::run_erts("run " + erts_test::q(manifest.string()) + " --out " +
                                         erts_test::q((dir / "unbroken").string()) +
                                         " --jobs 2 --checkpoint-every 1000");
  EXPECT_EQ(whole.rc, 0) << whole.err;
  return manifest;
}

TEST(PpoResume, SigkilledTrialsResumeToTheUnbrokenDigests) {
  const fs::path dir = erts_test::fresh_dir("ppo_resume");
  const fs::path manifest = manifest_run_unbroken(dir, kManifest);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string a = (dir / "unbroken").string(), b = (dir / "killed").string();

  // Kill the same study several times, each time once it has written a checkpoint since it
  // (re)started (polled: a fixed delay can land before the first checkpoint on a slow build, or
  // after the end on a fast one), resuming each time, checkpointing every iteration.
  const std::vector<std::string> run_b_args = {"run", manifest.string(), "--out", b, "--jobs", "2",
                                               "--checkpoint-every", "0"};
  const std::string run_b = "run " + erts_test::q(manifest.string()) + " --out " + erts_test::q(b) +
                            " --jobs 2 --checkpoint-every 0";
  int resumed_from_checkpoint = 0;
  // Each trial's latest checkpoint and how far it is (runner/env_steps; -1 while being renamed
  // into place): a fresh checkpoint is one further than at the (re)start. File times cannot
  // tell (the kernel stamps a new file with its coarse clock).
  const auto checkpoints = [&] {
    std::map<std::string, std::int64_t> steps;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(b + "/checkpoints", ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->path().filename() == "latest.ckpt") {
        try {
          steps[it->path().string()] =
              erts::nn::CheckpointReader(it->path().string()).read_int("runner/env_steps");
        } catch (const std::exception&) {
          steps[it->path().string()] = -1;
        }
      }
    return steps;
  };
  for (int round = 0; round < 4; ++round) {
    const auto at_start = checkpoints();
    const auto fresh_checkpoint = [&] {
      for (const auto& [path, steps] : checkpoints()) {
        const auto before = at_start.find(path);
        if (steps >= 0 && (before == at_start.end() || steps > before->second)) return true;
      }
      return false;
    };
    erts_test::run_erts_until(run_b_args, fresh_checkpoint, 120.0);
    for (const auto& e : fs::recursive_directory_iterator(b + "/checkpoints"))
      if (e.path().filename() == "latest.ckpt") ++resumed_from_checkpoint;
  }
  const auto rest = erts_test::run_erts(run_b);
  ASSERT_EQ(rest.rc, 0) << rest.err;
  EXPECT_GT(resumed_from_checkpoint, 0) << "no kill landed while a checkpoint existed";
  const auto da = erts_test::digests(a), db = erts_test::digests(b);
  EXPECT_EQ(da.size(), 3u);
  EXPECT_EQ(da, db);
  // A finished trial leaves no latest (or previous) checkpoint, and keeps its best policy.
  for (const auto& e : fs::recursive_directory_iterator(b + "/checkpoints")) {
    EXPECT_NE(e.path().filename(), "latest.ckpt") << e.path();
    EXPECT_NE(e.path().filename(), "previous.ckpt") << e.path();
  }
  fs::remove_all(dir);
}

// SIGINT (Ctrl-C, or Slurm's SIGTERM) lets the trials in flight write a last checkpoint: a ppo
// trial checkpoints at its iteration's end and stops, a dqn trial (no checkpoints) stops at
// once; nothing half-done is stored, and the rerun resumes to the unbroken digests.
// The budgets keep both trials running for many checkpoint intervals after the first checkpoint
// on the fastest build (Release); under the sanitizers, which run these loops several times
// slower, a quarter of them keeps the same margin.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kStopBudgetDivisor = 4;
#else
constexpr int kStopBudgetDivisor = 1;
#endif
const std::string kStopManifest = R"(study: ppo-stop
base:
  env: {id: CartPole-v1}
  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 2, update_epochs: 2}
  budget: {env_steps: )" + std::to_string(300000 / kStopBudgetDivisor) + R"(}
design:
  type: variants
  variants:
    "ppo mlp": {}
    "dqn":
      {agent: {type: dqn, lr: 1e-3, gamma: 0.99, batch: 32, target_update: 500,
               learning_starts: 500, train_freq: 1},
       torso: {type: mlp, width: 32, depth: 2}, replay: {type: uniform, capacity: 5000},
       temperature: {type: fixed, tau: 1.0}, budget.env_steps: )" +
                                  std::to_string(100000 / kStopBudgetDivisor) + R"(}
seeds: 1
eval: {every: 0}
metrics: [final(episode_return)]
)";

// The checkpoint at `path` rewritten with its double entry `key` set to `value` (every other
// entry as it was, whatever its type).
void set_checkpoint_double(const fs::path& path, const std::string& key, double value) {
  const erts::nn::CheckpointReader r(path.string());
  erts::nn::CheckpointWriter w;
  for (const auto& n : r.names()) {
    const std::size_t k = r.size(n);
    if (n == key) {
      w.add(n, std::span<const double>(&value, 1));
      continue;
    }
    try {
      std::vector<float> v(k);
      r.read(n, std::span<float>(v));
      w.add(n, std::span<const float>(v));
      continue;
    } catch (const erts::nn::CheckpointError&) {
    }
    try {
      std::vector<double> v(k);
      r.read(n, std::span<double>(v));
      w.add(n, std::span<const double>(v));
      continue;
    } catch (const erts::nn::CheckpointError&) {
    }
    std::vector<std::int64_t> v(k);
    r.read(n, std::span<std::int64_t>(v));
    w.add(n, std::span<const std::int64_t>(v));
  }
  w.write(path.string());
}

TEST(PpoResume, SigintWritesALastCheckpointAndTheRerunResumesFromIt) {
  const fs::path dir = erts_test::fresh_dir("ppo_stop");
  const fs::path manifest = manifest_run_unbroken(dir, kStopManifest);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string a = (dir / "unbroken").string(), b = (dir / "stopped").string();

  // Checkpoints every 0.5 s; SIGINT once the ppo trial has written its first. The checkpoint left
  // behind must be the one the signal asked for, which says so itself (runner/stop_requested):
  // a file's modification time cannot tell (a new file's is the kernel's coarse clock, which
  // can read earlier than a signal sent a moment before the write).
  std::optional<fs::path> ckpt;
  std::int64_t steps_before = 0;
  const auto first_checkpoint = [&] {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(b + "/checkpoints", ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->path().filename() == "latest.ckpt") {
        try {
          steps_before = erts::nn::CheckpointReader(it->path().string()).read_int("runner/env_steps");
        } catch (const std::exception&) {
          return false;  // being renamed into place
        }
        ckpt = it->path();
        return true;
      }
    return false;
  };
  const auto s = erts_test::run_erts_signalled(
      {"run", manifest.string(), "--out", b, "--jobs", "2", "--checkpoint-every", "0.5"},
      first_checkpoint, SIGINT, 300.0, 120.0);
  ASSERT_TRUE(s.ready) << "no checkpoint appeared (or the study ended first): " << s.err;
  EXPECT_TRUE(WIFSIGNALED(s.status) && WTERMSIG(s.status) == SIGINT) << s.status << "\n" << s.err;
  EXPECT_NE(s.err.find("erts: stopping: the 2 trial(s) in flight write a checkpoint"),
            std::string::npos) << s.err;
  EXPECT_NE(s.err.find("interrupted: 0 of 2 trials stored"), std::string::npos) << s.err;
  ASSERT_TRUE(ckpt && fs::exists(*ckpt)) << "the ppo trial's checkpoint is gone";
  const erts::nn::CheckpointReader last(ckpt->string());
  EXPECT_EQ(last.read_int("runner/stop_requested"), 1) << "the checkpoint left is not the final one";
  const std::int64_t final_steps = last.read_int("runner/env_steps");
  EXPECT_GT(final_steps, steps_before);
  // erts run says, per trial in flight, what it left for the rerun.
  EXPECT_NE(s.err.find("erts:   ppo mlp seed 0: final checkpoint written at " +
                       std::to_string(final_steps) + " env steps (the rerun resumes from its "
                       "checkpoint at " + std::to_string(final_steps) + " env steps)"),
            std::string::npos) << s.err;
  EXPECT_NE(s.err.find("erts:   dqn seed 0: stopped before writing a checkpoint; the rerun starts "
                       "it from the beginning"),
            std::string::npos) << s.err;
  std::size_t checkpoints = 0;
  for (const auto& e : fs::recursive_directory_iterator(b + "/checkpoints"))
    if (e.path().filename() == "latest.ckpt") ++checkpoints;
  EXPECT_EQ(checkpoints, 1u) << "dqn writes no checkpoint";
  EXPECT_EQ(erts_test::stored_rows(b), 0u) << "a stopped trial is neither done nor failed";

  // The checkpoint carries the trial's wall time so far, and the resumed trial's stored wall
  // time counts it: made 10^5 s here, so that the rerun's own seconds cannot account for it.
  double wall_before = 0;
  last.read("runner/wall_s", std::span<double>(&wall_before, 1));
  EXPECT_GT(wall_before, 0.0);
  set_checkpoint_double(*ckpt, "runner/wall_s", 1e5);
  const auto rest = erts_test::run_erts("run " + erts_test::q(manifest.string()) + " --out " +
                                        erts_test::q(b) + " --jobs 2 --checkpoint-every 1000");
  ASSERT_EQ(rest.rc, 0) << rest.err;
  EXPECT_NE(rest.err.find("erts: ppo mlp seed 0 resumes from its checkpoint at " +
                          std::to_string(final_steps) + " env steps"),
            std::string::npos) << rest.err;
  EXPECT_EQ(erts_test::digests(a), erts_test::digests(b));
  for (const auto& t : erts::study::load_results(b).trials) {
    if (t.cell != "ppo mlp") continue;
    EXPECT_GE(t.wall_s, 1e5) << "the resumed trial's wall time is its last run's only";
  }
  fs::remove_all(dir);
}

}  // namespace
