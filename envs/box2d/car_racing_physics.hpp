// CarRacing physics: Gymnasium car_racing.py (CarRacing reset / step, FrictionDetector) and
// car_dynamics.py (Car) at commit 3f0476a8c, on Box2D 2.4 made to behave as 2.3 (see
// bipedal_walker_physics.hpp: the process-wide box2d23_* solver, broad phase and joint ports).
//
// The world: a zero-gravity b2World; one static body per track tile with a sensor polygon; the
// car's hull (four polygons, density 1) and four wheels (density 0.1, category 0x20, mask 0x1)
// joined to it by 2.3 revolute joints with motor and +-0.4 rad limit. Every contact is a
// sensor's, so Box2D solves only the joints; the tiles act through FrictionDetector's
// Begin/EndContact callbacks (a wheel's tile set sets its friction limit; a first visit pays
// 1000 / N). Car.step's friction model runs in float64 as Python computes it, reading Box2D's
// float32 state and handing it float32 forces.
//
// Not ported: the skid-mark particles (drawn only, and not in the state_pixels observation). The
// observation is drawn from this state by car_racing_render.
//
// Unlike Gymnasium, reset() builds a fresh b2World every time, so an episode depends on its
// seed alone (Gymnasium's recordings were made on fresh envs).
#pragma once
#include <array>
#include <memory>
#include <span>

#include "envs/box2d/car_racing_track.hpp"
#include "envs/rng/generator.hpp"

class b2World;
class b2Body;
class b2RevoluteJoint;

namespace erts::envs::box2d {

struct CarRacingConfig {
  bool continuous = true;
  bool domain_randomize = false;
  double lap_complete_percent = 0.95;
  bool fast_render = false;  // render: fast (car_racing_render.hpp); the physics ignores it
};

class CarRacingPhysics {
 public:
  struct Outcome {
    double reward = 0;
    bool terminated = false;
    bool lap_finished = false;  // info["lap_finished"] when terminated
  };
  // The car as Gymnasium's Car holds it, besides the Box2D bodies.
  struct Wheel {
    double gas = 0, brake = 0, steer = 0, phase = 0, omega = 0;
    int tiles = 0;  // the size of w.tiles (every tile's road_friction is 1.0)
  };
  struct HullState {
    float x, y, angle, vx, vy, omega;
  };

  explicit CarRacingPhysics(const CarRacingConfig& cfg);
  ~CarRacingPhysics();
  CarRacingPhysics(const CarRacingPhysics&) = delete;
  CarRacingPhysics& operator=(const CarRacingPhysics&) = delete;

  // Gymnasium reset() after super().reset(seed): the colours' draws (domain_randomize), the
  // track with its retries, the car, then step(None).
  void reset(rng::Generator& np_random);
  // step(action), continuous: (steer, gas, brake) in float64 as Gymnasium computes with them
  // (Gymnasium clips none of them; gas is clipped to [0, 1] by Car.gas).
  Outcome step_continuous(std::span<const double, 3> action);
  // step(action), discrete: 0 nothing, 1 right, 2 left, 3 gas, 4 brake.
  Outcome step_discrete(int action);

  const CarRacingConfig& config() const { return cfg_; }
  const CarRacingTrack& track() const { return track_; }
  HullState hull_state() const;
  const std::array<Wheel, 4>& wheels() const { return wheels_; }
  int tile_visited_count() const { return tile_visited_count_; }
  const std::vector<bool>& road_visited() const { return road_visited_; }
  // FrictionDetector's `tile.color[:] = env.road_color` on any contact with the tile (begin or
  // end, wheel or hull): the tile loses its 0.01 * (i % 3) * 255 shading on screen.
  const std::vector<bool>& road_recolored() const { return road_recolored_; }
  double time() const { return t_; }
  const b2World& world() const { return *world_; }
  const b2Body& hull() const { return *hull_; }
  const b2Body& wheel_body(int i) const { return *wheel_bodies_[i]; }
  float wheel_joint_angle(int i) const;  // w.joint.angle
  double reward_so_far() const { return reward_; }  // self.reward (the on-screen counter)
  // Colours (render only): road, background, grass, as float64 RGB.
  const std::array<double, 3>& road_color() const { return road_color_; }
  const std::array<double, 3>& bg_color() const { return bg_color_; }
  const std::array<double, 3>& grass_color() const { return grass_color_; }

 private:
  class FrictionDetector;
  void build_world();
  void car_controls(double steer, double gas, double brake);
  void car_step(double dt);
  Outcome world_step(bool has_action);

  CarRacingConfig cfg_;
  CarRacingTrack track_;
  std::unique_ptr<b2World> world_;
  std::unique_ptr<FrictionDetector> listener_;
  b2Body* hull_ = nullptr;
  std::array<b2Body*, 4> wheel_bodies_{};
  std::array<b2RevoluteJoint*, 4> joints_{};
  std::array<Wheel, 4> wheels_{};
  std::vector<bool> road_visited_, road_recolored_;
  std::array<double, 3> road_color_{102, 102, 102}, bg_color_{102, 204, 102}, grass_color_{102, 230, 102};
  double reward_ = 0, prev_reward_ = 0, t_ = 0;
  int tile_visited_count_ = 0;
  bool new_lap_ = false;
};

}  // namespace erts::envs::box2d
