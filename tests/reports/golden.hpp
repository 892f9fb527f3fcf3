// Golden outputs of the report emitters, compared as text. To regenerate them on purpose
// (after a deliberate format change), run the test with ERTS_UPDATE_GOLDEN=1, e.g.
//   ERTS_UPDATE_GOLDEN=1 build/emitters_test
// and review the diff of tests/reports/golden/ before committing it.
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace erts::reports::testing {

inline const std::filesystem::path kGolden =
    std::filesystem::path(ERTS_SOURCE_DIR) / "tests/reports/golden";

inline void check_golden(const std::string& name, const std::string& text) {
  const std::filesystem::path p = kGolden / name;
  const char* update = std::getenv("ERTS_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::ofstream(p, std::ios::binary) << text;
    GTEST_SKIP() << "updated " << p;
  }
  std::ifstream f(p, std::ios::binary);
  ASSERT_TRUE(f) << "missing golden " << p << " (ERTS_UPDATE_GOLDEN=1 writes it)";
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(text, ss.str()) << "differs from " << p << "; ERTS_UPDATE_GOLDEN=1 rewrites it";
}

}  // namespace erts::reports::testing
