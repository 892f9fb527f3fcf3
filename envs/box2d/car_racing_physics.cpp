#include "envs/box2d/car_racing_physics.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>

#include "envs/box2d/box2d23_mass.hpp"
#include "envs/box2d/box2d23_revolute_joint.hpp"

namespace erts::envs::box2d {

using namespace car_racing;

namespace {

b2Vec2 vec(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }
double np_sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

// car_dynamics.py lines 30-50, in Python's evaluation order.
constexpr double kSize = 0.02;
constexpr double kEnginePower = 100000000 * kSize * kSize;
constexpr double kWheelMomentOfInertia = 4000 * kSize * kSize;
constexpr double kFrictionLimit = 1000000 * kSize * kSize;
constexpr double kWheelR = 27;
constexpr double kWheelW = 14;
constexpr double kWheelPos[4][2] = {{-55, +80}, {+55, +80}, {-55, -82}, {+55, -82}};
constexpr double kHullPoly1[4][2] = {{-60, +130}, {+60, +130}, {+60, +110}, {-60, +110}};
constexpr double kHullPoly2[4][2] = {{-15, +120}, {+15, +120}, {+20, +20}, {-20, 20}};
constexpr double kHullPoly3[8][2] = {{+25, +20}, {+50, -10}, {+50, -40}, {+20, -90},
                                     {-20, -90}, {-50, -40}, {-50, -10}, {-25, +20}};
constexpr double kHullPoly4[4][2] = {{-50, -120}, {+50, -120}, {+50, -90}, {-50, -90}};

// Body user data: 0 for the hull (Gymnasium's None), kTileTag + i for tile i, kWheelTag + k for
// wheel k.
constexpr std::uintptr_t kTileTag = 1;
constexpr std::uintptr_t kWheelTag = std::uintptr_t(1) << 30;

b2PolygonShape polygon(const double (*pts)[2], int count, double scale) {
  b2Vec2 v[8];
  for (int k = 0; k < count; ++k) v[k] = vec(pts[k][0] * scale, pts[k][1] * scale);
  return polygon_shape_23(v, count);
}

}  // namespace

// FrictionDetector (car_racing.py lines 61-104).
class CarRacingPhysics::FrictionDetector final : public b2ContactListener {
 public:
  explicit FrictionDetector(CarRacingPhysics& p) : p_(p) {}
  void BeginContact(b2Contact* c) override { contact(c, true); }
  void EndContact(b2Contact* c) override { contact(c, false); }

 private:
  void contact(b2Contact* c, bool begin) {
    const std::uintptr_t u1 = c->GetFixtureA()->GetBody()->GetUserData().pointer;
    const std::uintptr_t u2 = c->GetFixtureB()->GetBody()->GetUserData().pointer;
    auto is_tile = [](std::uintptr_t u) { return u >= kTileTag && u < kWheelTag; };
    std::uintptr_t tile = 0, obj = 0;
    if (is_tile(u1)) {
      tile = u1;
      obj = u2;
    }
    if (is_tile(u2)) {
      tile = u2;
      obj = u1;
    }
    if (tile == 0) return;
    const int idx = static_cast<int>(tile - kTileTag);
    p_.road_recolored_[idx] = true;  // tile.color[:] = env.road_color (drawn only)
    if (obj < kWheelTag) return;  // the hull (no userData) or another tile: no `tiles`
    Wheel& w = p_.wheels_[obj - kWheelTag];
    if (begin) {
      w.tiles += 1;
      if (!p_.road_visited_[idx]) {
        p_.road_visited_[idx] = true;
        const double n = static_cast<double>(p_.track_.track.size());
        p_.reward_ += 1000.0 / n;
        p_.tile_visited_count_ += 1;
        if (idx == 0 && p_.tile_visited_count_ / n > p_.cfg_.lap_complete_percent) p_.new_lap_ = true;
      }
    } else {
      w.tiles -= 1;
    }
  }
  CarRacingPhysics& p_;
};

CarRacingPhysics::CarRacingPhysics(const CarRacingConfig& cfg) : cfg_(cfg) {}
CarRacingPhysics::~CarRacingPhysics() = default;

void CarRacingPhysics::build_world() {
  hull_ = nullptr;
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  listener_ = std::make_unique<FrictionDetector>(*this);
  world_->SetContactListener(listener_.get());

  // Tiles (lines 466-505): static bodies with fd_tile's polygon, then made sensors.
  const int n = static_cast<int>(track_.tiles.size());
  for (int i = 0; i < n; ++i) {
    const auto& q = track_.tiles[i];
    b2Vec2 v[4];
    for (int k = 0; k < 4; ++k) v[k] = vec(q[k][0], q[k][1]);
    const b2PolygonShape shape = polygon_shape_23(v, 4);
    b2BodyDef bd;  // static
    bd.userData.pointer = kTileTag + static_cast<std::uintptr_t>(i);
    b2Body* body = world_->CreateBody(&bd);
    b2FixtureDef fd;
    fd.shape = &shape;
    b2Fixture* f = body->CreateFixture(&fd);
    f->SetSensor(true);
  }

  // Car(world, *track[0][1:4]) (car_dynamics.py lines 64-154).
  const double init_angle = track_.track[0][1];
  const double init_x = track_.track[0][2];
  const double init_y = track_.track[0][3];
  {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = vec(init_x, init_y);
    bd.angle = static_cast<float>(init_angle);
    hull_ = world_->CreateBody(&bd);
    const b2PolygonShape shapes[4] = {polygon(kHullPoly1, 4, kSize), polygon(kHullPoly2, 4, kSize),
                                      polygon(kHullPoly3, 8, kSize), polygon(kHullPoly4, 4, kSize)};
    for (const auto& s : shapes) {
      b2FixtureDef fd;
      fd.shape = &s;
      fd.density = 1.0f;
      hull_->CreateFixture(&fd);
    }
    reset_mass_data_23(*hull_);
  }
  const double wheel_poly[4][2] = {{-kWheelW, +kWheelR}, {+kWheelW, +kWheelR}, {+kWheelW, -kWheelR}, {-kWheelW, -kWheelR}};
  for (int k = 0; k < 4; ++k) {
    const double wx = kWheelPos[k][0], wy = kWheelPos[k][1];
    const double front_k = 1.0;
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = vec(init_x + wx * kSize, init_y + wy * kSize);
    bd.angle = static_cast<float>(init_angle);
    bd.userData.pointer = kWheelTag + static_cast<std::uintptr_t>(k);
    b2Body* w = world_->CreateBody(&bd);
    b2Vec2 v[4];
    for (int j = 0; j < 4; ++j) v[j] = vec(wheel_poly[j][0] * front_k * kSize, wheel_poly[j][1] * front_k * kSize);
    const b2PolygonShape shape = polygon_shape_23(v, 4);
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.density = 0.1f;
    fd.filter.categoryBits = 0x0020;
    fd.filter.maskBits = 0x001;
    fd.restitution = 0.0f;
    w->CreateFixture(&fd);
    reset_mass_data_23(*w);
    wheel_bodies_[k] = w;
    wheels_[k] = Wheel{};

    // pybox2d's revoluteJointDef sets referenceAngle = bodyB.angle - bodyA.angle.
    b2RevoluteJointDef rjd;
    rjd.bodyA = hull_;
    rjd.bodyB = w;
    rjd.localAnchorA = vec(wx * kSize, wy * kSize);
    rjd.localAnchorB = vec(0, 0);
    rjd.referenceAngle = static_cast<float>(double(w->GetAngle()) - double(hull_->GetAngle()));
    rjd.enableMotor = true;
    rjd.enableLimit = true;
    rjd.maxMotorTorque = static_cast<float>(180 * 900 * kSize * kSize);
    rjd.motorSpeed = 0.0f;
    rjd.lowerAngle = -0.4f;
    rjd.upperAngle = +0.4f;
    joints_[k] = make_box2d23_revolute_joint(*world_, rjd);
  }
}

void CarRacingPhysics::reset(rng::Generator& np_random) {
  reward_ = prev_reward_ = 0.0;
  tile_visited_count_ = 0;
  t_ = 0.0;
  new_lap_ = false;
  if (cfg_.domain_randomize) {  // _reinit_colors(True) (lines 305-317)
    for (double& c : road_color_) c = np_random.uniform(0, 210);
    for (double& c : bg_color_) c = np_random.uniform(0, 210);
    grass_color_ = bg_color_;
    const auto idx = np_random.integers(0, 3);
    grass_color_[static_cast<std::size_t>(idx)] += 20;
  }
  track_ = generate_car_racing_track(np_random);
  road_visited_.assign(track_.track.size(), false);
  road_recolored_.assign(track_.track.size(), false);
  build_world();
  world_step(false);  // reset returns self.step(None)[0]
}

void CarRacingPhysics::car_controls(double steer, double gas, double brake) {
  // Car.steer(s): front wheels.
  wheels_[0].steer = steer;
  wheels_[1].steer = steer;
  // Car.gas(gas): rear wheel drive, rising by at most 0.1 a step.
  gas = std::min(std::max(gas, 0.0), 1.0);
  for (int k = 2; k < 4; ++k) {
    double diff = gas - wheels_[k].gas;
    if (diff > 0.1) diff = 0.1;
    wheels_[k].gas += diff;
  }
  // Car.brake(b).
  for (Wheel& w : wheels_) w.brake = brake;
}

// Car.step(dt) (car_dynamics.py lines 188-283), without the skid particles.
void CarRacingPhysics::car_step(double dt) {
  const double wheel_rad = 1.0 * kWheelR * kSize;
  for (int k = 0; k < 4; ++k) {
    Wheel& w = wheels_[k];
    b2Body* body = wheel_bodies_[k];
    const double joint_angle = joints_[k]->GetJointAngle();
    const double dir = np_sign(w.steer - joint_angle);
    const double val = std::abs(w.steer - joint_angle);
    joints_[k]->SetMotorSpeed(static_cast<float>(dir * std::min(50.0 * val, 3.0)));

    double friction_limit = kFrictionLimit * 0.6;  // grass
    if (w.tiles > 0) friction_limit = std::max(friction_limit, kFrictionLimit * 1.0);

    const b2Vec2 forw = body->GetWorldVector(b2Vec2(0.0f, 1.0f));
    const b2Vec2 side = body->GetWorldVector(b2Vec2(1.0f, 0.0f));
    const b2Vec2 v = body->GetLinearVelocity();
    const double vf = double(forw.x) * double(v.x) + double(forw.y) * double(v.y);
    const double vs = double(side.x) * double(v.x) + double(side.y) * double(v.y);

    w.omega += dt * kEnginePower * w.gas / kWheelMomentOfInertia / (std::abs(w.omega) + 5.0);

    if (w.brake >= 0.9) {
      w.omega = 0;
    } else if (w.brake > 0) {
      const double brake_force = 15;
      const double bdir = -np_sign(w.omega);
      double bval = brake_force * w.brake;
      if (std::abs(bval) > std::abs(w.omega)) bval = std::abs(w.omega);
      w.omega += bdir * bval;
    }
    w.phase += w.omega * dt;

    const double vr = w.omega * wheel_rad;
    double f_force = -vf + vr;
    double p_force = -vs;
    f_force *= 205000 * kSize * kSize;
    p_force *= 205000 * kSize * kSize;
    double force = std::sqrt(f_force * f_force + p_force * p_force);

    if (std::abs(force) > friction_limit) {
      f_force /= force;
      p_force /= force;
      force = friction_limit;
      f_force *= force;
      p_force *= force;
    }

    w.omega -= dt * f_force * wheel_rad / kWheelMomentOfInertia;

    body->ApplyForceToCenter(vec(p_force * double(side.x) + f_force * double(forw.x),
                                 p_force * double(side.y) + f_force * double(forw.y)),
                             true);
  }
}

// step() after the action is applied (car_racing.py lines 571-609).
CarRacingPhysics::Outcome CarRacingPhysics::world_step(bool has_action) {
  car_step(1.0 / kFps);
  world_->Step(static_cast<float>(1.0 / kFps), 6 * 30, 2 * 30);
  t_ += 1.0 / kFps;
  // self.state = self._render("state_pixels"): not computed here.

  Outcome out;
  if (has_action) {
    reward_ -= 0.1;
    out.reward = reward_ - prev_reward_;
    prev_reward_ = reward_;
    if (tile_visited_count_ == static_cast<int>(track_.track.size()) || new_lap_) {
      out.terminated = true;
      out.lap_finished = true;
    }
    const b2Vec2 pos = hull_->GetPosition();
    if (std::abs(double(pos.x)) > kPlayfield || std::abs(double(pos.y)) > kPlayfield) {
      out.terminated = true;
      out.lap_finished = false;
      out.reward = -100;
    }
  }
  return out;
}

CarRacingPhysics::Outcome CarRacingPhysics::step_continuous(std::span<const double, 3> action) {
  car_controls(-action[0], action[1], action[2]);
  return world_step(true);
}

CarRacingPhysics::Outcome CarRacingPhysics::step_discrete(int action) {
  car_controls(-0.6 * (action == 1) + 0.6 * (action == 2), 0.2 * (action == 3), 0.8 * (action == 4));
  return world_step(true);
}

float CarRacingPhysics::wheel_joint_angle(int i) const { return joints_[i]->GetJointAngle(); }

CarRacingPhysics::HullState CarRacingPhysics::hull_state() const {
  const b2Vec2 p = hull_->GetPosition();
  const b2Vec2 v = hull_->GetLinearVelocity();
  return {p.x, p.y, hull_->GetAngle(), v.x, v.y, hull_->GetAngularVelocity()};
}

}  // namespace erts::envs::box2d
