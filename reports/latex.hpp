// A booktabs LaTeX table (one table environment, for tables/<name>.tex): formatting only.
// Compiles in a minimal document with \usepackage{booktabs}, and \usepackage{graphicx} for a
// table wider than a portrait page, which is scaled to \linewidth (see tests/reports/golden/).
#pragma once
#include <string>

#include "reports/table.hpp"

namespace erts::reports {

// Escapes text for LaTeX text mode: specials, < and >, "->" as an arrow, a minus before a
// digit as a math minus, and the Greek letters tau and kappa (UTF-8) as math symbols.
std::string latex_escape(const std::string& s);

std::string latex_table(const Table& t);

}  // namespace erts::reports
