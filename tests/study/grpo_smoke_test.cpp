// GRPO end to end on build/erts: manifests/smoke_grpo.yaml run with --jobs 1 and
// --jobs 2 gives identical digests for every trial, `erts verify` re-runs them bit for bit, and
// the logged curves obey the agent's contract (tau of iteration 0 is tau_max for ERTS, the
// anneal follows i / N, group statistics are consistent).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "study/store.hpp"
#include "tests/common/erts_process.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kManifest = std::string(ERTS_SOURCE_DIR) + "/manifests/smoke_grpo.yaml";
const std::string kGoldens = std::string(ERTS_SOURCE_DIR) + "/tests/golden/smoke_grpo_digests.json";

int run(const std::string& args) { return erts_test::run_erts(args).rc; }
std::string dir(const std::string& name) { return erts_test::fresh_dir("grpo_" + name); }
}  // namespace

TEST(GrpoSmoke, DigestsDoNotDependOnJobsAndVerify) {
  const std::string a = dir("j1"), b = dir("j2");
  ASSERT_EQ(run("run '" + kManifest + "' --out '" + a + "' --jobs 1"), 0);
  ASSERT_EQ(run("run '" + kManifest + "' --out '" + b + "' --jobs 2"), 0);
  auto ra = erts::study::load_results(a), rb = erts::study::load_results(b);
  ASSERT_EQ(ra.trials.size(), 8u);
  for (const auto& t : ra.trials) EXPECT_EQ(t.status, "done") << t.cell << ": " << t.error;
  EXPECT_EQ(erts_test::digests(a), erts_test::digests(b));
  EXPECT_EQ(run("verify '" + a + "'"), 0);
  ERTS_EXPECT_GOLDEN_DIGESTS(erts_test::digests(a), kGoldens, "smoke_grpo.yaml");

  for (const auto& t : ra.trials) {
    const erts::Series* tau = t.log.find("tau");
    const erts::Series* mean = t.log.find("group_mean_return");
    const erts::Series* mx = t.log.find("group_max_return");
    const erts::Series* mn = t.log.find("group_min_return");
    ASSERT_TRUE(tau && mean && mx && mn) << t.cell;
    ASSERT_EQ(tau->y.size(), 8u) << t.cell;
    for (std::size_t i = 0; i < 8; ++i) {
      EXPECT_LE(mn->y[i], mean->y[i]);
      EXPECT_LE(mean->y[i], mx->y[i]);
    }
    if (t.cell == "Anneal 2.0 -> 0.3") {
      for (std::size_t i = 0; i < 8; ++i) EXPECT_NEAR(tau->y[i], 2.0 - 1.7 * double(i) / 8, 1e-12);
    }
    if (t.cell.rfind("ERTS", 0) == 0) {
      EXPECT_EQ(tau->y[0], 2.0) << "tau_max before the first group";
      for (double v : tau->y) EXPECT_TRUE(v >= 0.3 && v <= 2.0);
    }
    if (t.cell == "Fixed tau=1.0") {
      for (double v : tau->y) EXPECT_EQ(v, 1.0);
    }
  }
  fs::remove_all(a);
  fs::remove_all(b);
}
