#include "reports/markdown.hpp"

#include <cmath>
#include <sstream>

#include "reports/format.hpp"

namespace erts::reports {
namespace {

// User text (labels, titles) in Markdown: characters that would start emphasis, HTML or code,
// or end a table cell are escaped; a newline becomes a space.
std::string cell(std::string s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '|': case '*': case '\\': case '`': out += '\\'; out += c; break;
      case '<': out += "&lt;"; break;
      case '\n': out += ' '; break;
      default: out += c;
    }
  }
  return out;
}

std::string header(const Table& t, const Column& c) {
  return cell(t.groups.empty() ? c.label : c.group + ": " + c.label);
}

const char* fit_mark(PaperFit f) {
  switch (f) {
    case PaperFit::inside: return " ✓";
    case PaperFit::outside: return " ✗";
    case PaperFit::unknown: return " ?";
    case PaperFit::none: return "";
  }
  return "";
}

}  // namespace

std::string markdown_table(const Table& t) {
  std::ostringstream o;
  o << "### " << cell(t.title) << "\n\n";
  o << "Mean [95% bootstrap CI] over seeds; a metric some seeds never reached shows how many did "
       "and their median. Bold: best in its column";
  std::string dirs;
  for (const Column& c : t.columns)
    if (c.group == (t.groups.empty() ? "" : t.groups.front()))
      dirs += std::string(dirs.empty() ? "" : "; ") + c.label + ": " + better_text(c.better);
  o << " (" << dirs << ").";
  if (t.any_paper())
    o << " Paper: the paper's single-seed value, ✓ inside our CI, ✗ outside, ? undecidable "
         "(only some seeds reached).";
  o << "\n\n";

  // Main table.
  o << "| " << cell(t.row_header) << " |";
  std::string rule = "|:--|";
  for (const Column& c : t.columns) {
    o << " " << header(t, c) << " |";
    rule += "--:|";
    if (c.has_paper) {
      o << " paper |";
      rule += "--:|";
    }
  }
  o << "\n" << rule << "\n";
  for (std::size_t ri = 0; ri < t.rows.size(); ++ri) {
    o << "| " << cell(row_text(t.rows[ri])) << " |";
    for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
      const Entry& e = t.entries[ri][ci];
      const std::string text = cell(entry_text(e, t.columns[ci]));
      o << " " << (e.best ? "**" + text + "**" : text) << " |";
      if (t.columns[ci].has_paper)
        o << " " << paper_text(e, t.columns[ci]) << (e.has_paper ? fit_mark(e.fit) : "") << " |";
    }
    o << "\n";
  }

  // Detail table.
  const bool p = t.any_p_improvement();
  o << "\nMedian and IQM (interquartile mean) over seeds";
  if (p) o << "; P(> " << t.baseline << "): probability of improvement over the baseline (rliable)";
  o << ".\n\n| " << cell(t.row_header) << " |";
  rule = "|:--|";
  for (const Column& c : t.columns) {
    o << " " << header(t, c) << " median | IQM |";
    rule += "--:|--:|";
    if (p && c.better != Better::none) {
      o << " P(> " << cell(t.baseline) << ") |";
      rule += "--:|";
    }
  }
  o << "\n" << rule << "\n";
  for (std::size_t ri = 0; ri < t.rows.size(); ++ri) {
    o << "| " << cell(row_text(t.rows[ri])) << " |";
    for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
      const Column& c = t.columns[ci];
      const Entry& e = t.entries[ri][ci];
      o << " " << fixed(e.s.median, c.digits) << " | " << fixed(e.s.iqm, c.digits) << " |";
      if (p && c.better != Better::none)
        o << " " << (std::isnan(e.p_improvement) ? "—" : fixed(e.p_improvement, 2)) << " |";
    }
    o << "\n";
  }
  for (const std::string& n : t.notes) o << "\n> Note: " << n << "\n";
  return o.str();
}

}  // namespace erts::reports
