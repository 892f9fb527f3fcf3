// Design expansion: the manifest's `design:` block -> the list of cells, each a label, its
// factor levels and the overrides to apply to the base (format: study/manifest.hpp). Pure: no
// registry, no validation of the overrides' contents (load_study validates the resolved cells).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/manifest.hpp"

namespace erts::study {

struct DesignCell {
  std::string label;
  std::map<std::string, std::string> factors;  // factor -> level label (empty for variants)
  // Applied to the base in this order; shared with the design's other cells at the same level
  // (a grid's cells do not each copy their levels' overrides).
  std::vector<std::shared_ptr<const Node>> overrides;
};

// Throws BadInput (file:line:col) for an unknown or missing type, an empty design, a factor
// without levels, duplicate levels, keys that do not belong to the design's type, and a design
// of more than load_limits().max_cells cells (checked before it is expanded).
std::vector<DesignCell> expand_design(const Node& design);

// What a design can estimate, for `erts explain` (lines printed before anything runs):
// fractional_factorial: the factor letters, generators, defining relation, resolution and the
// complete alias chains of every main effect and two-way interaction; full_factorial: its
// levels (every effect estimable); leave_one_out: main effects against the base only.
// The design is checked against `report.effects` (order 1, 2 or 3, default 2): when the
// fraction aliases two effects of that order or lower with each other, that is a BadInput
// naming them, or a warning (in `warnings`) with `accept_aliasing: true` in the design.
struct DesignNotes {
  std::vector<std::string> lines;
  std::vector<std::string> warnings;
};
DesignNotes design_notes(const Node& design, const nlohmann::json& report);

}  // namespace erts::study
