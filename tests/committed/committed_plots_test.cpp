// Every plot committed under docs/ reads without its report beside it as far as a test can see:
// no title, tick label or legend runs off the canvas (tests/reports/png_ink.hpp: ink on the
// canvas's outermost pixels). A plot drawn by an older build, whose title or labels did not fit,
// fails here until its report is regenerated (`erts report DIR` on the study's store).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/reports/png_ink.hpp"

namespace {
namespace fs = std::filesystem;

// Plots drawn by an older build that are not regenerated yet, each with what it costs: a new
// entry here needs a reason as good.
const std::vector<std::string> kNotYetRedrawn = {
    // Its store is not kept and its 20 trials take about 2 h on 2 cores (`build/erts run
    // manifests/walker_solve.yaml`); the titles of both curves are cut at the left edge.
    "docs/walker-solve/plots/learning_curve_eval_return.png",
    "docs/walker-solve/plots/learning_curve_return.png",
};

TEST(CommittedPlots, NoTitleOrLabelRunsOffTheCanvas) {
  std::vector<fs::path> pngs;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(ERTS_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".png") pngs.push_back(e.path());
  std::sort(pngs.begin(), pngs.end());
  EXPECT_GT(pngs.size(), 50u) << "the committed reports' plots are missing";
  for (const auto& p : pngs) {
    const std::string rel = fs::relative(p, ERTS_SOURCE_DIR).string();
    const std::string ink = erts::reports::testing::ink_on_edges(p);
    if (std::find(kNotYetRedrawn.begin(), kNotYetRedrawn.end(), rel) != kNotYetRedrawn.end())
      EXPECT_NE(ink, "") << rel << " is redrawn: take it off kNotYetRedrawn";
    else
      EXPECT_EQ(ink, "") << rel;
  }
}

}  // namespace
