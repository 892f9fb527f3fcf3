// The bad-manifest corpus: tests/study/bad_manifests/*.yaml, each opening with
// `# expect: <line>:<col>: <message>` (or `# expect: <file>:<line>:<col>: ...` when the error
// is in an included file). Each must fail with that message, through load_study (test-only
// registries mirroring the real components) and through the binary (`erts explain`, real
// registries): exit 2, the message on stderr, nothing created on disk.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "tests/study/manifest_fixtures.hpp"

namespace erts::manifest_test {
namespace {
namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(ERTS_SOURCE_DIR) / "tests/study/bad_manifests";

std::vector<std::string> corpus() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kCorpus))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The expected message: "<file>:<line>:<col>: ..." where <file> is the manifest itself unless
// the expect line names another file (an include).
std::string expected(const std::string& name) {
  std::ifstream in(kCorpus / (name + ".yaml"));
  std::string first;
  std::getline(in, first);
  const std::string tag = "# expect: ";
  if (first.rfind(tag, 0) != 0) return "";
  std::string e = first.substr(tag.size());
  if (!e.empty() && std::isdigit(static_cast<unsigned char>(e[0])))
    return (kCorpus / (name + ".yaml")).string() + ":" + e;
  return e;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(dir)) ++n;
  return n;
}

class BadManifest : public testing::TestWithParam<std::string> {};

TEST(BadManifestCorpus, HasAtLeastTwentyEntriesEachWithAnExpectation) {
  auto names = corpus();
  EXPECT_GE(names.size(), 20u);
  for (const auto& n : names) EXPECT_FALSE(expected(n).empty()) << n << ".yaml has no '# expect: ' line";
}

TEST_P(BadManifest, LoadStudyRejectsItWithTheMessage) {
  const std::string want = expected(GetParam());
  ASSERT_FALSE(want.empty());
  const std::string path = (kCorpus / (GetParam() + ".yaml")).string();
  try {
    load(path);
    FAIL() << "accepted: " << path;
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find(want), std::string::npos)
        << "  got:  " << e.what() << "\n  want: " << want;
  }
}

TEST_P(BadManifest, BinaryExitsTwoWithTheMessageAndWritesNothing) {
  const std::string want = expected(GetParam());
  ASSERT_FALSE(want.empty());
  TempDir cwd, logs;
  const std::size_t corpus_entries = entries(kCorpus);
  const fs::path err = logs.path() / "stderr", out = logs.path() / "stdout";
  const std::string cmd = "cd '" + cwd.path().string() + "' && '" + ERTS_BINARY + "' explain '" +
                          (kCorpus / (GetParam() + ".yaml")).string() + "' >'" + out.string() +
                          "' 2>'" + err.string() + "'";
  int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string stderr_text = slurp(err);
  EXPECT_NE(stderr_text.find(want), std::string::npos) << "  got:  " << stderr_text << "\n  want: " << want;
  EXPECT_EQ(slurp(out), "");
  EXPECT_EQ(entries(cwd.path()), 0u);
  EXPECT_EQ(entries(kCorpus), corpus_entries);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadManifest, testing::ValuesIn(corpus()),
                         [](const testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace erts::manifest_test
