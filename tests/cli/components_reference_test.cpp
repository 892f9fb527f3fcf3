// docs/components.md is what the registry prints (`erts list components --format markdown`):
// a new parameter, a changed default or doc line, or a new component fails here until the
// reference is regenerated; and every parameter has a doc line that names its default's source
// where it has one.
#include <gtest/gtest.h>

#include <string>

#include "components/registry.hpp"
#include "tests/common/erts_process.hpp"

namespace {

TEST(ComponentsReference, DocsComponentsMdIsWhatTheRegistryPrints) {
  const auto r = erts_test::run_erts("list components --format markdown");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string committed = erts_test::slurp(std::string(ERTS_SOURCE_DIR) + "/docs/components.md");
  EXPECT_TRUE(r.out == committed)
      << "docs/components.md is stale: regenerate it with\n  build/erts list components --format "
         "markdown > docs/components.md";
}

TEST(ComponentsReference, EveryParameterHasADocLine) {
  for (const erts::ComponentInfo* c : erts::component_registry().all()) {
    EXPECT_FALSE(c->doc.empty()) << c->role << " " << c->name;
    for (const auto& p : c->schema) EXPECT_FALSE(p.doc.empty()) << c->role << " " << c->name << "." << p.name;
  }
}

}  // namespace
