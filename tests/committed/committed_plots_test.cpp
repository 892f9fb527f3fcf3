// Every plot committed under docs/ reads without its report beside it as far as a test can see
// (tests/reports/png_ink.hpp): no title, tick label or legend runs off the canvas (ink on the
// canvas's outermost pixels), and a legend below the plot leaves the x label clear. A plot
// drawn by an older build, whose title or labels did not fit, fails here until its report is
// regenerated (`erts report DIR` on the study's store).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/reports/png_ink.hpp"

namespace {
namespace fs = std::filesystem;

// Plots drawn by an older build that are not regenerated yet, each with what it costs to
// redraw; one listed here must still fail a check, so that the list cannot go stale.
// (none now)
const std::vector<std::string> kNotYetRedrawn = {};

// What a reader would see wrong in the plot: "" if nothing.
std::string defect(const fs::path& png) {
  std::string d = erts::reports::testing::ink_on_edges(png);
  std::ifstream gp(fs::path(png).replace_extension(".gp"));
  std::stringstream text;
  text << gp.rdbuf();
  if (d.empty() && text.str().find("set key outside center bottom") != std::string::npos)
    d = erts::reports::testing::legend_clear_of_x_label(png);
  return d;
}

TEST(CommittedPlots, NoTitleOrLabelRunsOffTheCanvasOrUnderTheLegend) {
  std::vector<fs::path> pngs;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(ERTS_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".png") pngs.push_back(e.path());
  std::sort(pngs.begin(), pngs.end());
  EXPECT_GT(pngs.size(), 50u) << "the committed reports' plots are missing";
  for (const auto& p : pngs) {
    const std::string rel = fs::relative(p, ERTS_SOURCE_DIR).string();
    const std::string d = defect(p);
    if (std::find(kNotYetRedrawn.begin(), kNotYetRedrawn.end(), rel) != kNotYetRedrawn.end())
      EXPECT_NE(d, "") << rel << " is redrawn: take it off kNotYetRedrawn";
    else
      EXPECT_EQ(d, "") << rel;
  }
}

}  // namespace
