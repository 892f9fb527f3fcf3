// What each env's registration declares it offers an agent (EnvInfo::provides: the kind of its
// action space, which the manifest loader checks an agent against without building the env)
// is what the env built from the same parameters has: every registered env at its defaults,
// and CarRacing-v3 with `continuous` both ways.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "envs/registry.hpp"

namespace erts::envs {
namespace {

void expect_declared_is_built(const std::string& id, const RawParams& raw) {
  const EnvRegistry& reg = env_registry();
  const EnvInfo& info = reg.info(id);
  ASSERT_TRUE(info.provides) << id << " declares nothing";
  const ParamSet p = ParamSet::parse(info.schema, raw, "env " + id);
  const bool discrete = reg.make(id, raw)->action_space().discrete;
  const std::vector<std::string> want{std::string(discrete ? kDiscreteActions : kContinuousActions)};
  EXPECT_EQ(info.provides(p), want) << id;
}

TEST(EnvRegistry, EveryEnvDeclaresTheActionSpaceItHas) {
  for (const std::string& id : env_registry().ids()) expect_declared_is_built(id, {});
  for (const char* continuous : {"true", "false"})
    expect_declared_is_built("CarRacing-v3", {{"continuous", {continuous, "test"}}});
}

}  // namespace
}  // namespace erts::envs
