// CarRacing's track generator: Gymnasium car_racing.py CarRacing._create_track (commit
// 3f0476a8c), with reset()'s retry loop around it.
//
// Pure geometry and random draws, no Box2D: the physics builds one static sensor body per tile
// from this description, in the order Gymnasium creates them. Every draw is made from
// np_random in Gymnasium's order (two uniform draws per checkpoint, twelve checkpoints per
// attempt, a new attempt after each failed one), and the arithmetic is Python's float64 in
// Python's order with the same libm calls (cos, sin, atan2, sqrt), so the track equals
// Gymnasium's bit for bit.
#pragma once
#include <array>
#include <vector>

#include "envs/rng/generator.hpp"

namespace erts::envs::box2d {

// Constants of car_racing.py lines 35-58 and car_dynamics.py lines 30-36.
namespace car_racing {
inline constexpr double kScale = 6.0;
inline constexpr double kTrackRad = 900 / kScale;
inline constexpr double kPlayfield = 2000 / kScale;
inline constexpr double kFps = 50;
inline constexpr double kTrackDetailStep = 21 / kScale;
inline constexpr double kTrackTurnRate = 0.31;
inline constexpr double kTrackWidth = 40 / kScale;
inline constexpr double kBorder = 8 / kScale;
inline constexpr int kBorderMinCount = 4;
inline constexpr int kCheckpoints = 12;
inline constexpr int kStateW = 96, kStateH = 96;
}  // namespace car_racing

struct CarRacingTrack {
  using Point = std::array<double, 2>;
  using Quad = std::array<Point, 4>;
  // The successful attempt's checkpoints: (alpha, x, y).
  std::array<std::array<double, 3>, car_racing::kCheckpoints> checkpoints{};
  double start_alpha = 0;
  // self.track: (alpha, beta, x, y) per tile; tile i joins track[i - 1] and track[i].
  std::vector<std::array<double, 4>> track;
  // The tiles' vertices as Gymnasium gives them to polygonShape: road1_l, road1_r, road2_r,
  // road2_l.
  std::vector<Quad> tiles;
  // Red-white kerb on hard turns (drawn only) and its side (np.sign(beta2 - beta1)).
  std::vector<bool> border;
  std::vector<double> border_side;
  int attempts = 0;  // _create_track calls, the last one successful
};

// One _create_track attempt; false (Gymnasium's "return False") leaves `out` partial.
bool create_car_racing_track(rng::Generator& np_random, CarRacingTrack& out);

// reset()'s `while True: success = self._create_track()`.
CarRacingTrack generate_car_racing_track(rng::Generator& np_random);

}  // namespace erts::envs::box2d
