// Bit-exact checks of envs/rng against numpy 1.24's own outputs
// (tests/data/numpy_rng.json, recorded with np.random.default_rng / SeedSequence).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "envs/rng/generator.hpp"
#include "envs/rng/seed_sequence.hpp"
#include "tests/common/testdata.hpp"

namespace {
using erts::rng::Generator;
using erts::rng::PCG64;
using erts::rng::SeedSequence;
using erts::rng::u128;
using nlohmann::json;

const json& data() {
  static const json j = erts_test::load_json_file(erts_test::testdata_path("numpy_rng.json"));
  return j;
}

std::uint64_t u64(const json& v) {
  return v.is_string() ? std::stoull(v.get<std::string>()) : v.get<std::uint64_t>();
}
u128 u128_of(const std::string& s) {
  u128 x = 0;
  for (char c : s) x = x * 10 + static_cast<unsigned>(c - '0');
  return x;
}
// The recordings store floats as Python repr() (shortest round-trip), so strtod is exact.
double dbl(const json& v) { return std::strtod(v.get<std::string>().c_str(), nullptr); }

TEST(NumpyRng, HasEverySeed) { EXPECT_EQ(data()["seeds"].size(), 5u); }

TEST(NumpyRng, SeedSequenceGenerateState) {
  for (const auto& c : data()["seeds"]) {
    std::uint64_t seed = u64(c["seed"]);
    SCOPED_TRACE("seed " + std::to_string(seed));
    SeedSequence ss(seed);
    auto w32 = ss.generate_state_u32(4);
    const auto& e32 = c["seed_sequence_generate_state_4_uint32"];
    ASSERT_EQ(e32.size(), 4u);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(w32[i], u64(e32[i])) << i;
    auto w64 = ss.generate_state_u64(4);
    const auto& e64 = c["seed_sequence_generate_state_4_uint64 (what PCG64 consumes)"];
    ASSERT_EQ(e64.size(), 4u);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(w64[i], u64(e64[i])) << i;
  }
}

TEST(NumpyRng, Pcg64InitialStateAndRawOutputs) {
  for (const auto& c : data()["seeds"]) {
    std::uint64_t seed = u64(c["seed"]);
    SCOPED_TRACE("seed " + std::to_string(seed));
    PCG64 bg{SeedSequence(seed)};
    const auto& st = c["pcg64_initial_state"];
    EXPECT_TRUE(bg.state().state == u128_of(st["state"].get<std::string>()));
    EXPECT_TRUE(bg.state().inc == u128_of(st["inc"].get<std::string>()));
    EXPECT_EQ(bg.state().has_uint32 ? 1 : 0, st["has_uint32"].get<int>());
    EXPECT_EQ(bg.state().uinteger, st["uinteger"].get<std::uint32_t>());
    const auto& raw = c["pcg64_random_raw_8"];
    ASSERT_EQ(raw.size(), 8u);
    for (const auto& r : raw) EXPECT_EQ(bg.next_u64(), u64(r));
  }
}

TEST(NumpyRng, GeneratorMethodsEachOnAFreshGenerator) {
  for (const auto& c : data()["seeds"]) {
    std::uint64_t seed = u64(c["seed"]);
    SCOPED_TRACE("seed " + std::to_string(seed));
    {
      Generator g(seed);
      for (const auto& v : c["random_8"]) EXPECT_EQ(g.random(), dbl(v));
    }
    {
      Generator g(seed);
      for (const auto& v : c["uniform_m1.5_2.5_8"]) EXPECT_EQ(g.uniform(-1.5, 2.5), dbl(v));
    }
    {
      Generator g(seed);
      for (const auto& v : c["integers_0_10_8"]) EXPECT_EQ(g.integers(0, 10), v.get<std::int64_t>());
    }
    {
      Generator g(seed);
      for (const auto& v : c["integers_5_1000_8"])
        EXPECT_EQ(g.integers(5, 1000), v.get<std::int64_t>());
    }
  }
}

TEST(NumpyRng, ExtrasUsedByTheEnvs) {
  for (const auto& c : data()["seeds"]) {
    std::uint64_t seed = u64(c["seed"]);
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto& x = c["extras"];
    {
      Generator g(seed);  // CartPole reset: uniform(-0.05, 0.05, size=4)
      for (const auto& v : x["uniform_-0.05_0.05_size4 (CartPole reset)"])
        EXPECT_EQ(g.uniform(-0.05, 0.05), dbl(v));
    }
    {
      Generator g(seed);
      for (const auto& v : x["uniform_-0.6_-0.4 (MountainCar reset)"])
        EXPECT_EQ(g.uniform(-0.6, -0.4), dbl(v));
    }
    {
      Generator g(seed);  // Pendulum reset: one vector call, element i with its own bounds
      const auto& e = x["uniform_low=-[pi,1]_high=[pi,1] (Pendulum reset)"];
      ASSERT_EQ(e.size(), 2u);
      EXPECT_EQ(g.uniform(-M_PI, M_PI), dbl(e[0]));
      EXPECT_EQ(g.uniform(-1.0, 1.0), dbl(e[1]));
    }
    {
      Generator g(seed);
      for (const auto& v : x["integers_3 (single arg, CarRacing)"])
        EXPECT_EQ(g.integers(0, 3), v.get<std::int64_t>());
    }
    {
      Generator g(seed);
      for (const auto& v : x["integers_-9999_9999"])
        EXPECT_EQ(g.integers(-9999, 9999), v.get<std::int64_t>());
    }
    {
      Generator g(seed);
      for (const auto& v : x["integers_3_5"]) EXPECT_EQ(g.integers(3, 5), v.get<std::int64_t>());
    }
  }
}

// integers() consumes 32-bit halves (buffered), random()/uniform() whole 64-bit outputs: the
// interleaving must match numpy's, not only each method alone.
TEST(NumpyRng, InterleavedSequenceOnOneGenerator) {
  int checked = 0;
  for (const auto& c : data()["seeds"]) {
    std::uint64_t seed = u64(c["seed"]);
    SCOPED_TRACE("seed " + std::to_string(seed));
    Generator g(seed);
    for (const auto& step : c["extras"]["interleaved_sequence_one_generator"]) {
      const std::string what = step[0].get<std::string>();
      if (what == "integers_0_10") {
        EXPECT_EQ(g.integers(0, 10), step[1].get<std::int64_t>());
      } else if (what == "integers_5_1000") {
        EXPECT_EQ(g.integers(5, 1000), step[1].get<std::int64_t>());
      } else if (what == "random") {
        EXPECT_EQ(g.random(), dbl(step[1]));
      } else if (what == "uniform_-1.5_2.5") {
        EXPECT_EQ(g.uniform(-1.5, 2.5), dbl(step[1]));
      } else {
        ADD_FAILURE() << "unknown draw kind " << what;
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 5 * 7);
}

TEST(NumpyRng, SpawnChildren) {
  const auto& cases = data()["spawn"]["cases"];
  ASSERT_FALSE(cases.empty());
  for (const auto& c : cases) {
    std::uint64_t seed = u64(c["seed"]);
    SCOPED_TRACE("seed " + std::to_string(seed));
    SeedSequence parent(seed);
    auto kids = parent.spawn(3);
    ASSERT_EQ(kids.size(), c["children"].size());
    for (std::size_t i = 0; i < kids.size(); ++i) {
      const auto& e = c["children"][i];
      SCOPED_TRACE("child " + std::to_string(i));
      std::vector<std::uint32_t> key;
      for (const auto& k : e["spawn_key"]) key.push_back(k.get<std::uint32_t>());
      EXPECT_EQ(kids[i].spawn_key(), key);
      // Explicit construction with the same spawn key gives the same child.
      SeedSequence explicit_child(seed, key);
      auto w = kids[i].generate_state_u32(4);
      EXPECT_EQ(explicit_child.generate_state_u32(4), w);
      for (int k = 0; k < 4; ++k) EXPECT_EQ(w[k], u64(e["generate_state_u32x4"][k]));
      PCG64 bg(kids[i]);
      for (const auto& r : e["first_raw_u64"]) EXPECT_EQ(bg.next_u64(), u64(r));
      Generator g(kids[i]);
      for (const auto& r : e["first_random"]) EXPECT_EQ(g.random(), dbl(r));
    }
    // A second spawn continues the count: its first child has key (3,).
    auto more = parent.spawn(1);
    EXPECT_EQ(more[0].spawn_key(), std::vector<std::uint32_t>{3});
    EXPECT_EQ(parent.child(3).generate_state_u32(4), more[0].generate_state_u32(4));
  }
}

TEST(NumpyRng, IntegersStayInRangeAndCoverIt) {
  Generator g(7);
  int seen[7] = {};
  for (int i = 0; i < 7000; ++i) {
    auto v = g.integers(-3, 4);
    ASSERT_GE(v, -3);
    ASSERT_LT(v, 4);
    ++seen[v + 3];
  }
  for (int c : seen) EXPECT_GT(c, 800);
  // A range wider than 2**32 takes the 64-bit path.
  for (int i = 0; i < 1000; ++i) {
    auto v = g.integers(-(1LL << 40), 1LL << 40);
    ASSERT_GE(v, -(1LL << 40));
    ASSERT_LT(v, 1LL << 40);
  }
}

TEST(NumpyRng, DifferentSeedsDiffer) {
  Generator a(0), b(1);
  EXPECT_NE(a.random(), b.random());
}

}  // namespace
