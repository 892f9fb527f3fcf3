#include "study/suite.hpp"

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/error.hpp"
#include "study/manifest.hpp"

namespace erts::study {
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path + ": cannot read the manifest");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

std::optional<Suite> load_suite(const std::string& path) {
  Node root = parse_yaml(slurp(path), path);
  if (!root.is_map() || !root.find("suite")) return std::nullopt;
  Suite s;
  s.path = path;
  for (const auto& [key, v] : root.map) {
    if (key == "suite" || key == "title") {
      if (!v.is_scalar()) throw BadInput(v.where + ": '" + key + "' must be a string");
      (key == "suite" ? s.name : s.title) = v.text;
    } else if (key == "studies") {
      if (v.kind != Node::Kind::Seq || v.seq.empty())
        throw BadInput(v.where + ": 'studies' must be a non-empty list of manifest paths");
      for (const auto& e : v.seq) {
        if (!e.is_scalar()) throw BadInput(e.where + ": a study must be a manifest path");
        fs::path p = fs::path(path).parent_path() / e.text;
        if (!fs::exists(p)) throw BadInput(e.where + ": no such manifest '" + p.string() + "'");
        s.studies.push_back(p.lexically_normal().string());
      }
    } else {
      throw BadInput(v.key_where + ": unknown key '" + key +
                     "' in a suite (known: suite, title, studies)");
    }
  }
  if (s.studies.empty()) throw BadInput(path + ":1:1: a suite needs 'studies'");
  if (s.title.empty()) s.title = s.name;
  return s;
}

void write_suite_report(const Suite& s, const std::string& out,
                        const std::vector<std::string>& study_dirs) {
  std::ostringstream md;
  md << "# " << s.title << "\n\n"
     << "Suite `" << s.name << "` from `" << s.path << "`: " << study_dirs.size()
     << " studies, each in its own folder with its full report (provenance, plots, per-trial "
        "figures). Regenerate any of them with `erts report DIR`.\n\n";
  for (const auto& d : study_dirs) {
    const std::string rel = fs::path(d).filename().string();
    std::ifstream in(fs::path(d) / "report.md");
    std::ostringstream body;
    body << in.rdbuf();
    std::string text = body.str();
    std::string title = rel;
    if (text.rfind("# ", 0) == 0) title = text.substr(2, text.find('\n') - 2);
    md << "## " << title << "\n\n[Full report](" << rel << "/report.md)\n\n";
    // Keep the study's tables and plots; drop its title and provenance (in its own report).
    auto pos = text.find("\n## ");
    std::string rest = pos == std::string::npos ? std::string() : text.substr(pos + 1);
    // Demote headings one level and re-root relative links into the study's folder.
    rest = std::regex_replace(rest, std::regex("(^|\n)#"), "$1##");
    rest = std::regex_replace(rest, std::regex("\\]\\((tables|plots)/"), "](" + rel + "/$1/");
    if (!in) rest = "(no report: the study did not finish)\n";
    md << rest << "\n";
  }
  std::ofstream f(fs::path(out) / "report.md");
  f << md.str();
}

}  // namespace erts::study
