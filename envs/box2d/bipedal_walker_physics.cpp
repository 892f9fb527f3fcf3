#include "envs/box2d/bipedal_walker_physics.hpp"

#include "envs/box2d/box2d23_lockstep.hpp"

#include <box2d/box2d.h>

#include "envs/box2d/box2d23_revolute_joint.hpp"
#include "envs/box2d/box2d23_mass.hpp"
#include "envs/box2d/box2d23_contact_order.hpp"

#include <algorithm>
#include <cmath>

namespace erts::envs::box2d {

using namespace walker;

namespace {

// world.Step(1.0 / FPS, 6 * 30, 2 * 30) (line 551).
const float kStepDt = static_cast<float>(1.0 / kFps);
constexpr int32 kVelocityIterations = 6 * 30;
constexpr int32 kPositionIterations = 2 * 30;

b2Vec2 vec(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }
double np_sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

// HULL_POLY (line 42), in pixels.
constexpr double kHullPoly[5][2] = {{-30, +9}, {+6, +9}, {+34, +1}, {+34, -8}, {-30, -8}};

// world.RayCast(LidarCallback, ...) (lines 510-516, 556-563): ground fixtures only (category
// bit 1), each hit clipping the ray, the last (closest) hit kept. As b2World::RayCast's wrapper
// callback on the broad phase's tree, with one shortcut: a fixture that is not the ground's is
// skipped before its shape is ray cast (LidarCallback would ignore its hit, returning -1; a miss
// returns the current clip, which re-clips the ray to where it is).
struct LidarTreeCallback {
  const b2BroadPhase* broad_phase;
  float fraction = 1.0f;
  float RayCastCallback(const b2RayCastInput& input, int32 proxy_id) {
    const auto* proxy = static_cast<const b2FixtureProxy*>(broad_phase->GetUserData(proxy_id));
    const b2Fixture* fixture = proxy->fixture;
    if ((fixture->GetFilterData().categoryBits & 1) == 0) return -1.0f;
    b2RayCastOutput output;
    if (!fixture->RayCast(&output, input, proxy->childIndex)) return input.maxFraction;
    fraction = output.fraction;
    return fraction;
  }
};

}  // namespace

// ContactDetector (lines 82-100): the hull touching the ground ends the episode; the lower
// legs (legs[1], legs[3]) report ground contact.
class BipedalWalkerPhysics::ContactDetector final : public b2ContactListener {
 public:
  explicit ContactDetector(BipedalWalkerPhysics& p) : p_(p) {}
  void BeginContact(b2Contact* c) override {
    p_.order_->next_batch();
    const b2Body* a = c->GetFixtureA()->GetBody();
    const b2Body* b = c->GetFixtureB()->GetBody();
    if (p_.hull_ == a || p_.hull_ == b) p_.game_over_ = true;
    for (int i : {1, 3})
      if (p_.legs_[i] == a || p_.legs_[i] == b) p_.ground_contact_[i] = true;
  }
  // Box2D 2.3's contact order for the island about to be solved.
  void PreSolve(b2Contact*, const b2Manifold*) override {
    p_.order_->next_batch();
    p_.sort_contacts(false);
  }
  void EndContact(b2Contact* c) override {
    p_.order_->next_batch();
    const b2Body* a = c->GetFixtureA()->GetBody();
    const b2Body* b = c->GetFixtureB()->GetBody();
    for (int i : {1, 3})
      if (p_.legs_[i] == a || p_.legs_[i] == b) p_.ground_contact_[i] = false;
  }

 private:
  BipedalWalkerPhysics& p_;
};

BipedalWalkerPhysics::BipedalWalkerPhysics(bool hardcore)
    : hardcore_(hardcore), order_(std::make_unique<ContactOrder23>()) {}
BipedalWalkerPhysics::~BipedalWalkerPhysics() = default;

void BipedalWalkerPhysics::build_world(rng::Generator& np_random) {
  // A fresh world, as a fresh Gymnasium env has: Box2D.b2World() (gravity (0, -10), sleep on).
  hull_ = nullptr;
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, -10.0f));
  contacts_ = std::make_unique<ContactDetector>(*this);
  world_->SetContactListener(contacts_.get());
  order_->clear();
  world_->SetContactFilter(order_.get());
  game_over_ = false;
  has_prev_shaping_ = false;
  ground_contact_ = {};

  terrain_ = generate_walker_terrain(np_random, hardcore_);

  // Obstacles: fd_polygon (lines 188-191), created during the terrain loop.
  ground_edges_.clear();
  ground_edge_x_.clear();
  obstacle_boxes_.clear();
  for (const auto& q : terrain_.polygons) {
    b2BodyDef bd;  // static
    b2Body* body = world_->CreateBody(&bd);
    b2Vec2 v[4];
    for (int k = 0; k < 4; ++k) v[k] = vec(q[k][0], q[k][1]);
    const b2PolygonShape shape = polygon_shape_23(v, 4);
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.friction = static_cast<float>(kFriction);
    obstacle_boxes_.push_back(body->CreateFixture(&fd)->GetAABB(0));
  }
  std::sort(obstacle_boxes_.begin(), obstacle_boxes_.end(),
            [](const b2AABB& a, const b2AABB& b) { return a.lowerBound.x < b.lowerBound.x; });
  obstacle_width_ = 0.0f;
  for (const b2AABB& o : obstacle_boxes_)
    obstacle_width_ = std::max(obstacle_width_, o.upperBound.x - o.lowerBound.x);
  // Ground edges: fd_edge (lines 193-197, 394-404); two-sided as in Box2D 2.3.
  for (int i = 0; i + 1 < kTerrainLength; ++i) {
    b2BodyDef bd;
    b2Body* body = world_->CreateBody(&bd);
    b2EdgeShape shape;
    shape.SetTwoSided(vec(terrain_.x[i], terrain_.y[i]), vec(terrain_.x[i + 1], terrain_.y[i + 1]));
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.friction = static_cast<float>(kFriction);
    fd.filter.categoryBits = 0x0001;
    ground_edges_.push_back(body->CreateFixture(&fd));
    ground_edge_x_.push_back(shape.m_vertex1.x);
  }

  // Hull (lines 449-458, HULL_FD lines 56-63) and its random push.
  const double init_x = kTerrainStep * kTerrainStartpad / 2;
  const double init_y = kTerrainHeight + 2 * kLegH;
  {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = vec(init_x, init_y);
    hull_ = world_->CreateBody(&bd);
    b2Vec2 v[5];
    for (int k = 0; k < 5; ++k) v[k] = vec(kHullPoly[k][0] / kScale, kHullPoly[k][1] / kScale);
    const b2PolygonShape shape = polygon_shape_23(v, 5);
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.density = 5.0f;
    fd.friction = 0.1f;
    fd.filter.categoryBits = 0x0020;
    fd.filter.maskBits = 0x001;
    fd.restitution = 0.0f;
    hull_->CreateFixture(&fd);
    reset_mass_data_23(*hull_);
    hull_->ApplyForceToCenter(vec(np_random.uniform(-kInitialRandom, kInitialRandom), 0), true);
  }

  // Legs (lines 460-506; LEG_FD, LOWER_FD lines 65-79). pybox2d's revoluteJointDef sets
  // referenceAngle = bodyB.angle - bodyA.angle when both bodies are given. The joints solve
  // their limits as Box2D 2.3 does (box2d23_revolute_joint.hpp): the knees start beyond theirs.
  for (int side = 0; side < 2; ++side) {
    const int i = side == 0 ? -1 : +1;
    b2FixtureDef fd;
    fd.density = 1.0f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = 0x0020;
    fd.filter.maskBits = 0x001;

    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = vec(init_x, init_y - kLegH / 2 - kLegDown);
    bd.angle = static_cast<float>(i * 0.05);
    b2Body* leg = world_->CreateBody(&bd);
    b2PolygonShape upper_shape;
    upper_shape.SetAsBox(static_cast<float>(kLegW / 2), static_cast<float>(kLegH / 2));
    fd.shape = &upper_shape;
    leg->CreateFixture(&fd);
    reset_mass_data_23(*leg);

    b2RevoluteJointDef hip;
    hip.bodyA = hull_;
    hip.bodyB = leg;
    hip.localAnchorA = vec(0, kLegDown);
    hip.localAnchorB = vec(0, kLegH / 2);
    hip.referenceAngle = static_cast<float>(double(leg->GetAngle()) - double(hull_->GetAngle()));
    hip.enableMotor = true;
    hip.enableLimit = true;
    hip.maxMotorTorque = static_cast<float>(kMotorsTorque);
    hip.motorSpeed = static_cast<float>(i);
    hip.lowerAngle = -0.8f;
    hip.upperAngle = 1.1f;
    legs_[2 * side] = leg;
    joints_[2 * side] = make_box2d23_revolute_joint(*world_, hip);

    bd.position = vec(init_x, init_y - kLegH * 3 / 2 - kLegDown);
    b2Body* lower = world_->CreateBody(&bd);
    b2PolygonShape lower_shape;
    lower_shape.SetAsBox(static_cast<float>(0.8 * kLegW / 2), static_cast<float>(kLegH / 2));
    fd.shape = &lower_shape;
    lower->CreateFixture(&fd);
    reset_mass_data_23(*lower);

    b2RevoluteJointDef knee;
    knee.bodyA = leg;
    knee.bodyB = lower;
    knee.localAnchorA = vec(0, -kLegH / 2);
    knee.localAnchorB = vec(0, kLegH / 2);
    knee.referenceAngle = static_cast<float>(double(lower->GetAngle()) - double(leg->GetAngle()));
    knee.enableMotor = true;
    knee.enableLimit = true;
    knee.maxMotorTorque = static_cast<float>(kMotorsTorque);
    knee.motorSpeed = 1.0f;
    knee.lowerAngle = -1.6f;
    knee.upperAngle = -0.1f;
    legs_[2 * side + 1] = lower;
    joints_[2 * side + 1] = make_box2d23_revolute_joint(*world_, knee);
  }
}

// True if the segment p1 p2 passes at least 0.01 away from `box` (by the bounding boxes or by
// the separating axis normal to the segment, in double): then no float ray cast of a shape
// inside the box can report a hit on it, whatever the clip.
bool segment_misses_box(const b2Vec2& p1, const b2Vec2& p2, const b2AABB& box) {
  constexpr double kMargin = 0.01;
  const double lx = double(box.lowerBound.x) - kMargin, ly = double(box.lowerBound.y) - kMargin;
  const double ux = double(box.upperBound.x) + kMargin, uy = double(box.upperBound.y) + kMargin;
  if (std::max(p1.x, p2.x) < lx || std::min(p1.x, p2.x) > ux) return true;
  if (std::max(p1.y, p2.y) < ly || std::min(p1.y, p2.y) > uy) return true;
  const double dx = double(p2.x) - p1.x, dy = double(p2.y) - p1.y;
  const double len = std::sqrt(dx * dx + dy * dy);
  const double vx = -dy / len, vy = dx / len;  // unit normal of the segment
  const double cx = 0.5 * (lx + ux), cy = 0.5 * (ly + uy), hx = 0.5 * (ux - lx), hy = 0.5 * (uy - ly);
  return std::abs(vx * (p1.x - cx) + vy * (p1.y - cy)) > std::abs(vx) * hx + std::abs(vy) * hy;
}

// Gymnasium's lidar ray: world.RayCast with LidarCallback, which ignores every fixture but the
// ground's (category bit 1) and clips the ray at each ground hit (LidarTreeCallback). The
// result is the smallest
// fraction at which any ground fixture reports a hit: a later-visited fixture is tested against
// the clipped ray, which for an edge (b2EdgeShape::RayCast computes its fraction regardless of
// the clip and only compares it with it) accepts exactly the fractions up to the clip; Box2D's
// tree visits every fixture the ray hits (the hit point lies inside the fixture's AABB, which the
// tree fattens by 0.1). So when no obstacle polygon can be on the ray, the ray's result is the
// smallest fraction over the few edges spanning its x range, computed here by the same
// b2EdgeShape::RayCast, without walking the tree or testing the walker's own polygons: the same
// float. A ray that passes near an obstacle polygon walks the tree as world.RayCast does (a
// polygon's ray cast depends on the clip it is given, so the visiting order matters).
float BipedalWalkerPhysics::lidar_fraction(const b2Vec2& p1, const b2Vec2& p2) const {
  b2AABB box;
  box.lowerBound = b2Min(p1, p2);
  box.upperBound = b2Max(p1, p2);
  // Obstacles sorted by lower x; none is wider than obstacle_width_.
  auto it = std::upper_bound(obstacle_boxes_.begin(), obstacle_boxes_.end(), box.upperBound.x + 0.02f,
                             [](float x, const b2AABB& o) { return x < o.lowerBound.x; });
  while (it != obstacle_boxes_.begin()) {
    const b2AABB& o = *--it;
    if (o.lowerBound.x < box.lowerBound.x - obstacle_width_ - 0.02f) break;
    if (!segment_misses_box(p1, p2, o)) {
      const b2BroadPhase& broad_phase = world_->GetContactManager().m_broadPhase;
      LidarTreeCallback cb{&broad_phase};
      b2RayCastInput input;
      input.maxFraction = 1.0f;
      input.p1 = p1;
      input.p2 = p2;
      broad_phase.RayCast(&cb, input);
      return cb.fraction;
    }
  }
  // Edge i spans x in [i, i + 1] * kTerrainStep; one more edge on each side for rounding.
  const int last = static_cast<int>(ground_edges_.size()) - 1;
  const int lo = std::clamp(static_cast<int>(std::floor(box.lowerBound.x / kTerrainStep)) - 1, 0, last);
  const int hi = std::clamp(static_cast<int>(std::floor(box.upperBound.x / kTerrainStep)) + 1, 0, last);
  b2RayCastInput input;
  input.p1 = p1;
  input.p2 = p2;
  input.maxFraction = 1.0f;
  float fraction = 1.0f;
  const double dx = double(p2.x) - double(p1.x);  // >= 0: the rays fan forward
  for (int e = lo; e <= hi; ++e) {
    // Edges lie left to right: a hit on this one or a later one is at fraction >=
    // (its left end - p1.x) / dx, short of 0.01; once that exceeds the closest hit, stop.
    if (double(ground_edge_x_[e]) - double(p1.x) - 0.01 > double(fraction) * dx) break;
    b2RayCastOutput out;
    if (ground_edges_[e]->RayCast(&out, input, 0) && out.fraction < fraction) fraction = out.fraction;
  }
  return fraction;
}

void BipedalWalkerPhysics::sort_contacts(bool world_list) {
  const std::array<b2Body*, 5> bodies{hull_, legs_[0], legs_[1], legs_[2], legs_[3]};
  order_->sort_lists(*world_, bodies, world_list);
}

void BipedalWalkerPhysics::reset(rng::Generator& np_random, std::span<float, kObsDim> obs) {
  build_world(np_random);
  // The first step's FindNewContacts, made here so that its contacts form a batch of their own.
  order_->next_batch();
  const_cast<b2ContactManager&>(world_->GetContactManager()).FindNewContacts();
  const std::array<double, kActDim> zero{};
  step(zero, obs);  // line 521: reset returns step(np.array([0, 0, 0, 0]))[0]
}

BipedalWalkerPhysics::Outcome BipedalWalkerPhysics::step(std::span<const double, kActDim> action,
                                                         std::span<float, kObsDim> obs) {
  begin_step(action);
  world_->Step(kStepDt, kVelocityIterations, kPositionIterations);  // line 551
  return end_step(obs);
}

void BipedalWalkerPhysics::step_together(std::span<BipedalWalkerPhysics* const> walkers,
                                         std::span<const std::span<const double, kActDim>> actions,
                                         std::span<const std::span<float, kObsDim>> obs,
                                         std::span<Outcome> out, Lanes23 lanes) {
  thread_local std::vector<b2World*> worlds;  // kept between calls: no allocation once warm
  worlds.resize(walkers.size());
  for (std::size_t k = 0; k < walkers.size(); ++k) {
    walkers[k]->begin_step(actions[k]);
    worlds[k] = walkers[k]->world_.get();
  }
  step_worlds_in_lockstep23(worlds, kStepDt, kVelocityIterations, kPositionIterations, lanes);
  for (std::size_t k = 0; k < walkers.size(); ++k) out[k] = walkers[k]->end_step(obs[k]);
}

void BipedalWalkerPhysics::begin_step(std::span<const double, kActDim> action) {
  // Lines 534-549 (control_speed = False): speed sign, torque |a| clipped to [0, 1].
  const double speed[4] = {kSpeedHip, kSpeedKnee, kSpeedHip, kSpeedKnee};
  for (int j = 0; j < 4; ++j) {
    clipped_[j] = std::clamp(std::abs(action[j]), 0.0, 1.0);
    joints_[j]->SetMotorSpeed(static_cast<float>(speed[j] * np_sign(action[j])));
    joints_[j]->SetMaxMotorTorque(static_cast<float>(kMotorsTorque * clipped_[j]));
  }

  order_->next_batch();
  sort_contacts(true);
}

BipedalWalkerPhysics::Outcome BipedalWalkerPhysics::end_step(std::span<float, kObsDim> obs) {
  const std::array<double, 4>& clipped = clipped_;
  const b2Vec2 pos = hull_->GetPosition();
  const b2Vec2 vel = hull_->GetLinearVelocity();

  // Lidar (lines 556-563): 10 rays from the hull centre, fanning from straight down forward.
  static const std::array<std::array<double, 2>, 10> ray = [] {
    std::array<std::array<double, 2>, 10> r;
    for (int i = 0; i < 10; ++i)
      r[i] = {std::sin(1.5 * i / 10.0) * kLidarRange, std::cos(1.5 * i / 10.0) * kLidarRange};
    return r;
  }();
  double lidar[10];
  for (int i = 0; i < 10; ++i)
    lidar[i] = lidar_fraction(pos, vec(pos.x + ray[i][0], pos.y - ray[i][1]));

  // State (lines 565-582), computed in float64 as Python does, then rounded to float32.
  double s[kObsDim];
  s[0] = hull_->GetAngle();
  s[1] = 2.0 * double(hull_->GetAngularVelocity()) / kFps;
  s[2] = 0.3 * double(vel.x) * (kViewportW / kScale) / kFps;
  s[3] = 0.3 * double(vel.y) * (kViewportH / kScale) / kFps;
  s[4] = joints_[0]->GetJointAngle();
  s[5] = double(joints_[0]->GetJointSpeed()) / kSpeedHip;
  s[6] = double(joints_[1]->GetJointAngle()) + 1.0;
  s[7] = double(joints_[1]->GetJointSpeed()) / kSpeedKnee;
  s[8] = ground_contact_[1] ? 1.0 : 0.0;
  s[9] = joints_[2]->GetJointAngle();
  s[10] = double(joints_[2]->GetJointSpeed()) / kSpeedHip;
  s[11] = double(joints_[3]->GetJointAngle()) + 1.0;
  s[12] = double(joints_[3]->GetJointSpeed()) / kSpeedKnee;
  s[13] = ground_contact_[3] ? 1.0 : 0.0;
  for (int i = 0; i < 10; ++i) s[14 + i] = lidar[i];
  for (int i = 0; i < kObsDim; ++i) obs[i] = static_cast<float>(s[i]);

  // Reward (lines 587-601): forward progress shaping, head kept level, torque cost.
  double shaping = 130 * double(pos.x) / kScale;
  shaping -= 5.0 * std::abs(s[0]);
  Outcome out;
  if (has_prev_shaping_) out.reward = shaping - prev_shaping_;
  prev_shaping_ = shaping;
  has_prev_shaping_ = true;
  for (int j = 0; j < 4; ++j) out.reward -= 0.00035 * kMotorsTorque * clipped[j];

  // Termination (lines 603-608).
  if (game_over_ || pos.x < 0) {
    out.reward = -100;
    out.terminated = true;
  }
  if (pos.x > (kTerrainLength - kTerrainGrass) * kTerrainStep) out.terminated = true;
  return out;
}

}  // namespace erts::envs::box2d
