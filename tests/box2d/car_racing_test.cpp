// CarRacing-v3 against Gymnasium's own recordings (tests/data/gymnasium/carracing_tracks.jsonl):
// the generated tracks of seeds 0-4, and the 100 recorded steps of each seed replayed (rewards,
// flags and the hull's state after every step). The observation is not rendered yet (zeros), so
// the recordings' frames are not compared.
#include <png.h>

#include <functional>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "envs/box2d/car_racing_env.hpp"
#include "envs/box2d/car_racing_text.hpp"
#include "envs/box2d/car_racing_track.hpp"
#include "gymnasium_data.hpp"

namespace erts::envs::box2d_test {
namespace {

using box2d::CarRacingEnv;
using box2d::CarRacingPhysics;

const std::vector<nlohmann::json>& recordings() {
  static const auto recs = load_jsonl("carracing_tracks.jsonl");
  return recs;
}

const CarRacingEnv& as_car_racing(const Env& env) { return dynamic_cast<const CarRacingEnv&>(env); }

TEST(CarRacing, TrackEqualsGymnasiumBitForBit) {
  ASSERT_EQ(recordings().size(), 5u);
  for (const auto& rec : recordings()) {
    const auto seed = rec["seed"].get<std::uint64_t>();
    rng::Generator g(seed);
    const box2d::CarRacingTrack t = box2d::generate_car_racing_track(g);
    const auto& track = rec["track"];
    ASSERT_EQ(rec["tiles"].get<std::size_t>(), track.size()) << "seed " << seed;
    ASSERT_EQ(t.track.size(), track.size()) << "seed " << seed;
    ASSERT_EQ(t.tiles.size(), track.size()) << "seed " << seed;
    int differing = 0;
    for (std::size_t i = 0; i < track.size(); ++i)
      for (int k = 0; k < 4; ++k)
        if (t.track[i][k] != track[i][k].get<double>()) ++differing;
    EXPECT_EQ(differing, 0) << "seed " << seed << ": track components differing from Gymnasium's";
    EXPECT_EQ(t.track.front()[2], track[0][2].get<double>());
    EXPECT_EQ(t.track.back()[3], track[track.size() - 1][3].get<double>());
    std::printf("seed %llu: %zu tiles, %d attempt(s), track equal: %s\n", (unsigned long long)seed,
                t.track.size(), t.attempts, differing == 0 ? "yes" : "no");
  }
}

TEST(CarRacing, ResetBuildsTheTrackFromTheSeed) {
  auto env = make_env("CarRacing-v3");
  std::vector<float> obs(env->observation_space().flat_size());
  for (const auto& rec : recordings()) {
    const auto seed = rec["seed"].get<std::uint64_t>();
    env->reset(seed, obs);
    const auto& p = as_car_racing(*env).physics();
    ASSERT_EQ(p.track().track.size(), rec["track"].size()) << "seed " << seed;
    EXPECT_EQ(p.track().track[5][1], rec["track"][5][1].get<double>()) << "seed " << seed;
    // The car starts on tile 0 at rest; reset's step(None) pays for the tiles it touches.
    EXPECT_GE(p.tile_visited_count(), 1) << "seed " << seed;
  }
}

// One seed's replay: the number of leading steps whose reward, flags and hull state (x, y,
// angle, vx, vy, omega) all equal Gymnasium's exactly, and the largest hull-state difference
// over all 100 steps (the replay continues past a mismatch to measure it).
struct CarReplay {
  int matched = 0;
  int first_mismatch = -1;
  double max_hull_diff = 0;
  double max_reward_diff = 0;
  int flag_mismatches = 0;
};

CarReplay replay_car(Env& env, const nlohmann::json& rec) {
  CarReplay r;
  std::vector<float> obs(env.observation_space().flat_size());
  env.reset(rec["seed"].get<std::uint64_t>(), obs);
  const auto& p = as_car_racing(env).physics();
  const auto& actions = rec["actions"];
  for (std::size_t t = 0; t < actions.size(); ++t) {
    std::vector<float> a;
    for (const auto& v : actions[t]) a.push_back(static_cast<float>(v.get<double>()));
    const StepResult s = env.step(a, obs);
    const auto h = p.hull_state();
    const float mine[6] = {h.x, h.y, h.angle, h.vx, h.vy, h.omega};
    double hull_diff = 0;
    for (int k = 0; k < 6; ++k)
      hull_diff = std::max(hull_diff, std::abs(double(mine[k]) - rec["hull"][t][k].get<double>()));
    const double reward_diff = std::abs(s.reward - rec["rewards"][t].get<double>());
    const bool flags = s.terminated == rec["terminated"][t].get<bool>() &&
                       s.truncated == rec["truncated"][t].get<bool>();
    r.max_hull_diff = std::max(r.max_hull_diff, hull_diff);
    r.max_reward_diff = std::max(r.max_reward_diff, reward_diff);
    if (!flags) ++r.flag_mismatches;
    if (hull_diff == 0 && reward_diff == 0 && flags && r.first_mismatch < 0)
      ++r.matched;
    else if (r.first_mismatch < 0)
      r.first_mismatch = static_cast<int>(t);
    if (s.terminated || s.truncated) break;
  }
  return r;
}

TEST(CarRacing, ReplaysGymnasiumRolloutsBitForBit) {
  auto env = make_env("CarRacing-v3");
  for (const auto& rec : recordings()) {
    const auto seed = rec["seed"].get<std::uint64_t>();
    const CarReplay r = replay_car(*env, rec);
    const int steps = static_cast<int>(rec["actions"].size());
    std::printf("seed %llu: %d/%d steps equal; first mismatch %d; max |hull diff| %.3g, max |reward diff| %.3g\n",
                (unsigned long long)seed, r.matched, steps, r.first_mismatch, r.max_hull_diff,
                r.max_reward_diff);
    EXPECT_EQ(r.matched, steps) << "seed " << seed;
    EXPECT_EQ(r.max_hull_diff, 0.0) << "seed " << seed;
    EXPECT_EQ(r.max_reward_diff, 0.0) << "seed " << seed;
    EXPECT_EQ(r.flag_mismatches, 0) << "seed " << seed;
  }
}

// heuristics.json: Gymnasium's returns of three constant actions held for the first 100 steps
// after reset(seed), seeds 0-99 (one Gymnasium env reused across the seeds; erts builds a fresh
// world per reset, which changes at most the order of the sensor callbacks within a step). The
// return is the rewards summed in step order. Run on the physics alone (no frames drawn: the
// rewards do not depend on them), reset as Env::reset(seed) does, from default_rng(seed).
TEST(CarRacing, ConstantActionReturnsEqualGymnasiumsOver100Seeds) {
  const auto h = load_json("heuristics.json");
  const auto& by_action = h["envs"]["CarRacing-v3"]["by_action"];
  const std::vector<std::pair<std::string, std::vector<float>>> actions = {
      {"[0, 0.5, 0]", {0.0f, 0.5f, 0.0f}}, {"[0.1, 0.3, 0]", {0.1f, 0.3f, 0.0f}},
      {"[0, 0.7, 0.1]", {0.0f, 0.7f, 0.1f}}};
  // Seeds whose track took more than one _create_track attempt: their returns check the retry
  // path (each failed attempt's 24 draws consumed) as well.
  int retried = 0;
  for (int seed = 0; seed < 100; ++seed) {
    rng::Generator g(static_cast<std::uint64_t>(seed));
    if (box2d::generate_car_racing_track(g).attempts > 1) ++retried;
  }
  std::printf("%d of seeds 0-99 needed more than one track attempt\n", retried);
  EXPECT_GE(retried, 1) << "the retry path would go unchecked";
  CarRacingPhysics physics{box2d::CarRacingConfig{}};
  for (const auto& [key, act] : actions) {
    const std::array<double, 3> action{act[0], act[1], act[2]};
    const auto& rec = by_action[key];
    ASSERT_EQ(rec["returns"].size(), 100u) << key;
    int equal = 0;
    double worst = 0;
    for (int seed = 0; seed < 100; ++seed) {
      rng::Generator np_random(static_cast<std::uint64_t>(seed));
      physics.reset(np_random);
      double ret = 0;
      int len = 0;
      for (int t = 0; t < 100; ++t) {
        const auto out = physics.step_continuous(action);
        ret += out.reward;
        ++len;
        if (out.terminated) break;
      }
      const double diff = std::abs(ret - rec["returns"][seed].get<double>());
      worst = std::max(worst, diff);
      if (diff == 0 && len == rec["lengths"][seed].get<int>()) ++equal;
    }
    std::printf("action %s: %d/100 seeds with Gymnasium's return and length exactly; max |return diff| %.3g\n",
                key.c_str(), equal, worst);
    EXPECT_EQ(equal, 100) << key;
  }
}

// A recorded frame (96x96 RGB PNG) decoded with libpng's simplified API.
std::vector<std::uint8_t> load_frame(const std::string& name) {
  const std::string path = erts_test::gym_path("carracing/" + name);
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    throw std::runtime_error("test data missing or unreadable: " + path);
  img.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> buf(PNG_IMAGE_SIZE(img));
  if (img.width != 96 || img.height != 96 || !png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr))
    throw std::runtime_error("test data unreadable: not a 96x96 PNG: " + path);
  return buf;
}

// The reward counter's digits (pygame.font; car_racing_text.hpp) cover rows 87-91, columns 1-10
// of the 96x96 frame; this box (with a margin) is counted apart.
bool in_text_box(int row, int col) { return row >= 84 && col <= 14; }

struct FrameDiff {
  int outside = 0;       // pixels differing outside the text box
  int inside = 0;        // inside it
  int max_outside = 0;   // largest channel difference outside it
  int max_inside = 0;    // and inside it
  long abs_inside = 0;   // the sum of |difference| over the box's channels
};
FrameDiff diff_frame(const std::vector<float>& obs, const std::vector<std::uint8_t>& ref) {
  FrameDiff d;
  for (int r = 0; r < 96; ++r)
    for (int c = 0; c < 96; ++c) {
      int m = 0;
      for (int k = 0; k < 3; ++k) {
        const std::size_t i = (std::size_t(r) * 96 + std::size_t(c)) * 3 + std::size_t(k);
        m = std::max(m, std::abs(static_cast<int>(obs[i]) - static_cast<int>(ref[i])));
      }
      if (m == 0) continue;
      if (in_text_box(r, c)) {
        ++d.inside;
        d.max_inside = std::max(d.max_inside, m);
        for (int k = 0; k < 3; ++k) {
          const std::size_t i = (std::size_t(r) * 96 + std::size_t(c)) * 3 + std::size_t(k);
          d.abs_inside += std::abs(static_cast<int>(obs[i]) - static_cast<int>(ref[i]));
        }
      } else {
        ++d.outside;
        d.max_outside = std::max(d.max_outside, m);
      }
    }
  return d;
}

// Replays each recording on `env` and calls check(png, when) with env's observation in `obs`
// at every recorded frame (after reset and after steps 0, 1, 10, 50, 99).
void for_each_recorded_frame(envs::Env& env, std::vector<float>& obs,
                             const std::function<void(const std::string&, const std::string&, std::uint64_t)>& check) {
  for (const auto& rec : recordings()) {
    const auto seed = rec["seed"].get<std::uint64_t>();
    env.reset(seed, obs);
    check(rec["reset_frame"].get<std::string>(), "reset", seed);
    const auto& actions = rec["actions"];
    for (std::size_t t = 0; t < actions.size(); ++t) {
      std::vector<float> a;
      for (const auto& v : actions[t]) a.push_back(static_cast<float>(v.get<double>()));
      env.step(a, obs);
      const std::string key = std::to_string(t);
      if (rec["frames"].contains(key)) check(rec["frames"][key].get<std::string>(), "step " + key, seed);
    }
  }
}

// The observation against Gymnasium's frames after reset and after steps 0, 1, 10, 50, 99 of
// each seed: every pixel equal, the reward counter's too (counted apart: Debian's FreeSansBold
// is not pygame's copy of it, yet their hinted digits come out the same after the shrink; with
// no counter drawn, about 43 pixels differed in each frame). With pygame 2.6's double-precision draw_fillpoly instead of 2.5's integer
// one, 20 of these 30 frames differed in 1-21 pixels of the car; with the generic C smoothscale
// filters instead of the SSE ones, every frame differed by 1 in 15-40 pixels.
TEST(CarRacing, FramesEqualGymnasiums) {
  auto env = make_env("CarRacing-v3");
  std::vector<float> obs(env->observation_space().flat_size());
  int frames = 0, exact = 0, worst = 0;
  for_each_recorded_frame(*env, obs, [&](const std::string& name, const std::string& when, std::uint64_t seed) {
    const FrameDiff d = diff_frame(obs, load_frame(name));
    ++frames;
    if (d.outside == 0) ++exact;
    worst = std::max(worst, d.outside);
    std::printf("seed %llu %s: %d px differ outside the text box (max %d), %d inside (max %d, sum %ld)\n",
                (unsigned long long)seed, when.c_str(), d.outside, d.max_outside, d.inside, d.max_inside,
                d.abs_inside);
    EXPECT_EQ(d.outside, 0) << "seed " << seed << " " << when;
    EXPECT_EQ(d.inside, 0) << "seed " << seed << " " << when << ": the reward counter";
  });
  EXPECT_EQ(frames, 30);
  std::printf("%d/%d frames equal outside the text box; at most %d pixels differ\n", exact, frames, worst);
}

// render: fast against the same 30 frames: no 1000x800 canvas, each polygon's exact area
// coverage composited into the 96x96 frame. It differs from pygame's aliased drawing where edges
// cross pixels; the bounds below are this test's measurement, with a margin.
TEST(CarRacing, FastRenderAgainstGymnasiumsFrames) {
  envs::EnvRegistry reg;
  envs::register_box2d_envs(reg);
  auto env = reg.make("CarRacing-v3", {{"render", {"fast", "test"}}}, "test");
  std::vector<float> obs(env->observation_space().flat_size());
  long pixels = 0, differ = 0, differ8 = 0;
  double abs_sum = 0, worst_mean = 0;
  std::string worst_frame;
  long interior = 0, interior_differ = 0;
  int worst = 0;
  for_each_recorded_frame(*env, obs, [&](const std::string& name, const std::string&, std::uint64_t) {
    const std::vector<std::uint8_t> ref = load_frame(name);
    double mean_obs[3] = {0, 0, 0}, mean_ref[3] = {0, 0, 0};
    for (int r = 0; r < 96; ++r)
      for (int c = 0; c < 96; ++c) {
        int m = 0;
        for (int k = 0; k < 3; ++k) {
          const std::size_t i = (std::size_t(r) * 96 + std::size_t(c)) * 3 + std::size_t(k);
          mean_obs[k] += obs[i] / (96.0 * 96.0);
          mean_ref[k] += ref[i] / (96.0 * 96.0);
          const int dd = std::abs(static_cast<int>(obs[i]) - static_cast<int>(ref[i]));
          abs_sum += dd;
          m = std::max(m, dd);
        }
        ++pixels;
        differ += m > 0;
        differ8 += m > 8;
        worst = std::max(worst, m);
      }
    // Pixels inside a uniform region of the reference (its 3x3 neighbourhood one colour): no
    // polygon edge of pygame's reaches them, so they must come out exact, whatever the
    // polygons that tile the region (the road's tiles share edges: compositing them one by one
    // would leave a seam of what lies below at every shared edge).
    for (int r = 1; r < 95; ++r)
      for (int c = 1; c < 95; ++c) {
        bool uniform = true;
        for (int dr = -1; dr <= 1 && uniform; ++dr)
          for (int dc = -1; dc <= 1 && uniform; ++dc)
            for (int k = 0; k < 3; ++k)
              uniform = uniform && ref[((std::size_t(r + dr) * 96 + std::size_t(c + dc)) * 3) + std::size_t(k)] ==
                                       ref[(std::size_t(r) * 96 + std::size_t(c)) * 3 + std::size_t(k)];
        if (!uniform) continue;
        ++interior;
        bool same = true;
        for (int k = 0; k < 3; ++k) {
          const std::size_t i = (std::size_t(r) * 96 + std::size_t(c)) * 3 + std::size_t(k);
          same = same && static_cast<int>(obs[i]) == static_cast<int>(ref[i]);
        }
        interior_differ += !same;
      }
    for (int k = 0; k < 3; ++k)
      if (std::abs(mean_obs[k] - mean_ref[k]) > worst_mean) {
        worst_mean = std::abs(mean_obs[k] - mean_ref[k]);
        worst_frame = name + " channel " + std::to_string(k);
      }
  });
  const double f = double(differ) / double(pixels), f8 = double(differ8) / double(pixels);
  std::printf("render fast: %.2f%% of pixels differ, %.2f%% by more than 8, mean |diff| %.3f a channel, "
              "max %d; frame means within %.3f (%s)\n",
              100 * f, 100 * f8, abs_sum / (3.0 * double(pixels)), worst, worst_mean, worst_frame.c_str());
  std::printf("render fast: %ld of %ld pixels inside uniform regions differ\n", interior_differ, interior);
  // Measured (Debian 12, this commit; the whole frame, the counter's digits too): 17.6% of
  // pixels differ, 1.1% by more than 8, mean |diff| 0.26 a channel, max 60 (the car's and the
  // indicators' aliased edges); frame means within 0.55 a channel; no pixel inside a uniform
  // region differs (of 156,873). Before the road was composited as one layer: 18.6%, 3.7%, 0.44, and 333 pixels
  // inside uniform regions differed (the seams between tiles); both without the counter.
  EXPECT_EQ(interior_differ, 0);
  EXPECT_LT(f, 0.20);
  EXPECT_LT(f8, 0.02);
  EXPECT_LT(abs_sum / (3.0 * double(pixels)), 0.35);
  EXPECT_LT(worst_mean, 0.7);
}

// The counter's text is Python's f"{reward:04.0f}": ties to even, the sign inside the width.
TEST(CarRacing, ScoreStringIsPythons04_0f) {
  EXPECT_EQ(envs::box2d::score_string(-0.1), "-000");
  EXPECT_EQ(envs::box2d::score_string(0.0), "0000");
  EXPECT_EQ(envs::box2d::score_string(11.5), "0012");
  EXPECT_EQ(envs::box2d::score_string(12.5), "0012");
  EXPECT_EQ(envs::box2d::score_string(-5.6), "-006");
  EXPECT_EQ(envs::box2d::score_string(907.4), "0907");
  EXPECT_EQ(envs::box2d::score_string(12345.0), "12345");
}

TEST(CarRacing, SameSeedSameTrajectory) {
  auto a = make_env("CarRacing-v3");
  auto b = make_env("CarRacing-v3");
  std::vector<float> obs(a->observation_space().flat_size());
  b->reset(3, obs);  // b has run an episode before: reset(seed) depends on the seed alone
  for (int t = 0; t < 20; ++t) b->step(std::vector<float>{0.5f, 1.0f, 0.0f}, obs);
  a->reset(7, obs);
  b->reset(7, obs);
  for (int t = 0; t < 50; ++t) {
    const std::vector<float> act{std::sin(0.1f * t), 0.8f, t % 7 == 0 ? 0.5f : 0.0f};
    const StepResult ra = a->step(act, obs);
    const StepResult rb = b->step(act, obs);
    ASSERT_EQ(ra.reward, rb.reward) << t;
    const auto ha = as_car_racing(*a).physics().hull_state();
    const auto hb = as_car_racing(*b).physics().hull_state();
    ASSERT_EQ(ha.x, hb.x) << t;
    ASSERT_EQ(ha.angle, hb.angle) << t;
  }
}

TEST(CarRacing, RegisteredWithGymnasiumsParameters) {
  EnvRegistry r;
  register_box2d_envs(r);
  auto cont = r.make("CarRacing-v3");
  EXPECT_EQ(cont->max_episode_steps(), 1000);
  EXPECT_FALSE(cont->action_space().discrete);
  EXPECT_EQ(cont->action_space().low, (std::vector<double>{-1, 0, 0}));
  EXPECT_EQ(cont->observation_space().flat_size(), 96 * 96 * 3);
  const auto& cfg = as_car_racing(*cont).physics().config();
  EXPECT_TRUE(cfg.continuous);
  EXPECT_FALSE(cfg.domain_randomize);
  EXPECT_EQ(cfg.lap_complete_percent, 0.95);

  auto disc = r.make("CarRacing-v3", {{"continuous", {"false", "test"}},
                                      {"lap_complete_percent", {"0.5", "test"}}});
  ASSERT_TRUE(disc->action_space().discrete);
  EXPECT_EQ(disc->action_space().n, 5);
  EXPECT_EQ(as_car_racing(*disc).physics().config().lap_complete_percent, 0.5);
  std::vector<float> obs(disc->observation_space().flat_size());
  disc->reset(0, obs);
  const StepResult s = disc->step(3, obs);  // gas
  EXPECT_FALSE(s.terminated);
  EXPECT_THROW(disc->step(std::vector<float>{0, 1, 0}, obs), std::logic_error);
  EXPECT_THROW(r.make("CarRacing-v3", {{"continuous", {"maybe", "test"}}}), std::exception);

  // domain_randomize draws six colour components and a grass index before the track, so the
  // same seed gives another track.
  auto rnd = r.make("CarRacing-v3", {{"domain_randomize", {"true", "test"}}});
  rnd->reset(0, obs);
  const auto& rp = as_car_racing(*rnd).physics();
  EXPECT_TRUE(rp.config().domain_randomize);
  EXPECT_NE(rp.track().track[0][2], recordings()[0]["track"][0][2].get<double>());
  EXPECT_NE(rp.road_color()[0], 102.0);
}

// Leaving the playfield (|x| or |y| > 2000 / 6) ends the episode with reward -100 (line 604).
// No recording reaches it: gas 0.3 straight ahead from the start of seed 0's track (which, as
// every track, starts near (225, 0) heading +y) leaves it at y > 333.3 after about 310 steps
// (full gas spins the car on the grass instead).
TEST(CarRacing, LeavingThePlayfieldTerminatesWithMinus100) {
  CarRacingPhysics physics{box2d::CarRacingConfig{}};
  rng::Generator np_random(0);
  physics.reset(np_random);
  const std::array<double, 3> gas{0.0, 0.3, 0.0};
  int t = 0;
  CarRacingPhysics::Outcome out;
  for (; t < 2000 && !out.terminated; ++t) {
    out = physics.step_continuous(gas);
    if (!out.terminated) {
      ASSERT_LE(std::abs(double(physics.hull_state().y)), box2d::car_racing::kPlayfield) << t;
    }
  }
  ASSERT_TRUE(out.terminated) << "still on the playfield after " << t << " steps";
  const auto h = physics.hull_state();
  EXPECT_GT(double(h.y), box2d::car_racing::kPlayfield);
  EXPECT_EQ(out.reward, -100.0);
  EXPECT_FALSE(out.lap_finished);
  std::printf("off the playfield after %d steps at (%.1f, %.1f)\n", t, double(h.x), double(h.y));
}

// lap_complete_percent reaches FrictionDetector: a lap ends when tile 0 is touched with more
// than that fraction of the tiles visited. The car starts on tile 0 (reset's step(None) visits
// it), so with 0 the first step already ends the lap; with Gymnasium's 0.95 it does not.
TEST(CarRacing, LapCompletePercentEndsTheLap) {
  EnvRegistry r;
  register_box2d_envs(r);
  std::vector<float> obs(96 * 96 * 3);
  auto zero = r.make("CarRacing-v3", {{"lap_complete_percent", {"0", "test"}}});
  zero->reset(2, obs);
  const StepResult s0 = zero->step(std::vector<float>{0, 0, 0}, obs);
  EXPECT_TRUE(s0.terminated);
  auto def = r.make("CarRacing-v3");
  def->reset(2, obs);
  const StepResult s1 = def->step(std::vector<float>{0, 0, 0}, obs);
  EXPECT_FALSE(s1.terminated);
  EXPECT_EQ(s0.reward, s1.reward);  // the same tiles paid, minus 0.1
}

TEST(CarRacing, DiscreteGasDrivesForwardAndBrakeStops) {
  EnvRegistry r;
  register_box2d_envs(r);
  auto env = r.make("CarRacing-v3", {{"continuous", {"false", "test"}}});
  std::vector<float> obs(env->observation_space().flat_size());
  env->reset(1, obs);
  const auto& p = as_car_racing(*env).physics();
  for (int t = 0; t < 60; ++t) env->step(3, obs);
  const auto moving = p.hull_state();
  const double speed = std::hypot(double(moving.vx), double(moving.vy));
  EXPECT_GT(speed, 5.0);
  EXPECT_GT(p.tile_visited_count(), 3);
  for (int t = 0; t < 100; ++t) env->step(4, obs);
  const auto stopped = p.hull_state();
  EXPECT_LT(std::hypot(double(stopped.vx), double(stopped.vy)), 0.5 * speed);
}

}  // namespace
}  // namespace erts::envs::box2d_test

