#include "envs/box2d/car_racing_track.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace erts::envs::box2d {

using namespace car_racing;

namespace {
double np_sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }
constexpr double kPi = std::numbers::pi;  // math.pi
}  // namespace

bool create_car_racing_track(rng::Generator& np_random, CarRacingTrack& out) {
  // Checkpoints (lines 335-351).
  auto& checkpoints = out.checkpoints;
  for (int c = 0; c < kCheckpoints; ++c) {
    const double noise = np_random.uniform(0, 2 * kPi * 1 / kCheckpoints);
    double alpha = 2 * kPi * c / kCheckpoints + noise;
    double rad = np_random.uniform(kTrackRad / 3, kTrackRad);
    if (c == 0) {
      alpha = 0;
      rad = 1.5 * kTrackRad;
    }
    if (c == kCheckpoints - 1) {
      alpha = 2 * kPi * c / kCheckpoints;
      out.start_alpha = 2 * kPi * (-0.5) / kCheckpoints;
      rad = 1.5 * kTrackRad;
    }
    checkpoints[c] = {alpha, rad * std::cos(alpha), rad * std::sin(alpha)};
  }

  // Go from one checkpoint to another (lines 354-413).
  double x = 1.5 * kTrackRad, y = 0, beta = 0;
  int dest_i = 0;
  int laps = 0;
  std::vector<std::array<double, 4>> track;
  int no_freeze = 2500;
  bool visited_other_side = false;
  double dest_x = 0, dest_y = 0;
  while (true) {
    double alpha = std::atan2(y, x);
    if (visited_other_side && alpha > 0) {
      laps += 1;
      visited_other_side = false;
    }
    if (alpha < 0) {
      visited_other_side = true;
      alpha += 2 * kPi;
    }
    while (true) {  // find destination from checkpoints
      bool failed = true;
      while (true) {
        const auto& cp = checkpoints[dest_i % kCheckpoints];
        dest_x = cp[1];
        dest_y = cp[2];
        if (alpha <= cp[0]) {
          failed = false;
          break;
        }
        dest_i += 1;
        if (dest_i % kCheckpoints == 0) break;
      }
      if (!failed) break;
      alpha -= 2 * kPi;
    }
    const double r1x = std::cos(beta);
    const double r1y = std::sin(beta);
    const double p1x = -r1y;
    const double p1y = r1x;
    const double dest_dx = dest_x - x;
    const double dest_dy = dest_y - y;
    double proj = r1x * dest_dx + r1y * dest_dy;
    while (beta - alpha > 1.5 * kPi) beta -= 2 * kPi;
    while (beta - alpha < -1.5 * kPi) beta += 2 * kPi;
    const double prev_beta = beta;
    proj *= kScale;
    if (proj > 0.3) beta -= std::min(kTrackTurnRate, std::abs(0.001 * proj));
    if (proj < -0.3) beta += std::min(kTrackTurnRate, std::abs(0.001 * proj));
    x += p1x * kTrackDetailStep;
    y += p1y * kTrackDetailStep;
    track.push_back({alpha, prev_beta * 0.5 + beta * 0.5, x, y});
    if (laps > 4) break;
    no_freeze -= 1;
    if (no_freeze == 0) break;
  }

  // Closed loop range i1..i2: the first loop is ignored, the second kept (lines 416-435).
  int i1 = -1, i2 = -1;
  int i = static_cast<int>(track.size());
  while (true) {
    i -= 1;
    if (i == 0) return false;
    const bool pass_through_start =
        track[i][0] > out.start_alpha && track[i - 1][0] <= out.start_alpha;
    if (pass_through_start && i2 == -1) {
      i2 = i;
    } else if (pass_through_start && i1 == -1) {
      i1 = i;
      break;
    }
  }
  // track = track[i1 : i2 - 1] (i1 < i2 here, both positive).
  out.track.assign(track.begin() + i1, track.begin() + std::max(i1, i2 - 1));
  auto& tr = out.track;
  const int n = static_cast<int>(tr.size());
  if (n == 0) return false;  // Python would raise IndexError on track[0]; unreachable in practice

  const double first_beta = tr[0][1];
  const double first_perp_x = std::cos(first_beta);
  const double first_perp_y = std::sin(first_beta);
  const double gx = first_perp_x * (tr[0][2] - tr[n - 1][2]);
  const double gy = first_perp_y * (tr[0][3] - tr[n - 1][3]);
  const double well_glued_together = std::sqrt(gx * gx + gy * gy);
  if (well_glued_together > kTrackDetailStep) return false;

  // Python's negative indices wrap around.
  auto at = [&](int k) -> const std::array<double, 4>& { return tr[((k % n) + n) % n]; };

  // Red-white border on hard turns (lines 450-463), in place as Gymnasium updates it.
  std::vector<bool> border(n, false);
  for (int k = 0; k < n; ++k) {
    bool good = true;
    double oneside = 0;
    for (int neg = 0; neg < kBorderMinCount; ++neg) {
      const double beta1 = at(k - neg - 0)[1];
      const double beta2 = at(k - neg - 1)[1];
      good = good && (std::abs(beta1 - beta2) > kTrackTurnRate * 0.2);
      oneside += np_sign(beta1 - beta2);
    }
    good = good && (std::abs(oneside) == kBorderMinCount);
    border[k] = good;
  }
  for (int k = 0; k < n; ++k)
    for (int neg = 0; neg < kBorderMinCount; ++neg) {
      const int j = (((k - neg) % n) + n) % n;
      border[j] = border[j] || border[k];
    }

  // Tiles (lines 466-523).
  out.tiles.clear();
  out.border_side.assign(n, 0.0);
  for (int k = 0; k < n; ++k) {
    const auto& p1 = at(k);
    const auto& p2 = at(k - 1);
    const double beta1 = p1[1], x1 = p1[2], y1 = p1[3];
    const double beta2 = p2[1], x2 = p2[2], y2 = p2[3];
    const CarRacingTrack::Point road1_l{x1 - kTrackWidth * std::cos(beta1), y1 - kTrackWidth * std::sin(beta1)};
    const CarRacingTrack::Point road1_r{x1 + kTrackWidth * std::cos(beta1), y1 + kTrackWidth * std::sin(beta1)};
    const CarRacingTrack::Point road2_l{x2 - kTrackWidth * std::cos(beta2), y2 - kTrackWidth * std::sin(beta2)};
    const CarRacingTrack::Point road2_r{x2 + kTrackWidth * std::cos(beta2), y2 + kTrackWidth * std::sin(beta2)};
    out.tiles.push_back({road1_l, road1_r, road2_r, road2_l});
    if (border[k]) out.border_side[k] = np_sign(beta2 - beta1);
  }
  out.border = std::move(border);
  return true;
}

CarRacingTrack generate_car_racing_track(rng::Generator& np_random) {
  CarRacingTrack t;
  while (true) {
    ++t.attempts;
    if (create_car_racing_track(np_random, t)) return t;
  }
}

}  // namespace erts::envs::box2d
