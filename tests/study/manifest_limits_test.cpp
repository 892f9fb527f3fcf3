// The loader's size limits (study/manifest.hpp, LoadLimits): a design or a study past them is a
// BadInput naming the sizes, checked before anything is expanded; below them nothing changes.
// Also: load_study_detailed's LoadOptions (on_cell, keep_configs) that `erts explain` uses.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "study/design.hpp"
#include "tests/study/manifest_fixtures.hpp"

namespace erts::manifest_test {
namespace {

// Lowers the limits for one test and restores them.
class Limits {
 public:
  Limits(std::size_t cells, std::size_t trials) : saved_(study::load_limits()) {
    study::load_limits().max_cells = cells;
    study::load_limits().max_trials = trials;
  }
  ~Limits() { study::load_limits() = saved_; }
  Limits(const Limits&) = delete;
  Limits& operator=(const Limits&) = delete;

 private:
  study::LoadLimits saved_;
};

std::string message_of(const std::string& path) {
  try {
    load(path);
  } catch (const BadInput& e) {
    return e.what();
  }
  return "(no error)";
}

constexpr const char* kGrid = R"(design:
  type: grid
  factors:
    temperature.kappa: [1, 2, 3, 4]
    temperature.window: [10, 20, 30]
)";

TEST(ManifestLimits, GridProductPastMaxCells) {
  TempDir d;
  const std::string p = d.write("m.yaml", std::string("study: d\n") + kBase + kGrid + "seeds: 1\n");
  {
    Limits l(11, 1000);
    EXPECT_EQ(message_of(p), p + ":12:5: the design has 4 x 3 cells, more than 11; refusing to expand it");
  }
  Limits l(12, 1000);
  EXPECT_EQ(load(p).cells.size(), 12u);
}

TEST(ManifestLimits, VariantsPastMaxCells) {
  TempDir d;
  const std::string p = d.write("m.yaml", std::string("study: d\n") + kBase +
                                              "design: {type: variants, variants: {a: {}, b: "
                                              "{temperature.kappa: 3}}}\nseeds: 1\n");
  Limits l(1, 1000);
  EXPECT_EQ(message_of(p), p + ":9:36: the design has 2 cells, more than 1; refusing to expand it");
}

TEST(ManifestLimits, CellsTimesSeedsPastMaxTrials) {
  TempDir d;
  const std::string p = d.write("m.yaml", std::string("study: d\n") + kBase + kGrid + "seeds: 3\n");
  Limits l(1000, 35);
  EXPECT_EQ(message_of(p), p + ":9:1: the study has 12 cells x 3 seeds, more than 35 trials; "
                               "refusing to expand it");
}

TEST(ManifestLimits, OnCellSeesEveryCellAndKeepConfigsFalseDropsThem) {
  TempDir d;
  const std::string p = d.write("m.yaml", std::string("study: d\n") + kBase + kGrid + "seeds: 1\n");
  const study::StudySpec full = load(p);
  std::vector<std::string> seen;
  study::LoadOptions o;
  o.keep_configs = false;
  o.on_cell = [&](const study::Cell& c, const std::vector<study::RoleSettings>& roles) {
    // Without kept configurations the cell carries none, but its roles' settings are those of
    // the canonical configuration a full load keeps.
    EXPECT_TRUE(c.config.empty());
    nlohmann::json j = nlohmann::json::object();
    for (const auto& r : roles)
      for (const auto& [k, v] : *r.settings) j[std::string(r.role)][k] = v;
    EXPECT_EQ(j, full.cells[seen.size()].canonical);
    seen.push_back(c.id);
  };
  const auto light = study::load_study_detailed(p, {}, std::nullopt, components(), envs(), o);
  ASSERT_EQ(light.spec.cells.size(), full.cells.size());
  ASSERT_EQ(seen.size(), full.cells.size());
  for (std::size_t i = 0; i < full.cells.size(); ++i) {
    EXPECT_EQ(seen[i], full.cells[i].id);
    EXPECT_EQ(light.spec.cells[i].id, full.cells[i].id);
    EXPECT_EQ(light.spec.cells[i].label, full.cells[i].label);
    EXPECT_TRUE(light.spec.cells[i].config.empty());
  }
  EXPECT_EQ(light.spec.manifest_hash, full.manifest_hash);
}

}  // namespace
}  // namespace erts::manifest_test
