#include "envs/box2d/bipedal_walker_terrain.hpp"

#include <cmath>

namespace erts::envs::box2d {

using namespace walker;

namespace {
double np_sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

// _generate_clouds (lines 410-429): per cloud one uniform for x, then per vertex a uniform for
// its x offset and one for its y offset (the tuple is evaluated left to right).
void consume_cloud_draws(rng::Generator& np_random) {
  for (int c = 0; c < kTerrainLength / 20; ++c) {
    np_random.uniform(0, kTerrainLength);
    for (int a = 0; a < 5; ++a) {
      np_random.uniform(0, 5 * kTerrainStep);
      np_random.uniform(0, 5 * kTerrainStep);
    }
  }
}
}  // namespace

WalkerTerrain generate_walker_terrain(rng::Generator& np_random, bool hardcore) {
  enum State : std::int64_t { kGrass = 0, kStump = 1, kStairs = 2, kPit = 3, kStates = 4 };
  WalkerTerrain t;
  t.x.reserve(kTerrainLength);
  t.y.reserve(kTerrainLength);

  std::int64_t state = kGrass;
  double velocity = 0.0;
  double y = kTerrainHeight;
  std::int64_t counter = kTerrainStartpad;
  bool oneshot = false;
  std::int64_t stair_steps = 0, stair_width = 0, stair_height = 0;
  double original_y = 0;

  for (int i = 0; i < kTerrainLength; ++i) {
    const double x = i * kTerrainStep;
    t.x.push_back(x);

    if (state == kGrass && !oneshot) {  // lines 300-304
      velocity = 0.8 * velocity + 0.01 * np_sign(kTerrainHeight - y);
      if (i > kTerrainStartpad) velocity += np_random.uniform(-1, 1) / kScale;
      y += velocity;
    } else if (state == kPit && oneshot) {  // lines 306-326
      counter = np_random.integers(3, 5);
      WalkerTerrain::Quad poly{{{x, y},
                                {x + kTerrainStep, y},
                                {x + kTerrainStep, y - 4 * kTerrainStep},
                                {x, y - 4 * kTerrainStep}}};
      t.polygons.push_back(poly);
      for (auto& p : poly) p[0] = p[0] + kTerrainStep * static_cast<double>(counter);
      t.polygons.push_back(poly);
      counter += 2;
      original_y = y;
    } else if (state == kPit && !oneshot) {  // lines 328-331
      y = original_y;
      if (counter > 1) y -= 4 * kTerrainStep;
    } else if (state == kStump && oneshot) {  // lines 333-344
      counter = np_random.integers(1, 3);
      const double c = static_cast<double>(counter);
      t.polygons.push_back({{{x, y},
                             {x + c * kTerrainStep, y},
                             {x + c * kTerrainStep, y + c * kTerrainStep},
                             {x, y + c * kTerrainStep}}});
    } else if (state == kStairs && oneshot) {  // lines 346-374
      stair_height = np_random.random() > 0.5 ? +1 : -1;
      stair_width = np_random.integers(4, 5);
      stair_steps = np_random.integers(3, 5);
      original_y = y;
      for (std::int64_t s = 0; s < stair_steps; ++s) {
        const double x0 = x + static_cast<double>(s * stair_width) * kTerrainStep;
        const double x1 = x + static_cast<double>((1 + s) * stair_width) * kTerrainStep;
        const double y0 = y + static_cast<double>(s * stair_height) * kTerrainStep;
        const double y1 = y + static_cast<double>(-1 + s * stair_height) * kTerrainStep;
        t.polygons.push_back({{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}});
      }
      counter = stair_steps * stair_width;
    } else if (state == kStairs && !oneshot) {  // lines 376-379: s / stair_width is true division
      const std::int64_t s = stair_steps * stair_width - counter - stair_height;
      const double n = static_cast<double>(s) / static_cast<double>(stair_width);
      y = original_y + (n * static_cast<double>(stair_height)) * kTerrainStep;
    }

    oneshot = false;  // lines 381-391
    t.y.push_back(y);
    counter -= 1;
    if (counter == 0) {
      counter = np_random.integers(kTerrainGrass / 2, kTerrainGrass);
      if (state == kGrass && hardcore) {
        state = np_random.integers(1, kStates);
      } else {
        state = kGrass;
      }
      oneshot = true;
    }
  }
  consume_cloud_draws(np_random);
  return t;
}

}  // namespace erts::envs::box2d
