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
#include "study/library_versions.hpp"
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
    fs::create_directories(repo / "core");
    std::ofstream(repo / "core" / "a.cpp") << "one\n";
    std::ofstream(repo / "README.md") << "readme\n";
    const std::string g = "'" + kGit + "' -C '" + repo.string() + "' ";
    EXPECT_EQ(sh(g + "init -q"), 0);
    EXPECT_EQ(sh(g + "add core/a.cpp README.md"), 0);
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

  // Files outside the code leave the build clean, committed or not; a code file edited, or new
  // beside the globbed sources, does not.
  std::ofstream(r.repo / "untracked.txt") << "x\n";
  std::ofstream(r.repo / "README.md") << "edited\n";
  run_script(r.repo, out, kGit);
  EXPECT_NE(slurp(out).find("kBuildGitDirty = false"), std::string::npos) << slurp(out);
  std::ofstream(r.repo / "core" / "new.cpp") << "// new\n";
  run_script(r.repo, out, kGit);
  EXPECT_NE(slurp(out).find("kBuildGitDirty = true"), std::string::npos) << slurp(out);
  fs::remove(r.repo / "core" / "new.cpp");
  std::ofstream(r.repo / "core" / "a.cpp") << "two\n";
  run_script(r.repo, out, kGit);
  text = slurp(out);
  EXPECT_NE(text.find("kBuildGitCommit = \"" + head + "\""), std::string::npos) << text;
  EXPECT_NE(text.find("kBuildGitDirty = true"), std::string::npos) << text;
}

// The code hash: equal across a commit of docs, changed by a commit of code.
TEST(BuildInfo, TheCodeTreeIgnoresCommitsOutsideTheCode) {
  if (kGit.empty()) GTEST_SKIP() << "git was not found when the build was configured";
  ScratchRepo r("tree");
  const fs::path out = r.root / "build_info.cpp";
  const auto tree = [&] {
    run_script(r.repo, out, kGit);
    const std::string t = slurp(out);
    const auto a = t.find("kBuildCodeTree = \"");
    EXPECT_NE(a, std::string::npos) << t;
    return a == std::string::npos ? std::string() : t.substr(a + 18, 40);
  };
  const std::string g = "'" + kGit + "' -C '" + r.repo.string() + "' -c user.name=t -c user.email=t@t ";
  const std::string t0 = tree();
  EXPECT_EQ(t0.size(), 40u);
  std::ofstream(r.repo / "README.md") << "more\n";
  ASSERT_EQ(sh(g + "commit -q -am docs"), 0);
  EXPECT_EQ(tree(), t0);
  std::ofstream(r.repo / "core" / "a.cpp") << "two\n";
  ASSERT_EQ(sh(g + "commit -q -am code"), 0);
  EXPECT_NE(tree(), t0);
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
  std::ofstream(r.repo / "core" / "a.cpp") << "two\n";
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
  if (std::string(erts::kBuildGitCommit) != "unknown") {
    EXPECT_EQ(p.at("git_dirty"), erts::kBuildGitDirty ? "true" : "false");
    EXPECT_EQ(p.at("code_tree"), erts::kBuildCodeTree);
    // The build's identity is its code: the commit is left out of it.
    const auto b = erts::study::build_provenance(nlohmann::json(p).dump());
    EXPECT_EQ(b.count("git_commit"), 0u);
    EXPECT_EQ(b.at("code_tree"), erts::kBuildCodeTree);
  } else {
    EXPECT_EQ(p.count("git_dirty"), 0u);
  }
}

// The libraries a trial's bits depend on are part of the build a store records and compares
// (--reuse, erts merge): a libbox2d or libm upgraded under the same binary is another build.
TEST(BuildInfo, TheBuildNamesTheLibrariesTrialsDependOn) {
  const auto p = erts::study::collect_provenance();
  const auto b = erts::study::build_provenance(nlohmann::json(p).dump());
  for (const char* k : {"box2d", "glibc", "sundials", "freetype", "libyaml", "eigen", "sqlite"}) {
    ASSERT_TRUE(b.contains(k)) << k;
    const std::string v = b.at(k).get<std::string>();
    EXPECT_FALSE(v.empty()) << k;
    EXPECT_NE(v, "unknown") << k;
    EXPECT_NE(v.find('.'), std::string::npos) << k << " " << v;
  }
  EXPECT_EQ(b.at("box2d"), "2.4.1");  // Debian 12's, the one erts's Box2D 2.3 ports interpose
  EXPECT_EQ(erts::study::version_of_library_file("/usr/lib/x86_64-linux-gnu/libbox2d.so.2.4.1"), "2.4.1");
  EXPECT_EQ(erts::study::version_of_library_file("libfoo.so.6.18.3"), "6.18.3");
  EXPECT_EQ(erts::study::version_of_library_file("/lib/libbox2d.so.2"), "");  // the soname
  EXPECT_EQ(erts::study::version_of_library_file("/lib/libbox2d.so"), "");
  EXPECT_EQ(erts::study::version_of_library_file(""), "");
  // A different library version is a different build.
  auto q = p;
  q["box2d"] = "2.4.2";
  EXPECT_NE(erts::study::build_provenance(nlohmann::json(q).dump()), b);
}
