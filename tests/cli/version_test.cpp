// `erts --version` names the release and the build: the hash of the code it was compiled from
// (what --reuse and `erts merge` compare) and its commit.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "tests/common/erts_process.hpp"

namespace {

TEST(Version, NamesTheReleaseAndTheBuildsCode) {
  const auto r = erts_test::run_erts("--version");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(std::regex_search(
      r.out, std::regex(R"(^erts [0-9]+\.[0-9]+\.[0-9]+ \(code ([0-9a-f]{40}|unknown), commit ([0-9a-f]{40}|unknown)(, with uncommitted changes)?\)\n$)")))
      << r.out;
}

}  // namespace
