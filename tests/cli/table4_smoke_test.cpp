// manifests/table4_walker_ablation.yaml runs end to end, shrunk by --set (1 seed, 3 episodes,
// short rollouts, small models): its 7 cells finish, the report has Table 4 with the paper's
// numbers beside ours and the outcomes table, and no two cells are digest-identical (every
// factor of the ablation changes the run: the report's "Cells that did not differ" stays out).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/common/erts_process.hpp"

TEST(Table4Smoke, TheWalkerAblationRunsAndEveryFactorChangesTheRun) {
  const std::filesystem::path dir = erts_test::fresh_dir("table4_smoke");
  const auto o = erts_test::run_erts(
      "run " + erts_test::q(std::string(ERTS_SOURCE_DIR) + "/manifests/table4_walker_ablation.yaml") +
      " --out " + erts_test::q(dir.string()) +
      " --jobs 2 --seeds 1 --set agent.max_episodes=3 --set agent.num_steps=32"
      " --set agent.update_epochs=2 --set world_model.width=16"
      " --set uncertainty.width=16");
  ASSERT_EQ(o.rc, 0) << o.err;
  const auto d = erts_test::digests(dir.string());
  EXPECT_EQ(d.size(), 7u);
  for (const auto& [k, v] : d) EXPECT_NE(v, "failed") << k;
  const std::string md = erts_test::slurp(dir / "report.md");
  EXPECT_NE(md.find("Table 4: leave-one-out ablation"), std::string::npos);
  EXPECT_NE(md.find("1308.9"), std::string::npos) << "the paper's Mean length (all) of Full";
  EXPECT_NE(md.find("Finished the course"), std::string::npos);
  EXPECT_EQ(md.find("Cells that did not differ"), std::string::npos) << md;
  std::filesystem::remove_all(dir);
}
