// The image observation wrappers (envs/image_wrappers.hpp) on CarRacing-v3, each against the
// unwrapped env stepped by hand with the same seed and actions: grayscale, an area resize, the
// frame stack, the frame skip's summed rewards, and that a wrapped env's episode is the inner
// env's (the same track, the same termination).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "envs/image_wrappers.hpp"
#include "envs/registry.hpp"

namespace erts::envs {
namespace {

std::unique_ptr<Env> make(const std::vector<std::pair<std::string, std::string>>& sets) {
  static EnvRegistry reg = [] {
    EnvRegistry r;
    register_box2d_envs(r);
    return r;
  }();
  RawParams p;
  for (const auto& [k, v] : sets) p[k] = {v, "test"};
  return reg.make("CarRacing-v3", p, "test");
}

const std::vector<float> kAction = {0.1f, 0.6f, 0.0f};

TEST(ImageWrappers, GrayscaleResizeAndStackAgainstTheRawFrames) {
  auto raw = make({});
  auto wrapped = make({{"grayscale", "true"}, {"resize", "48"}, {"frame_stack", "3"}});
  EXPECT_EQ(wrapped->observation_space().shape, (std::vector<int>{48, 48, 3}));
  std::vector<float> r(96 * 96 * 3), w(48 * 48 * 3);
  raw->reset(7, r);
  wrapped->reset(7, w);
  auto expect_frame = [&](const std::vector<float>& frame, int slot) {
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 48; ++x) {
        double sum = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            const float* p = frame.data() + ((2 * y + dy) * 96 + 2 * x + dx) * 3;
            sum += std::nearbyint(0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]);
          }
        ASSERT_EQ(w[static_cast<std::size_t>((y * 48 + x) * 3 + slot)], static_cast<float>(std::nearbyint(sum / 4)))
            << "pixel " << y << "," << x << " slot " << slot;
      }
  };
  for (int slot = 0; slot < 3; ++slot) expect_frame(r, slot);  // reset: every slot the reset frame
  std::vector<std::vector<float>> frames = {r};
  for (int t = 0; t < 4; ++t) {
    const auto a = raw->step(kAction, r);
    const auto b = wrapped->step(kAction, w);
    EXPECT_EQ(a.reward, b.reward);
    frames.push_back(r);
    const std::size_t n = frames.size();
    expect_frame(frames[n - 1], 2);  // newest last
    expect_frame(frames[n - 2], 1);
    expect_frame(frames[n >= 3 ? n - 3 : 0], 0);
  }
}

// 96 -> 64 (carracing_erts.yaml's shrink): each output pixel averages a 1.5 x 1.5 area with
// weights 1, 0.5 at its borders; checked against that sum written out for the four pixel
// phases of the pattern.
TEST(ImageWrappers, AFractionalResizeAveragesTheAreaWithBorderWeights) {
  auto raw = make({{"grayscale", "true"}});
  auto wrapped = make({{"grayscale", "true"}, {"resize", "64"}});
  std::vector<float> r(96 * 96), w(64 * 64);
  raw->reset(5, r);
  wrapped->reset(5, w);
  auto in = [&](int y, int x) { return double(r[static_cast<std::size_t>(y * 96 + x)]); };
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      // Output y covers input [1.5 y, 1.5 y + 1.5): an even y takes row 1.5y whole and half of
      // the next; an odd y half of row floor(1.5y) and the next whole.
      auto spans = [](int o) {
        const int i0 = (3 * o) / 2;
        return o % 2 == 0 ? std::vector<std::pair<int, double>>{{i0, 1.0}, {i0 + 1, 0.5}}
                          : std::vector<std::pair<int, double>>{{i0, 0.5}, {i0 + 1, 1.0}};
      };
      double sum = 0;
      for (auto [iy, wy] : spans(y))
        for (auto [ix, wx] : spans(x)) sum += wy * wx * in(iy, ix);
      ASSERT_EQ(w[static_cast<std::size_t>(y * 64 + x)], static_cast<float>(std::nearbyint(sum / 2.25)))
          << "pixel " << y << "," << x;
    }
}

TEST(ImageWrappers, FrameSkipSumsTheRewardsOfTheRepeatedFrames) {
  auto raw = make({});
  auto wrapped = make({{"frame_skip", "4"}});
  EXPECT_EQ(wrapped->observation_space().shape, (std::vector<int>{96, 96, 3}));
  std::vector<float> r(96 * 96 * 3), w(r.size());
  raw->reset(3, r);
  wrapped->reset(3, w);
  EXPECT_EQ(r, w);
  for (int t = 0; t < 30; ++t) {
    double sum = 0;
    bool done = false;
    for (int k = 0; k < 4 && !done; ++k) {
      const auto s = raw->step(kAction, r);
      sum += s.reward;
      done = s.terminated || s.truncated;
    }
    const auto b = wrapped->step(kAction, w);
    ASSERT_DOUBLE_EQ(b.reward, sum) << "step " << t;
    ASSERT_EQ(r, w) << "step " << t;
  }
}

TEST(ImageWrappers, TheEpisodeIsTheInnerEnvsAndItsGeneratorToo) {
  // 1000 frames at skip 8: the inner TimeLimit truncates on the 125th agent step.
  auto wrapped = make({{"frame_skip", "8"}, {"grayscale", "true"}});
  std::vector<float> w(96 * 96);
  wrapped->reset(11, w);
  int steps = 0;
  StepResult s;
  do {
    s = wrapped->step(std::vector<float>{0.0f, 0.0f, 0.0f}, w);
    ++steps;
  } while (!s.terminated && !s.truncated);
  EXPECT_TRUE(s.truncated);
  EXPECT_EQ(steps, 125);
  // An unseeded reset continues the generator as the inner env's does.
  auto raw = make({});
  std::vector<float> r(96 * 96 * 3), r2(r.size());
  raw->reset(11, r);
  for (int k = 0; k < 1000 && !raw->needs_reset(); ++k) raw->step(std::vector<float>{0.0f, 0.0f, 0.0f}, r);
  raw->reset(std::nullopt, r);
  auto gray = make({{"grayscale", "true"}});
  std::vector<float> g(96 * 96);
  gray->reset_from(wrapped->generator(), g);
  for (int i = 0; i < 96 * 96; ++i) {
    const float* p = r.data() + i * 3;
    ASSERT_EQ(g[static_cast<std::size_t>(i)], std::nearbyint(0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2])) << i;
  }
}

}  // namespace
}  // namespace erts::envs
