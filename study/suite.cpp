#include "study/suite.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/files.hpp"
#include "study/manifest.hpp"

namespace erts::study {
namespace fs = std::filesystem;

namespace {
// `s` with every occurrence of `from` replaced by `to`, left to right.
std::string replace_all(const std::string& s, const std::string& from, const std::string& to) {
  std::string out;
  std::size_t i = 0;
  for (std::size_t j; (j = s.find(from, i)) != std::string::npos; i = j + from.size())
    out.append(s, i, j - i).append(to);
  return out.append(s, i, std::string::npos);
}
}  // namespace

std::optional<Suite> load_suite(const std::string& path) {
  const auto read = read_file(path);
  if (!read) throw BadInput(path + ": cannot read the manifest");
  const std::string& text = *read;
  // A suite's top-level `suite:` key is in its text; a study manifest without the word is not
  // parsed twice (its loader parses it next).
  if (text.find("suite") == std::string::npos) return std::nullopt;
  Node root = parse_yaml(text, path);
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
    std::string demoted;
    for (std::size_t i = 0; i < rest.size(); ++i) {
      if (rest[i] == '#' && (i == 0 || rest[i - 1] == '\n')) demoted += '#';
      demoted += rest[i];
    }
    rest = replace_all(replace_all(demoted, "](tables/", "](" + rel + "/tables/"), "](plots/",
                       "](" + rel + "/plots/");
    if (!in) rest = "(no report: the study did not finish)\n";
    md << rest << "\n";
  }
  std::ofstream f(fs::path(out) / "report.md");
  f << md.str();
  // What `erts report <out>` needs to regenerate this file without the suite manifest.
  nlohmann::json j = {{"suite", s.name}, {"title", s.title}, {"path", s.path},
                      {"studies", nlohmann::json::array()}};
  for (const auto& d : study_dirs) j["studies"].push_back(fs::path(d).filename().string());
  std::ofstream sj(fs::path(out) / kSuiteFile);
  sj << j.dump(2) << "\n";
}

std::optional<SuiteFolder> find_suite_folder(const std::string& dir) {
  const fs::path root(dir);
  if (fs::exists(root / "results.sqlite") || !fs::is_directory(root)) return std::nullopt;
  SuiteFolder out;
  if (std::ifstream in(root / kSuiteFile); in) {
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object())
      throw BadInput((root / kSuiteFile).string() + ": not a suite description (JSON)");
    out.suite.name = j.value("suite", root.filename().string());
    out.suite.title = j.value("title", out.suite.name);
    out.suite.path = j.value("path", std::string());
    for (const auto& st : j.value("studies", nlohmann::json::array()))
      out.study_dirs.push_back((root / st.get<std::string>()).string());
  } else {
    // A suite folder written before suite.json: its study folders in name order.
    for (const auto& e : fs::directory_iterator(root))
      if (e.is_directory() && fs::exists(e.path() / "results.sqlite"))
        out.study_dirs.push_back(e.path().string());
    std::sort(out.study_dirs.begin(), out.study_dirs.end());
    out.suite.name = fs::path(root).lexically_normal().filename().string();
    if (out.suite.name.empty()) out.suite.name = fs::path(root).parent_path().filename().string();
    out.suite.title = out.suite.name;
  }
  if (out.study_dirs.empty()) return std::nullopt;
  return out;
}

}  // namespace erts::study
