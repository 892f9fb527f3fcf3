// cmake/build_info.cmake: the provenance's git commit is fixed at build time, from the checkout
// the build was configured in. Runs the script on scratch git repositories.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "study/build_info.hpp"
#include "study/store.hpp"
#include "tests/common/erts_process.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kGit = ERTS_GIT;

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string git_head(const fs::path& repo) {
  const fs::path out = repo.parent_path() / "head.txt";
  const std::string cmd =
      "'" + kGit + "' -C '" + repo.string() + "' rev-parse HEAD > '" + out.string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  std::string h = slurp(out);
  while (!h.empty() && h.back() == '\n') h.pop_back();
  return h;
}

// Runs the script for `src` (git as `git`, empty for none) into `out`.
void run_script(const fs::path& src, const fs::path& out, const std::string& git) {
  ASSERT_EQ(std::system(("'" ERTS_CMAKE "' -DSOURCE_DIR='" + src.string() + "' -DGIT='" + git +
                         "' -DOUT='" + out.string() + "' -P '" ERTS_SOURCE_DIR
                         "/cmake/build_info.cmake'")
                            .c_str()),
            0);
}

struct ScratchRepo {
  fs::path root, repo;
  explicit ScratchRepo(const std::string& tag) {
    root = erts_test::fresh_dir("build_info_" + tag);
    repo = root / "checkout";
    fs::create_directories(repo / "sub");
    std::ofstream(repo / "a.txt") << "one\n";
    const std::string g = "'" + kGit + "' -C '" + repo.string() + "' ";
    EXPECT_EQ(sh(g + "init -q"), 0);
    EXPECT_EQ(sh(g + "add a.txt"), 0);
    EXPECT_EQ(sh(g + "-c user.name=t -c user.email=t@t commit -q -m one"), 0);
  }
  ~ScratchRepo() { fs::remove_all(root); }
};

}  // namespace

TEST(BuildInfo, NamesTheCommitAndWhetherTrackedFilesDiffered) {
  if (kGit.empty()) GTEST_SKIP() << "git was not found when the build was configured";
  ScratchRepo r("commit");
  const fs::path out = r.root / "build_info.cpp";
  run_script(r.repo, out, kGit);
  const std::string head = git_head(r.repo);
  ASSERT_EQ(head.size(), 40u);
  std::string text = slurp(out);
  EXPECT_NE(text.find("kBuildGitCommit = \"" + head + "\""), std::string::npos) << text;
  EXPECT_NE(text.find("kBuildGitDirty = false"), std::string::npos) << text;

  // An untracked file leaves the checkout clean; an edit to a tracked one does not.
  std::ofstream(r.repo / "untracked.txt") << "x\n";
  run_script(r.repo, out, kGit);
  EXPECT_NE(slurp(out).find("kBuildGitDirty = false"), std::string::npos);
  std::ofstream(r.repo / "a.txt") << "two\n";
  run_script(r.repo, out, kGit);
  text = slurp(out);
  EXPECT_NE(text.find("kBuildGitCommit = \"" + head + "\""), std::string::npos) << text;
  EXPECT_NE(text.find("kBuildGitDirty = true"), std::string::npos) << text;
}

TEST(BuildInfo, LeavesAnUnchangedFileAloneSoNothingRecompiles) {
  if (kGit.empty()) GTEST_SKIP() << "git was not found when the build was configured";
  ScratchRepo r("unchanged");
  const fs::path out = r.root / "build_info.cpp";
  run_script(r.repo, out, kGit);
  const auto old = fs::file_time_type::clock::now() - std::chrono::hours(24);
  fs::last_write_time(out, old);
  run_script(r.repo, out, kGit);
  EXPECT_EQ(fs::last_write_time(out), old);
  // A new commit rewrites it.
  std::ofstream(r.repo / "a.txt") << "two\n";
  ASSERT_EQ(sh("'" + kGit + "' -C '" + r.repo.string() +
               "' -c user.name=t -c user.email=t@t commit -q -am two"),
            0);
  run_script(r.repo, out, kGit);
  EXPECT_NE(fs::last_write_time(out), old);
  EXPECT_NE(slurp(out).find(git_head(r.repo)), std::string::npos);
}

TEST(BuildInfo, UnknownOutsideTheTopOfAGitCheckout) {
  if (kGit.empty()) GTEST_SKIP() << "git was not found when the build was configured";
  ScratchRepo r("unknown");
  const fs::path out = r.root / "build_info.cpp";
  // Not the top of the work tree: a copy unpacked inside another repository.
  run_script(r.repo / "sub", out, kGit);
  EXPECT_NE(slurp(out).find("kBuildGitCommit = \"unknown\""), std::string::npos);
  // No git at all.
  run_script(r.repo, out, "");
  EXPECT_NE(slurp(out).find("kBuildGitCommit = \"unknown\""), std::string::npos);
  EXPECT_NE(slurp(out).find("kBuildGitDirty = false"), std::string::npos);
}

TEST(BuildInfo, RunsRecordTheBuildsCommit) {
  const auto p = erts::study::collect_provenance();
  EXPECT_EQ(p.at("git_commit"), erts::kBuildGitCommit);
  if (std::string(erts::kBuildGitCommit) != "unknown")
    EXPECT_EQ(p.at("git_dirty"), erts::kBuildGitDirty ? "true" : "false");
  else
    EXPECT_EQ(p.count("git_dirty"), 0u);
}
