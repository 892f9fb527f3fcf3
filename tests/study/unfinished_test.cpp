// Unfinished trials in the report: a long trial killed mid-way leaves latest.ckpt and trial.json
// in DIR/checkpoints/<trial>/, and `erts report DIR` shows its progress and its curves so far in
// a section of their own (the walker's 20,000-episode run is reported this way while it is
// still running); once the trial is resumed to the end the section is gone.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "components/nn/checkpoint.hpp"
#include "study/store.hpp"
#include "study/unfinished.hpp"
#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;

const char* kManifest = R"yaml(study: unfinished
title: "Unfinished trials, {seeds} seeds"
base:
  env: {id: CartPole-v1}
  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 2, update_epochs: 1}
  budget: {env_steps: BUDGET}
design: {type: variants, variants: {"Long run": {}}}
seeds: 1
eval: {every: 0}
metrics: ["best_rolling_mean(10, return)", "steps_to_best_rolling_mean(10, return)"]
report:
  tables:
    - name: long
      rows: variant
      columns: [{metric: "best_rolling_mean(10, return)", label: "Best rolling-10"}]
  plots:
    - {type: learning_curve, curve: return}
)yaml";

std::string manifest_with(std::int64_t budget) {
  std::string m = kManifest;
  m.replace(m.find("BUDGET"), 6, std::to_string(budget));
  return m;
}

// Starts `erts run` in a session of its own, waits until a trial has a latest checkpoint with
// some episodes in it, then SIGKILLs the whole session (the run and its workers).
bool run_until_checkpointed(const std::string& manifest, const std::string& out) {
  const auto has_episodes = [&] {
    std::error_code ec;
    if (!fs::is_directory(out + "/checkpoints", ec)) return false;
    for (const auto& e : fs::recursive_directory_iterator(out + "/checkpoints", ec))
      if (e.path().filename() == "latest.ckpt") {
        try {
          const erts::nn::CheckpointReader r(e.path().string());
          if (r.has("log/return/y") && r.size("log/return/y") >= 20) return true;
        } catch (const std::exception&) {  // being renamed into place
        }
      }
    return false;
  };
  return erts_test::run_erts_until({"run", manifest, "--out", out, "--jobs", "1",
                                    "--checkpoint-every", "0"},
                                   has_episodes, 120.0);
}

TEST(Unfinished, AKilledTrialIsReportedFromItsCheckpointUntilResumed) {
  const fs::path dir = erts_test::fresh_dir("unfinished");
  fs::create_directories(dir);
  const std::string manifest = (dir / "m.yaml").string(), out = (dir / "out").string();
  std::ofstream(manifest) << manifest_with(100000);
  ASSERT_TRUE(run_until_checkpointed(manifest, out)) << "no checkpoint with 20 episodes in 120 s";

  // What the checkpoint holds, read directly.
  fs::path ckpt;
  for (const auto& e : fs::recursive_directory_iterator(out + "/checkpoints"))
    if (e.path().filename() == "latest.ckpt") ckpt = e.path();
  ASSERT_FALSE(ckpt.empty());
  const erts::nn::CheckpointReader r(ckpt.string());
  const std::int64_t steps = r.read_int("runner/env_steps");
  const std::size_t episodes = r.size("log/return/y");
  const auto meta = nlohmann::json::parse(erts_test::slurp(ckpt.parent_path() / "trial.json"));
  EXPECT_EQ(meta.at("cell"), "Long run");
  EXPECT_EQ(meta.at("seed"), 0);
  EXPECT_EQ(meta.at("trial_id"), ckpt.parent_path().filename().string());

  // The loader: one unfinished trial, the checkpoint's curves and counts.
  const erts::StudyResults stored = erts::study::load_results(out);
  EXPECT_TRUE(stored.trials.empty());
  std::ostringstream warn;
  const auto u = erts::study::load_unfinished(out, stored, warn);
  ASSERT_EQ(u.size(), 1u) << warn.str();
  EXPECT_EQ(u[0].trial.cell, "Long run");
  EXPECT_EQ(u[0].trial.status, "unfinished");
  EXPECT_EQ(u[0].trial.env_steps, steps);
  ASSERT_NE(u[0].trial.log.find("return"), nullptr);
  EXPECT_EQ(u[0].trial.log.find("return")->y.size(), episodes);
  EXPECT_EQ(warn.str(), "");

  // The report: its own section, the progress row, a table and a curve over the trials so far.
  const auto rep = erts_test::run_erts("report " + erts_test::q(out));
  ASSERT_EQ(rep.rc, 0) << rep.err;
  const std::string md = erts_test::slurp(out + "/report.md");
  EXPECT_NE(md.find("0 trials, 0 finished, 0 failed, 1 unfinished (checkpointed, below)"), std::string::npos) << md;
  EXPECT_NE(md.find("## Unfinished trials"), std::string::npos);
  EXPECT_NE(md.find("# Unfinished trials, 1 seeds"), std::string::npos) << md;  // the title counts it
  EXPECT_NE(md.find("No trial has finished yet"), std::string::npos) << md;
  const std::string row = "| Long run | 0 | `" + meta.at("trial_id").get<std::string>() + "` | " +
                          std::to_string(steps) + " | " + std::to_string(episodes) + " | ";
  EXPECT_NE(md.find(row), std::string::npos) << md;
  // The checkpoint's wall time so far, in the row after the checkpoint's time.
  EXPECT_GT(u[0].trial.wall_s, 0.0);
  EXPECT_NE(md.find(" | wall s so far |"), std::string::npos) << md;
  EXPECT_NE(md.find("(unfinished trials, so far)"), std::string::npos) << md;
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_NE(md.find("](plots/unfinished_"), std::string::npos) << md;
  }

  // `erts status`: the trial counted as checkpointed and listed with how far it got.
  const auto st = erts_test::run_erts("status " + erts_test::q(out));
  ASSERT_EQ(st.rc, 0) << st.err;
  EXPECT_NE(st.out.find("  checkpointed 1 "), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("  not started  0\n"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("  Long run seed 0 (" + meta.at("trial_id").get<std::string>() + "): " +
                        std::to_string(steps) + " env steps, " + std::to_string(episodes) +
                        " episodes, checkpoint written "),
            std::string::npos)
      << st.out;
  EXPECT_NE(st.out.find(" s of wall time so far\n"), std::string::npos) << st.out;

  // A corrupt checkpoint is skipped with a warning naming it, and the report still writes.
  {
    const std::string bytes = erts_test::slurp(ckpt);
    const fs::path copy = fs::path(out) / "checkpoints" / "0000000000000000";
    fs::create_directories(copy);
    fs::copy_file(ckpt.parent_path() / "trial.json", copy / "trial.json");
    std::ofstream(copy / "latest.ckpt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    std::ostringstream w2;
    EXPECT_EQ(erts::study::load_unfinished(out, stored, w2).size(), 1u);
    EXPECT_NE(w2.str().find("0000000000000000/latest.ckpt: not readable"), std::string::npos) << w2.str();
    fs::remove_all(copy);
  }

  // Resumed to the end: stored as done, and the section is gone.
  const auto rest = erts_test::run_erts("run " + erts_test::q(manifest) + " --out " + erts_test::q(out) +
                                        " --jobs 1 --checkpoint-every 0");
  ASSERT_EQ(rest.rc, 0) << rest.err;
  const std::string md2 = erts_test::slurp(out + "/report.md");
  EXPECT_EQ(md2.find("## Unfinished trials"), std::string::npos);
  EXPECT_NE(md2.find("1 trials, 1 finished, 0 failed; "), std::string::npos) << md2;
  fs::remove_all(dir);
}

// A finished trial's checkpoint directory keeps trial.json and best.ckpt, but has no
// latest.ckpt, so it is never shown as unfinished.
TEST(Unfinished, AFinishedTrialIsNotUnfinished) {
  const fs::path dir = erts_test::fresh_dir("unfinished_done");
  fs::create_directories(dir);
  const std::string manifest = (dir / "m.yaml").string(), out = (dir / "out").string();
  std::ofstream(manifest) << manifest_with(4096);
  const auto run = erts_test::run_erts("run " + erts_test::q(manifest) + " --out " + erts_test::q(out) +
                                       " --jobs 1 --checkpoint-every 0");
  ASSERT_EQ(run.rc, 0) << run.err;
  const erts::StudyResults stored = erts::study::load_results(out);
  ASSERT_EQ(stored.trials.size(), 1u);
  const fs::path cdir = fs::path(out) / "checkpoints" / stored.trials[0].trial_id;
  EXPECT_TRUE(fs::exists(cdir / "trial.json"));
  EXPECT_FALSE(fs::exists(cdir / "latest.ckpt"));
  std::ostringstream warn;
  EXPECT_TRUE(erts::study::load_unfinished(out, stored, warn).empty());
  const std::string md = erts_test::slurp(out + "/report.md");
  EXPECT_EQ(md.find("## Unfinished trials"), std::string::npos);
  EXPECT_NE(md.find("1 trials, 1 finished, 0 failed; "), std::string::npos) << md;
  fs::remove_all(dir);
}

}  // namespace
