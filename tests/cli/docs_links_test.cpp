// Every relative link of README.md and docs/*.md resolves: the file exists, and an anchor
// (#section) names a heading of that file (GitHub's slugs: lower case, punctuation dropped,
// spaces to hyphens). A moved or renamed page, or a heading reworded, fails here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;

std::string slug(const std::string& heading) {
  std::string s;
  for (unsigned char c : heading) {
    if (std::isalnum(c) || c == '-' || c == '_') s += static_cast<char>(std::tolower(c));
    else if (c == ' ') s += '-';
    else if (c >= 0x80) s += static_cast<char>(c);  // UTF-8 letters are kept
  }
  return s;
}

std::set<std::string> anchors_of(const fs::path& md) {
  std::set<std::string> out;
  std::istringstream in(erts_test::slurp(md));
  bool fenced = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || line.empty() || line[0] != '#') continue;
    const auto text = line.find_first_not_of('#');
    if (text == std::string::npos) continue;
    std::string h = line.substr(text);
    h.erase(0, h.find_first_not_of(' '));
    // Markdown markup in a heading is not part of its slug.
    h = std::regex_replace(h, std::regex(R"(\[([^\]]*)\]\([^)]*\))"), "$1");
    h.erase(std::remove(h.begin(), h.end(), '`'), h.end());
    h.erase(std::remove(h.begin(), h.end(), '*'), h.end());
    std::string base = slug(h), s = base;
    for (int k = 1; out.count(s); ++k) s = base + "-" + std::to_string(k);
    out.insert(s);
  }
  return out;
}

TEST(DocsLinks, EveryRelativeLinkResolves) {
  const fs::path root(ERTS_SOURCE_DIR);
  std::vector<fs::path> pages = {root / "README.md"};
  for (const auto& e : fs::directory_iterator(root / "docs"))
    if (e.path().extension() == ".md") pages.push_back(e.path());
  const std::regex link(R"(\]\(([^)\s]+)\))");
  std::size_t checked = 0;
  for (const auto& page : pages) {
    const std::string text = erts_test::slurp(page);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), link); it != std::sregex_iterator(); ++it) {
      const std::string target = (*it)[1];
      if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0) continue;
      const auto hash = target.find('#');
      const std::string file = target.substr(0, hash), anchor = hash == std::string::npos ? "" : target.substr(hash + 1);
      const fs::path to = file.empty() ? page : (page.parent_path() / file).lexically_normal();
      ++checked;
      if (!fs::exists(to)) {
        ADD_FAILURE() << page.lexically_relative(root) << ": link to " << target << ": no such file";
        continue;
      }
      if (!anchor.empty() && to.extension() == ".md" && !anchors_of(to).count(anchor))
        ADD_FAILURE() << page.lexically_relative(root) << ": link to " << target << ": no heading #"
                      << anchor << " in " << to.lexically_relative(root);
    }
  }
  EXPECT_GT(checked, 50u);
}

}  // namespace
