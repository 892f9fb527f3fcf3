// GitHub-flavoured Markdown for a Table: formatting only (reports/table.hpp computes).
#pragma once
#include <string>

#include "reports/table.hpp"

namespace erts::reports {

// "### title", a legend line, the main table (mean [95% CI] and the paper column with its
// fit: ✓ inside our CI, ✗ outside, ? undecidable), then a detail table (median, IQM and,
// with a baseline, the probability of improvement), then the table's notes.
std::string markdown_table(const Table& t);

}  // namespace erts::reports
