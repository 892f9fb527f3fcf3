// The results committed under docs/ against the code that would regenerate them: for every
// study report there, a sample of its cheap finished trials is re-run from the manifest the
// report names (`erts verify --against`), and each digest must equal the one the report prints.
// A change that moves a committed result fails here until the report is regenerated. Reports
// whose every trial took longer than kMaxTrialSeconds (the walker and CarRacing studies) have
// nothing sampled; the test says which. Label `committed`: `make test` runs it, the sanitizer
// build does not (the same trials, 10x slower, check nothing the digests do not).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/common/erts_process.hpp"

namespace {
namespace fs = std::filesystem;
using erts_test::q;

constexpr int kTrialsPerReport = 8;
constexpr double kMaxTrialSeconds = 3.0;

// Every report.md under docs/ whose first lines name a study (not a suite), sorted.
std::vector<std::string> study_reports() {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(ERTS_SOURCE_DIR) / "docs")) {
    if (e.path().filename() != "report.md") continue;
    if (erts_test::slurp(e.path()).find("\nStudy `") == std::string::npos) continue;
    out.push_back(fs::relative(e.path(), ERTS_SOURCE_DIR).string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class CommittedReport : public ::testing::TestWithParam<std::string> {};

TEST_P(CommittedReport, SampledTrialsReproduceItsDigests) {
  const fs::path report = fs::path(ERTS_SOURCE_DIR) / GetParam();
  const auto o = erts_test::run_erts("verify --against " + q(report.string()) + " --trials " +
                                     std::to_string(kTrialsPerReport) + " --max-trial-seconds " +
                                     std::to_string(kMaxTrialSeconds) + " --jobs 1");
  EXPECT_EQ(o.rc, 0) << o.out << o.err;
  EXPECT_EQ(o.out.find("DIFFERS"), std::string::npos) << o.out;
  std::cout << o.err;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = fs::path(info.param).parent_path().string();
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Docs, CommittedReport, ::testing::ValuesIn(study_reports()), test_name);

TEST(CommittedReports, TheCheapOnesAreSampled) {
  // The reports this check can sample (a trial within kMaxTrialSeconds): if one of these loses
  // its cheap trials, the check silently covers less, so the list is pinned.
  std::vector<std::string> sampled;
  for (const auto& r : study_reports()) {
    const auto o = erts_test::run_erts("verify --against " + q((fs::path(ERTS_SOURCE_DIR) / r).string()) +
                                       " --trials 1 --max-trial-seconds " +
                                       std::to_string(kMaxTrialSeconds) + " --jobs 1");
    ASSERT_EQ(o.rc, 0) << r << ": " << o.err;
    if (o.out.find("ok ") != std::string::npos) sampled.push_back(r);
  }
  const std::vector<std::string> want = {
      "docs/dqn-protocol-factorial/report.md",       "docs/kappa-sweep/report.md",
      "docs/paper-run/table1-cartpole-dqn/report.md", "docs/paper-run/table2-mountaincar-dqn/report.md",
      "docs/paper-run/table3-grpo/report.md",         "docs/table1-fitted/report.md"};
  EXPECT_EQ(sampled, want);
}

// A report whose digest was altered is caught, naming the trial; a suite's report is refused.
TEST(VerifyAgainst, AnAlteredDigestIsNamedAndASuiteReportRefused) {
  const fs::path dir = erts_test::fresh_dir("verify_against");
  fs::create_directories(dir / "docs" / "t1" / "tables");
  fs::create_directories(dir / "manifests");
  const fs::path src = fs::path(ERTS_SOURCE_DIR);
  fs::copy_file(src / "manifests" / "table1_cartpole_dqn.yaml",
                dir / "manifests" / "table1_cartpole_dqn.yaml");
  for (const auto& inc : fs::directory_iterator(src / "manifests"))
    if (inc.is_directory()) fs::copy(inc.path(), dir / "manifests" / inc.path().filename(),
                                     fs::copy_options::recursive);
  std::string text = erts_test::slurp(src / "docs/paper-run/table1-cartpole-dqn/report.md");
  const std::string digest = "1677c63ee9ad6258";  // Fixed tau=0.1, seed 0
  const auto at = text.find("`" + digest + "`");
  ASSERT_NE(at, std::string::npos);
  text.replace(at + 1, digest.size(), "0000000000000000");
  std::ofstream(dir / "docs" / "t1" / "report.md") << text;
  fs::copy_file(src / "docs/paper-run/table1-cartpole-dqn/tables/trials.csv",
                dir / "docs" / "t1" / "tables" / "trials.csv");
  const auto o = erts_test::run_erts("verify --against " + q((dir / "docs/t1/report.md").string()) +
                                     " --trials 3 --jobs 1");
  EXPECT_EQ(o.rc, 1) << o.out << o.err;
  EXPECT_NE(o.err.find("Fixed tau=0.1 seed 0: report 0000000000000000, now " + digest),
            std::string::npos)
      << o.err;

  const auto suite = erts_test::run_erts(
      "verify --against " + q((src / "docs/paper-run/report.md").string()));
  EXPECT_EQ(suite.rc, 2);
  EXPECT_NE(suite.err.find("the report of suite `paper`"), std::string::npos) << suite.err;
  const auto both = erts_test::run_erts("verify " + q(dir.string()) + " --against " +
                                        q((dir / "docs/t1/report.md").string()));
  EXPECT_EQ(both.rc, 2) << both.err;
  fs::remove_all(dir);
}

}  // namespace
