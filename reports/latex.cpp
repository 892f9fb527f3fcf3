#include "reports/latex.hpp"

#include <cstdint>

#include <algorithm>
#include <cctype>
#include <sstream>

#include "reports/format.hpp"

namespace erts::reports {
namespace {

const char* fit_mark(PaperFit f) {
  switch (f) {
    case PaperFit::inside: return " $\\in$";
    case PaperFit::outside: return " $\\notin$";
    case PaperFit::unknown: return " ?";
    case PaperFit::none: return "";
  }
  return "";
}

// The UTF-8 character at s[i] (its byte length in `len`) as LaTeX that pdflatex compiles
// without inputenc support for it: Greek letters in math mode, accented Latin letters with
// their accent commands, dashes and quotes as TeX ligatures, anything else as '?'.
std::string non_ascii(const std::string& s, std::size_t i, std::size_t& len) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  std::uint32_t cp = '?';
  const unsigned char c0 = b(0);
  const std::size_t need = c0 >= 0xF0 ? 4 : c0 >= 0xE0 ? 3 : c0 >= 0xC0 ? 2 : 1;
  len = 1;
  if (need > 1 && i + need <= s.size()) {
    cp = c0 & (0xFF >> (need + 1));
    bool ok = true;
    for (std::size_t k = 1; k < need; ++k) {
      if ((b(k) & 0xC0) != 0x80) ok = false;
      cp = (cp << 6) | (b(k) & 0x3F);
    }
    if (ok) len = need; else cp = '?';
  }
  static const char* kGreek[] = {"alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta",
                                 "theta", "iota", "kappa", "lambda", "mu", "nu", "xi", "o",
                                 "pi", "rho", "varsigma", "sigma", "tau", "upsilon", "phi",
                                 "chi", "psi", "omega"};
  if (cp >= 0x3B1 && cp <= 0x3C9) {
    const std::string g = kGreek[cp - 0x3B1];
    return g == "o" ? "o" : "$\\" + g + "$";
  }
  switch (cp) {
    case 0x394: return "$\\Delta$";
    case 0x3A3: return "$\\Sigma$";
    case 0x3A9: return "$\\Omega$";
    case 0x2013: return "--";
    case 0x2014: return "---";
    case 0x2018: return "`";
    case 0x2019: return "'";
    case 0x201C: return "``";
    case 0x201D: return "''";
    case 0x2026: return "\\ldots{}";
    case 0x2192: return "$\\rightarrow$";
    case 0x2264: return "$\\leq$";
    case 0x2265: return "$\\geq$";
    case 0x00B1: return "$\\pm$";
    case 0x00D7: return "$\\times$";
    case 0x00B0: return "$^\\circ$";
    case 0x00DF: return "{\\ss}";
    case 0x00E6: return "{\\ae}";
    case 0x00F8: return "{\\o}";
    case 0x00E5: return "{\\aa}";
    case 0x00C5: return "{\\AA}";
    case 0x00D8: return "{\\O}";
  }
  // Latin-1 letters with an accent: the accent command on the base letter.
  if (cp >= 0xC0 && cp <= 0xFF) {
    static const char* kBase = "AAAAAA?CEEEEIIII?NOOOOO?OUUUUY??aaaaaa?ceeeeiiii?nooooo?ouuuuy?y";
    static const char* kAccent = "`'^~\"r?c`'^\"`'^\"?~`'^~\"??`'^\"'??`'^~\"r?c`'^\"`'^\"?~`'^~\"??`'^\"'?\"";
    const char base = kBase[cp - 0xC0], acc = kAccent[cp - 0xC0];
    if (base != '?' && acc != '?') {
      if (acc == 'r' || acc == 'c') return std::string("\\") + acc + "{" + base + "}";
      return std::string("\\") + acc + "{" + (base == 'i' ? std::string("\\i") : std::string(1, base)) + "}";
    }
  }
  return "?";
}

}  // namespace

std::string latex_escape(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool digit_next = i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1]));
    if (s.compare(i, 2, "->") == 0) {
      o += "$\\rightarrow$";
      ++i;
    } else if (s.compare(i, 2, "\xcf\x84") == 0) {  // τ
      o += "$\\tau$";
      ++i;
    } else if (s.compare(i, 2, "\xce\xba") == 0) {  // κ
      o += "$\\kappa$";
      ++i;
    } else if (c == '-' && digit_next) {
      o += "$-$";
    } else {
      switch (c) {
        case '\\': o += "\\textbackslash{}"; break;
        case '&': case '%': case '$': case '#': case '_': case '{': case '}':
          o += '\\';
          o += c;
          break;
        case '~': o += "\\textasciitilde{}"; break;
        case '^': o += "\\textasciicircum{}"; break;
        case '<': o += "$<$"; break;
        case '>': o += "$>$"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x80) {
            o += c;
          } else {
            // Any other non-ASCII character: a LaTeX command pdflatex knows, or a plain ASCII
            // transliteration, so that the table compiles with no packages beyond booktabs.
            std::size_t len = 1;
            const std::string sym = non_ascii(s, i, len);
            o += sym;
            i += len - 1;
          }
      }
    }
  }
  return o;
}

namespace {

// The table's natural width in characters (each column: its widest cell, plus the column
// separation). Portrait article text is about 70 characters of table text wide.
std::size_t estimated_width(const Table& t) {
  std::size_t label = t.row_header.size();
  for (const Row& r : t.rows) label = std::max(label, row_text(r).size());
  std::size_t w = label + 2;
  for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
    const Column& c = t.columns[ci];
    std::size_t ours = c.label.size(), paper = 5;
    for (const auto& row : t.entries) {
      ours = std::max(ours, entry_text(row[ci], c).size());
      if (c.has_paper) paper = std::max(paper, paper_text(row[ci], c).size() + 2);
    }
    w += ours + 2 + (c.has_paper ? paper + 2 : 0);
  }
  return w;
}

constexpr std::size_t kPortraitWidth = 72;

}  // namespace

std::string latex_table(const Table& t) {
  const bool sub = t.any_paper();  // a second header row: ours | paper
  const bool grouped = !t.groups.empty();
  // A table wider than a portrait page is scaled down to the text width (graphicx).
  const bool wide = estimated_width(t) > kPortraitWidth;
  std::ostringstream o;
  o << "% " << t.name << ".tex: generated by erts (`erts report DIR` rewrites it); do not edit.\n"
    << (wide ? "% Needs \\usepackage{booktabs} and \\usepackage{graphicx} (the table is scaled to "
               "\\linewidth).\n"
             : "% Needs \\usepackage{booktabs}.\n")
    << "\\begin{table}[htbp]\n  \\centering\n"
    << "  \\caption{" << latex_escape(t.title)
    << ". Mean [95\\% bootstrap CI] over seeds; bold: best in its column";
  std::string dirs;
  for (const Column& c : t.columns)
    if (c.group == (grouped ? t.groups.front() : "") && c.better != Better::none)
      dirs += std::string(dirs.empty() ? "" : ", ") + latex_escape(c.label) + " " + better_text(c.better);
  if (!dirs.empty()) o << " (" << dirs << ")";
  if (sub) o << ". Paper: the paper's single-seed value, $\\in$ inside our CI, $\\notin$ outside";
  o << ".}\n  \\label{tab:" << t.name << "}\n";
  if (wide) o << "  \\resizebox{\\linewidth}{!}{%\n";
  o << "  \\begin{tabular}{l";
  for (const Column& c : t.columns) o << (c.has_paper ? "rr" : "r");
  o << "}\n    \\toprule\n";

  auto width = [](const Column& c) { return c.has_paper ? 2 : 1; };
  if (grouped) {
    std::string rules;
    int col = 2;
    o << "   ";
    for (const std::string& g : t.groups) {
      int w = 0;
      for (const Column& c : t.columns)
        if (c.group == g) w += width(c);
      o << " & \\multicolumn{" << w << "}{c}{" << latex_escape(g) << "}";
      rules += " \\cmidrule(lr){" + std::to_string(col) + "-" + std::to_string(col + w - 1) + "}";
      col += w;
    }
    o << " \\\\\n   " << rules << "\n";
  }
  // Metric labels (multicolumn over ours|paper where there is a paper column).
  o << "    " << (sub ? "" : latex_escape(t.row_header));
  std::string rules;
  int col = 2;
  for (const Column& c : t.columns) {
    if (c.has_paper) {
      o << " & \\multicolumn{2}{c}{" << latex_escape(c.label) << "}";
      rules += " \\cmidrule(lr){" + std::to_string(col) + "-" + std::to_string(col + 1) + "}";
    } else {
      o << " & " << latex_escape(c.label);
    }
    col += width(c);
  }
  o << " \\\\\n";
  if (sub) {
    o << "   " << rules << "\n    " << latex_escape(t.row_header);
    for (const Column& c : t.columns) o << (c.has_paper ? " & ours & paper" : " & ");
    o << " \\\\\n";
  }
  o << "    \\midrule\n";
  for (std::size_t ri = 0; ri < t.rows.size(); ++ri) {
    std::string label = latex_escape(row_text(t.rows[ri]));
    if (!label.empty() && label[0] == '[') label = "{}" + label;  // not \\[...]
    o << "    " << label;
    for (std::size_t ci = 0; ci < t.columns.size(); ++ci) {
      const Column& c = t.columns[ci];
      const Entry& e = t.entries[ri][ci];
      const std::string text = latex_escape(entry_text(e, c));
      o << " & " << (e.best ? "\\textbf{" + text + "}" : text);
      if (c.has_paper) o << " & " << latex_escape(paper_text(e, c)) << (e.has_paper ? fit_mark(e.fit) : "");
    }
    o << " \\\\\n";
  }
  o << "    \\bottomrule\n  \\end{tabular}" << (wide ? "}" : "") << "\n\\end{table}\n";
  return o.str();
}

}  // namespace erts::reports
