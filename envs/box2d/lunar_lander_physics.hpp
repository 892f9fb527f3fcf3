// LunarLander physics: Gymnasium lunar_lander.py (commit 3f0476a8c) on Box2D 2.4.
// Moon terrain and helipad, lander and legs (reset(), lines 321-447), wind and turbulence,
// main and side engines with their dispersion, observation, reward and termination (step(),
// lines 471-665). Knows nothing of the Env interface (lunar_lander_env.hpp adapts it).
//
// Gymnasium runs Box2D 2.3; as BipedalWalkerPhysics, this class uses 2.3's revolute-joint limits,
// contact order and polygon mass properties (envs/box2d/box2d23_*), and erts's process-wide 2.3
// replacements of libbox2d functions do the rest. Gymnasium's recordings repeat bit for bit.
//
// Exhaust particles are left out: at this commit Gymnasium creates them only when rendering
// (lines 550-565, 602-612), and they never touch the lander. Every random draw is kept.
#pragma once
#include <array>
#include <memory>
#include <span>

#include "envs/rng/generator.hpp"

class b2World;
class b2Body;

namespace erts::envs::box2d {

// LunarLander.__init__ keyword arguments (lines 212-248), with Gymnasium's defaults.
struct LunarLanderConfig {
  bool continuous = false;
  double gravity = -10.0;  // must lie in (-12, 0)
  bool enable_wind = false;
  double wind_power = 15.0;       // recommended [0, 20]
  double turbulence_power = 1.5;  // recommended [0, 2]
};

class ContactOrder23;

class LunarLanderPhysics {
 public:
  static constexpr int kObsDim = 8;
  struct Outcome {
    double reward = 0;
    bool terminated = false;
  };

  explicit LunarLanderPhysics(const LunarLanderConfig& cfg);
  ~LunarLanderPhysics();
  LunarLanderPhysics(const LunarLanderPhysics&) = delete;
  LunarLanderPhysics& operator=(const LunarLanderPhysics&) = delete;

  // reset() after super().reset(seed): a new b2World (line 333, as Gymnasium), terrain, lander
  // with its random push, wind indices, legs, then step(0) / step([0, 0]).
  void reset(rng::Generator& np_random, std::span<float, kObsDim> obs);
  // Discrete step: 0 nop, 1 left engine, 2 main engine, 3 right engine.
  Outcome step_discrete(int action, rng::Generator& np_random, std::span<float, kObsDim> obs);
  // Continuous step: clipped to [-1, 1] in float64 (line 510), as Gymnasium does.
  Outcome step_continuous(std::span<const double, 2> action, rng::Generator& np_random,
                          std::span<float, kObsDim> obs);

  const LunarLanderConfig& config() const { return cfg_; }
  const b2World& world() const { return *world_; }  // for profiling and tests

 private:
  class ContactDetector;
  // The shared part of step(): wind, dispersion draws, engine impulses, world step, state.
  // main_power / side_power are Gymnasium's m_power / s_power (0 when the engine is off),
  // side_direction is -1 (left) / +1 (right).
  Outcome advance(double main_power, double side_power, double side_direction,
                  rng::Generator& np_random, std::span<float, kObsDim> obs);
  void sort_contacts(bool world_list);

  LunarLanderConfig cfg_;
  std::unique_ptr<b2World> world_;
  std::unique_ptr<ContactDetector> contacts_;
  std::unique_ptr<ContactOrder23> order_;
  b2Body* moon_ = nullptr;
  b2Body* lander_ = nullptr;
  std::array<b2Body*, 2> legs_{};
  std::array<bool, 2> ground_contact_{};
  bool game_over_ = false;
  bool has_prev_shaping_ = false;
  double prev_shaping_ = 0;
  double helipad_y_ = 0;
  std::int64_t wind_idx_ = 0, torque_idx_ = 0;
};

}  // namespace erts::envs::box2d
