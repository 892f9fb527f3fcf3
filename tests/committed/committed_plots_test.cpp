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

// Plots drawn by an older build that are not regenerated yet (none now), each with what it
// costs to redraw; one listed here must still have ink on its edge, so that the list cannot
// go stale.
const std::vector<std::string> kNotYetRedrawn = {};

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
