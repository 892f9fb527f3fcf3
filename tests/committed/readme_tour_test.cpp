// The README's five-minute tour, run as a reader would run it: every `build/erts` and `cp`
// command of its sh blocks, in order, in a temporary folder holding the repository's
// manifests, with `--seeds 2` added to each run so that it takes seconds. The tour's edits
// (the YAML fragments of steps 3 and 4) are made here and must still be the README's words;
// step 5's Ctrl-C is a SIGINT once the first trial is stored. A README edit that breaks a
// command, or a change that breaks what the tour says happens, fails here.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;
using erts_test::q;

// The tour's shell commands (the sh blocks between "## A five-minute tour" and the next "## "),
// each without its trailing comment.
std::vector<std::string> tour_commands(const std::string& readme) {
  const auto from = readme.find("## A five-minute tour");
  const auto to = readme.find("\n## ", from + 1);
  std::istringstream in(readme.substr(from, to - from));
  std::vector<std::string> out;
  bool sh = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      sh = line == "```sh";
      continue;
    }
    if (!sh) continue;
    if (const auto hash = line.find(" #"); hash != std::string::npos) line.erase(hash);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

TEST(ReadmeTour, EveryCommandRunsAndDoesWhatTheTourSays) {
  const fs::path src = ERTS_SOURCE_DIR;
  const std::string readme = erts_test::slurp(src / "README.md");
  const auto cmds = tour_commands(readme);
  ASSERT_EQ(cmds.size(), 6u) << "the tour's commands changed: update this test with them";
  const std::vector<std::string> want = {
      "build/erts run manifests/table1_cartpole_dqn.yaml --out out/tour",
      "cp manifests/table1_cartpole_dqn.yaml my_table1.yaml",
      "build/erts explain my_table1.yaml",
      "build/erts run my_table1.yaml --out out/tour",
      "build/erts run manifests/kappa_sweep.yaml --out out/kappa",
      "build/erts run manifests/kappa_sweep.yaml --out out/kappa"};
  EXPECT_EQ(cmds, want);
  // The edits the tour asks for, as it words them.
  const std::string variant = "\"ERTS, prioritized replay\": {replay: {type: prioritized, alpha: 0.6}}";
  const std::string baseline = "baseline: \"ERTS (kappa=2.0)\"";
  ASSERT_NE(readme.find(variant), std::string::npos);
  ASSERT_NE(readme.find(baseline), std::string::npos);

  const fs::path dir = erts_test::fresh_dir("readme_tour");
  fs::create_directories(dir);
  fs::create_directory_symlink(src / "manifests", dir / "manifests");
  const std::string cd = "cd " + q(dir.string()) + " && ";
  auto run = [&](const std::string& cmd) {
    std::string args = cmd.substr(std::string("build/erts ").size());
    if (args.rfind("run ", 0) == 0) args += " --seeds 2 --jobs 2";
    const std::string line = cd + q(ERTS_BINARY) + " " + args + " >" + q((dir / "out.txt").string()) +
                             " 2>" + q((dir / "err.txt").string());
    const int st = std::system(line.c_str());
    return std::pair{WIFEXITED(st) ? WEXITSTATUS(st) : -1,
                     erts_test::slurp(dir / "out.txt") + erts_test::slurp(dir / "err.txt")};
  };

  // 1-2: a small study and its report.
  auto [rc, text] = run(cmds[0]);
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("12 trial(s) to run"), std::string::npos) << text;
  for (const char* f : {"out/tour/report.md", "out/tour/tables/trials.csv", "out/tour/plots"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const std::string report = erts_test::slurp(dir / "out/tour/report.md");
  auto [rrc, rtext] = run("build/erts report out/tour");
  EXPECT_EQ(rrc, 0) << rtext;
  EXPECT_EQ(erts_test::slurp(dir / "out/tour/report.md"), report) << "erts report regenerates it";

  // 3: copy, add one variant, explain, run: only the new cell's trials.
  ASSERT_EQ(std::system((cd + cmds[1]).c_str()), 0);
  std::string m = erts_test::slurp(dir / "my_table1.yaml");
  const auto variants = m.find("  variants:\n");
  ASSERT_NE(variants, std::string::npos);
  m.insert(variants + 12, "    " + variant + "\n");
  std::ofstream(dir / "my_table1.yaml") << m;
  std::tie(rc, text) = run(cmds[2]);
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("ERTS, prioritized replay"), std::string::npos) << text;
  std::tie(rc, text) = run(cmds[3]);
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("2 trial(s) to run"), std::string::npos) << text;  // the new cell, 2 seeds
  EXPECT_NE(erts_test::slurp(dir / "out/tour/report.md").find("ERTS, prioritized replay"), std::string::npos);

  // 4: a baseline: nothing trains, the report gains the probability of improvement over it.
  m = erts_test::slurp(dir / "my_table1.yaml");
  const auto was = m.find("  baseline: VDBE-Softmax\n");  // the README: "# was VDBE-Softmax"
  ASSERT_NE(was, std::string::npos);
  m.replace(was, std::string("  baseline: VDBE-Softmax\n").size(), "  " + baseline + "\n");
  std::ofstream(dir / "my_table1.yaml") << m;
  std::tie(rc, text) = run(cmds[3]);
  ASSERT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("erts: 0 trial(s) to run"), std::string::npos) << text;  // nothing trains
  EXPECT_NE(erts_test::slurp(dir / "out/tour/report.md").find("P(> ERTS (kappa=2.0))"), std::string::npos);

  // 5: Ctrl-C once a trial is stored, then the same command: only the rest runs.
  const std::string kappa_args = cmds[4].substr(std::string("build/erts ").size());
  auto args = words(kappa_args);
  for (auto& a : args)
    if (a.rfind("out/", 0) == 0) a = (dir / a).string();
    else if (a.rfind("manifests/", 0) == 0) a = (src / a).string();
  args.insert(args.end(), {"--seeds", "2", "--jobs", "2"});
  const auto s = erts_test::run_erts_signalled(
      args, [&] { return erts_test::stored_rows((dir / "out/kappa").string()) > 0; }, SIGINT, 120, 60);
  ASSERT_TRUE(s.ready) << s.err;
  const std::size_t stored = erts_test::stored_rows((dir / "out/kappa").string());
  std::tie(rc, text) = run(cmds[5]);
  ASSERT_EQ(rc, 0) << text;
  const std::size_t total = erts_test::stored_rows((dir / "out/kappa").string());
  EXPECT_GT(total, stored);
  EXPECT_NE(text.find(std::to_string(total - stored) + " trial(s) to run"), std::string::npos)
      << "only the rest runs: " << text;
  fs::remove_all(dir);
}

}  // namespace
