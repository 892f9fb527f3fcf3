// BipedalWalker physics: Gymnasium bipedal_walker.py (commit 3f0476a8c) on Box2D 2.4.
// The world, hull, legs, motors, lidar, observation, reward and termination of reset() (lines
// 431-521) and step() (lines 523-613). Knows nothing of the Env interface (EnvPool's split:
// bipedal_walker_env.hpp adapts it).
//
// Gymnasium runs Box2D 2.3; on 2.4 the world is made to behave as 2.3: this class uses 2.3's
// revolute-joint limits (box2d23_revolute_joint), contact order (box2d23_contact_order) and
// polygon mass properties (box2d23_mass); erts replaces libbox2d's solver, TOI solver, broad
// phase, narrow phase and motor setters with 2.3's for every world in the process
// (box2d23_island, box2d23_toi, box2d23_broad_phase, box2d23_polygon_collision,
// box2d23_edge_polygon, box2d23_revolute_joint). Gymnasium's recordings repeat bit for bit.
//
// Unlike Gymnasium, reset() builds a fresh b2World every time, so an episode depends on its
// seed alone (Gymnasium keeps one world across resets; its recordings were made on fresh envs).
#pragma once
#include <array>
#include <memory>
#include <span>
#include <vector>

#include <box2d/b2_collision.h>

#include "envs/box2d/bipedal_walker_terrain.hpp"
#include "envs/box2d/box2d23_lockstep.hpp"
#include "envs/rng/generator.hpp"

class b2World;
class b2Body;
class b2Fixture;
class b2RevoluteJoint;

namespace erts::envs::box2d {

class ContactOrder23;

class BipedalWalkerPhysics {
 public:
  static constexpr int kObsDim = 24;
  static constexpr int kActDim = 4;
  struct Outcome {
    double reward = 0;
    bool terminated = false;
  };

  explicit BipedalWalkerPhysics(bool hardcore);
  ~BipedalWalkerPhysics();
  BipedalWalkerPhysics(const BipedalWalkerPhysics&) = delete;
  BipedalWalkerPhysics& operator=(const BipedalWalkerPhysics&) = delete;

  // Gymnasium reset() after super().reset(seed): terrain, clouds' draws, hull with its random
  // push, legs and joints, then step([0, 0, 0, 0]) whose observation is returned.
  void reset(rng::Generator& np_random, std::span<float, kObsDim> obs);
  // step(action): action in float64 as Gymnasium computes with it (a float32 Box action is
  // exactly representable); no clipping beyond Gymnasium's own sign() and clip(|a|, 0, 1).
  Outcome step(std::span<const double, kActDim> action, std::span<float, kObsDim> obs);
  // step() of every walker, out[k] = walkers[k]->step(actions[k], obs[k]), the same bits as
  // those calls one after another; their worlds step in lockstep (box2d23_lockstep.hpp).
  static void step_together(std::span<BipedalWalkerPhysics* const> walkers,
                            std::span<const std::span<const double, kActDim>> actions,
                            std::span<const std::span<float, kObsDim>> obs, std::span<Outcome> out,
                            Lanes23 lanes = Lanes23::automatic);

  bool hardcore() const { return hardcore_; }
  const b2World& world() const { return *world_; }  // for profiling and tests
  const WalkerTerrain& terrain() const { return terrain_; }

 private:
  class ContactDetector;
  // step() around its world's Step: the motors and the contact order, then the lidar,
  // observation, reward and termination.
  void begin_step(std::span<const double, kActDim> action);
  Outcome end_step(std::span<float, kObsDim> obs);
  void build_world(rng::Generator& np_random);
  void sort_contacts(bool world_list);
  float lidar_fraction(const b2Vec2& p1, const b2Vec2& p2) const;

  bool hardcore_;
  WalkerTerrain terrain_;
  std::unique_ptr<b2World> world_;
  std::unique_ptr<ContactDetector> contacts_;
  std::unique_ptr<ContactOrder23> order_;
  // The lidar's ground: the edges in x order (edge i joins terrain points i and i + 1) and the
  // obstacle polygons' AABBs (see lidar_fraction).
  std::vector<b2Fixture*> ground_edges_;
  std::vector<float> ground_edge_x_;  // each edge's left end
  std::vector<b2AABB> obstacle_boxes_;  // sorted by lowerBound.x
  float obstacle_width_ = 0.0f;          // the widest box's
  b2Body* hull_ = nullptr;
  std::array<b2Body*, 4> legs_{};            // upper0, lower0, upper1, lower1 (Gymnasium order)
  std::array<b2RevoluteJoint*, 4> joints_{};  // hip0, knee0, hip1, knee1
  std::array<bool, 4> ground_contact_{};      // only the lower legs' entries are used
  std::array<double, 4> clipped_{};  // this step's torques |a| clipped to [0, 1] (the reward's cost)
  bool game_over_ = false;
  bool has_prev_shaping_ = false;
  double prev_shaping_ = 0;
};

}  // namespace erts::envs::box2d
