// PPO end to end on build/erts: manifests/smoke_ppo.yaml (one short trial per path through the
// agent: discrete and continuous mlp, the per-state lstm stack with prioritized rollout units,
// a scalar ERTS with target_kl, the conv torso) gives the committed golden digests
// (tests/golden/smoke_ppo_digests.json): a change that moves any of these paths' numbers fails
// here. (That digests do not depend on --jobs and that `erts verify` re-runs them is tested on
// the DQN and GRPO smoke studies.)
#include <gtest/gtest.h>

#include <filesystem>

#include "study/store.hpp"
#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;
const std::string kManifest = std::string(ERTS_SOURCE_DIR) + "/manifests/smoke_ppo.yaml";
const std::string kGoldens = std::string(ERTS_SOURCE_DIR) + "/tests/golden/smoke_ppo_digests.json";
}  // namespace

TEST(PpoSmoke, EveryPathMatchesItsGoldenDigest) {
  const std::string a = erts_test::fresh_dir("ppo_smoke");
  ASSERT_EQ(erts_test::run_erts("run '" + kManifest + "' --out '" + a + "' --jobs 2").rc, 0);
  const auto ra = erts::study::load_results(a);
  ASSERT_EQ(ra.trials.size(), 5u);
  for (const auto& t : ra.trials) EXPECT_EQ(t.status, "done") << t.cell << ": " << t.error;
  ERTS_EXPECT_GOLDEN_DIGESTS(erts_test::digests(a), kGoldens, "smoke_ppo.yaml");
  fs::remove_all(a);
}
