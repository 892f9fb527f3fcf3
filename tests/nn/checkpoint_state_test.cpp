// nn::CheckpointState: one description written and read back; `when` groups; shapes kept.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "components/nn/checkpoint_state.hpp"

namespace erts::nn {
namespace {

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string(name) + "." + std::to_string(::getpid()) + ".ckpt"))
      .string();
}

// `s` saved to a file of its own; the caller removes it.
std::string save_to(const CheckpointState& s, const char* name) {
  const std::string path = temp_path(name);
  CheckpointWriter w;
  s.save(w);
  w.write(path);
  return path;
}

// The variables of a small agent and their one description.
struct Vars {
  std::int64_t steps = 0;
  int slot = 0;
  double best = 0;
  std::vector<float> params = std::vector<float>(3), actions;
  std::vector<double> returns;
  std::vector<std::uint8_t> flags = std::vector<std::uint8_t>(2);
  std::vector<int> acts = std::vector<int>(2);
  Matrix<float> cur = Matrix<float>::Zero(2, 2), h0;
  rng::Generator gen{7};
  bool filled = false;
  std::vector<float> kept = std::vector<float>(2);
  int loaded_hook = 0;
  CheckpointState state;
  Vars() {
    state.add("steps", steps);
    state.add("slot", slot);
    state.add("best", best);
    state.add("params", std::span<float>(params));
    state.add("actions", actions);
    state.add("returns", returns);
    state.add("flags", flags);
    state.add("acts", acts);
    state.add("cur", cur);
    state.add("h0", h0, 2);
    state.add("gen", gen);
    state.add([this](CheckpointWriter& w) { w.add_int("filled", filled ? 1 : 0); },
              [this](const CheckpointReader& r) { filled = r.read_int("filled") != 0; });
    state.when([this] { return filled; }).add("kept", kept);
    state.add([](CheckpointWriter&) {}, [this](const CheckpointReader&) { ++loaded_hook; });
  }
};

TEST(CheckpointState, OneDescriptionRoundTripsEveryKindBitForBit) {
  Vars a;
  a.steps = 123456789012;
  a.slot = 3;
  a.best = -0.1;
  a.params = {1.5f, -2.25f, 1e-30f};
  a.actions = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f};
  a.returns = {1.0 / 3.0, -7};
  a.flags = {1, 0};
  a.acts = {4, -1};
  a.cur << 1, 2, 3, 4;
  a.h0 = Matrix<float>::Constant(2, 3, 0.5f);
  a.gen.integers(0, 100);
  a.filled = true;
  a.kept = {9, 8};
  const std::string path = save_to(a.state, "cs_roundtrip");

  Vars b;
  b.state.load(CheckpointReader(path));
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_EQ(b.slot, 3);
  EXPECT_EQ(b.best, -0.1);
  EXPECT_EQ(b.params, a.params);
  EXPECT_EQ(b.actions, a.actions);  // variable size: takes the stored size
  EXPECT_EQ(b.returns, a.returns);
  EXPECT_EQ(b.flags, a.flags);
  EXPECT_EQ(b.acts, a.acts);
  EXPECT_EQ(b.cur, a.cur);
  EXPECT_EQ(b.h0.rows(), 2);  // rows given: 2 x (6 / 2)
  EXPECT_EQ(b.h0.cols(), 3);
  EXPECT_EQ(b.h0, a.h0);
  EXPECT_EQ(b.gen.integers(0, 1 << 30), a.gen.integers(0, 1 << 30));
  EXPECT_TRUE(b.filled);
  EXPECT_EQ(b.kept, a.kept);
  EXPECT_EQ(b.loaded_hook, 1);
  std::filesystem::remove(path);
}

TEST(CheckpointState, AWhenGroupIsWrittenAndReadOnlyWhileItsConditionHolds) {
  Vars a;
  a.filled = false;
  a.kept = {9, 8};
  const std::string path = save_to(a.state, "cs_when");
  const CheckpointReader r(path);
  EXPECT_FALSE(r.has("kept"));
  Vars b;
  b.kept = {1, 1};
  b.state.load(r);  // reads filled = false first, so it does not look for "kept"
  EXPECT_FALSE(b.filled);
  EXPECT_EQ(b.kept, (std::vector<float>{1, 1}));
  std::filesystem::remove(path);
}

TEST(CheckpointState, AFixedSizeEntryOfAnotherSizeIsRefused) {
  Vars a;
  const std::string path = save_to(a.state, "cs_size");
  std::vector<float> four(4);
  CheckpointState other;
  other.add("params", std::span<float>(four));  // 3 stored
  EXPECT_THROW(other.load(CheckpointReader(path)), CheckpointError);
  Matrix<float> wrong = Matrix<float>::Zero(3, 3);  // 4 stored, shape kept
  CheckpointState m;
  m.add("cur", wrong);
  EXPECT_THROW(m.load(CheckpointReader(path)), CheckpointError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace erts::nn
