// Every committed manifest (manifests/*.yaml, manifests/paper/*.yaml: studies and suites) is one
// a user can run: `erts explain` accepts it (exit 0) with the real registries. A manifest that
// only long runs use (walker_factorial, walker_solve, ...) would otherwise break unseen.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/common/erts_process.hpp"

namespace fs = std::filesystem;

TEST(CommittedManifests, EveryOneExplains) {
  std::vector<fs::path> files;
  for (const char* dir : {"manifests", "manifests/paper"}) {
    const fs::path d = fs::path(ERTS_SOURCE_DIR) / dir;
    if (!fs::exists(d)) continue;
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 10u);
  for (const auto& f : files) {
    const auto o = erts_test::run_erts("explain " + erts_test::q(f.string()));
    EXPECT_EQ(o.rc, 0) << f << ":\n" << o.err;
    EXPECT_NE(o.out.find("trials"), std::string::npos) << f;
  }
}
