#include "envs/box2d/lunar_lander_physics.hpp"

#include <box2d/box2d.h>

#include "envs/box2d/box2d23_contact_order.hpp"
#include "envs/box2d/box2d23_mass.hpp"
#include "envs/box2d/box2d23_revolute_joint.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace erts::envs::box2d {

namespace {

// Constants of lunar_lander.py lines 34-55.
constexpr double kFps = 50;
constexpr double kScale = 30.0;
constexpr double kMainEnginePower = 13.0;
constexpr double kSideEnginePower = 0.6;
constexpr double kInitialRandom = 1000.0;
constexpr double kLanderPoly[6][2] = {{-14, +17}, {-17, 0}, {-17, -10},
                                      {+17, -10}, {+17, 0}, {+14, +17}};
constexpr double kLegAway = 20;
constexpr double kLegDown = 18;
constexpr double kLegW = 2, kLegH = 8;
constexpr double kLegSpringTorque = 40;
constexpr double kSideEngineHeight = 14;
constexpr double kSideEngineAway = 12;
constexpr double kMainEngineYLocation = 4;
constexpr double kViewportW = 600, kViewportH = 400;

b2Vec2 vec(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }
double np_sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

}  // namespace

// ContactDetector (lines 58-76): the lander body touching the moon ends the episode; each leg
// reports ground contact. Every callback also marks a batch boundary for ContactOrder23, and
// PreSolve restores Box2D 2.3's contact order for the island about to be solved.
class LunarLanderPhysics::ContactDetector final : public b2ContactListener {
 public:
  explicit ContactDetector(LunarLanderPhysics& p) : p_(p) {}
  void BeginContact(b2Contact* c) override {
    p_.order_->next_batch();
    const b2Body* a = c->GetFixtureA()->GetBody();
    const b2Body* b = c->GetFixtureB()->GetBody();
    if (p_.lander_ == a || p_.lander_ == b) p_.game_over_ = true;
    for (int i = 0; i < 2; ++i)
      if (p_.legs_[i] == a || p_.legs_[i] == b) p_.ground_contact_[i] = true;
  }
  void PreSolve(b2Contact*, const b2Manifold*) override {
    p_.order_->next_batch();
    p_.sort_contacts(false);
  }
  void EndContact(b2Contact* c) override {
    p_.order_->next_batch();
    const b2Body* a = c->GetFixtureA()->GetBody();
    const b2Body* b = c->GetFixtureB()->GetBody();
    for (int i = 0; i < 2; ++i)
      if (p_.legs_[i] == a || p_.legs_[i] == b) p_.ground_contact_[i] = false;
  }

 private:
  LunarLanderPhysics& p_;
};

LunarLanderPhysics::LunarLanderPhysics(const LunarLanderConfig& cfg)
    : cfg_(cfg), order_(std::make_unique<ContactOrder23>()) {
  // Line 231: Gymnasium asserts -12 < gravity < 0.
  if (!(cfg.gravity > -12.0 && cfg.gravity < 0.0))
    throw std::invalid_argument("LunarLander: gravity must be between -12 and 0");
}
LunarLanderPhysics::~LunarLanderPhysics() = default;

void LunarLanderPhysics::reset(rng::Generator& np_random, std::span<float, kObsDim> obs) {
  lander_ = nullptr;
  legs_ = {};
  world_ = std::make_unique<b2World>(vec(0, cfg_.gravity));
  contacts_ = std::make_unique<ContactDetector>(*this);
  world_->SetContactListener(contacts_.get());
  order_->clear();
  world_->SetContactFilter(order_.get());
  game_over_ = false;
  has_prev_shaping_ = false;
  ground_contact_ = {};

  const double W = kViewportW / kScale;
  const double H = kViewportH / kScale;

  // Terrain (lines 342-367): 12 heights drawn in one vectorised uniform call, the helipad
  // flattened, smoothed with height[i - 1] wrapping to height[-1] == height[11] for i = 0.
  constexpr int kChunks = 11;
  double height[kChunks + 1];
  for (double& h : height) h = np_random.uniform(0, H / 2);
  double chunk_x[kChunks];
  for (int i = 0; i < kChunks; ++i) chunk_x[i] = W / (kChunks - 1) * i;
  helipad_y_ = H / 4;
  for (int k = kChunks / 2 - 2; k <= kChunks / 2 + 2; ++k) height[k] = helipad_y_;
  double smooth_y[kChunks];
  for (int i = 0; i < kChunks; ++i) {
    const double prev = height[i == 0 ? kChunks : i - 1];
    smooth_y[i] = 0.33 * (prev + height[i] + height[i + 1]);
  }

  {
    b2BodyDef bd;  // static
    moon_ = world_->CreateBody(&bd);
    // shapes=edgeShape(...) goes through pybox2d's default b2FixtureDef (friction 0.2).
    b2EdgeShape bottom;
    bottom.SetTwoSided(vec(0, 0), vec(W, 0));
    b2FixtureDef fd;
    fd.shape = &bottom;
    moon_->CreateFixture(&fd);
    for (int i = 0; i < kChunks - 1; ++i) {
      b2EdgeShape e;
      e.SetTwoSided(vec(chunk_x[i], smooth_y[i]), vec(chunk_x[i + 1], smooth_y[i + 1]));
      b2FixtureDef efd;
      efd.shape = &e;
      efd.density = 0;
      efd.friction = 0.1f;
      moon_->CreateFixture(&efd);
    }
  }

  // Lander (lines 372-399) and its random push.
  const double initial_y = kViewportH / kScale;
  const double initial_x = kViewportW / kScale / 2;
  {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = vec(initial_x, initial_y);
    bd.angle = 0.0f;
    lander_ = world_->CreateBody(&bd);
    b2Vec2 v[6];
    for (int k = 0; k < 6; ++k) v[k] = vec(kLanderPoly[k][0] / kScale, kLanderPoly[k][1] / kScale);
    const b2PolygonShape shape = polygon_shape_23(v, 6);
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.density = 5.0f;
    fd.friction = 0.1f;
    fd.filter.categoryBits = 0x0010;
    fd.filter.maskBits = 0x001;
    fd.restitution = 0.0f;
    lander_->CreateFixture(&fd);
    reset_mass_data_23(*lander_);
    const double fx = np_random.uniform(-kInitialRandom, kInitialRandom);
    const double fy = np_random.uniform(-kInitialRandom, kInitialRandom);
    lander_->ApplyForceToCenter(vec(fx, fy), true);
  }

  if (cfg_.enable_wind) {  // lines 401-403
    wind_idx_ = np_random.integers(-9999, 9999);
    torque_idx_ = np_random.integers(-9999, 9999);
  }

  // Legs (lines 405-441). pybox2d's revoluteJointDef sets referenceAngle = bodyB.angle -
  // bodyA.angle when both bodies are given. The joints solve their limits as Box2D 2.3 does
  // (box2d23_revolute_joint.hpp): both legs start outside theirs.
  for (int side = 0; side < 2; ++side) {
    const int i = side == 0 ? -1 : +1;
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = vec(initial_x - i * kLegAway / kScale, initial_y);
    bd.angle = static_cast<float>(i * 0.05);
    b2Body* leg = world_->CreateBody(&bd);
    b2PolygonShape shape;
    shape.SetAsBox(static_cast<float>(kLegW / kScale), static_cast<float>(kLegH / kScale));
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.density = 1.0f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = 0x0020;
    fd.filter.maskBits = 0x001;
    leg->CreateFixture(&fd);
    reset_mass_data_23(*leg);

    b2RevoluteJointDef rjd;
    rjd.bodyA = lander_;
    rjd.bodyB = leg;
    rjd.localAnchorA = vec(0, 0);
    rjd.localAnchorB = vec(i * kLegAway / kScale, kLegDown / kScale);
    rjd.referenceAngle = static_cast<float>(double(leg->GetAngle()) - double(lander_->GetAngle()));
    rjd.enableMotor = true;
    rjd.enableLimit = true;
    rjd.maxMotorTorque = static_cast<float>(kLegSpringTorque);
    rjd.motorSpeed = static_cast<float>(+0.3 * i);
    if (i == -1) {
      rjd.lowerAngle = static_cast<float>(+0.9 - 0.5);
      rjd.upperAngle = +0.9f;
    } else {
      rjd.lowerAngle = -0.9f;
      rjd.upperAngle = static_cast<float>(-0.9 + 0.5);
    }
    make_box2d23_revolute_joint(*world_, rjd);
    legs_[side] = leg;
  }

  // The first step's FindNewContacts, made here so that its contacts form a batch of their own.
  order_->next_batch();
  const_cast<b2ContactManager&>(world_->GetContactManager()).FindNewContacts();

  // Line 447.
  if (cfg_.continuous) {
    const std::array<double, 2> zero{};
    step_continuous(zero, np_random, obs);
  } else {
    step_discrete(0, np_random, obs);
  }
}

void LunarLanderPhysics::sort_contacts(bool world_list) {
  const std::array<b2Body*, 3> bodies{lander_, legs_[0], legs_[1]};
  order_->sort_lists(*world_, bodies, world_list);
}

LunarLanderPhysics::Outcome LunarLanderPhysics::step_discrete(int action,
                                                              rng::Generator& np_random,
                                                              std::span<float, kObsDim> obs) {
  if (action < 0 || action > 3) throw std::invalid_argument("LunarLander: action not in Discrete(4)");
  const double m_power = action == 2 ? 1.0 : 0.0;
  const bool side = action == 1 || action == 3;
  // Line 583: action = 1 is left, 3 is right (direction = action - 2).
  return advance(m_power, side ? 1.0 : 0.0, side ? action - 2.0 : 0.0, np_random, obs);
}

LunarLanderPhysics::Outcome LunarLanderPhysics::step_continuous(std::span<const double, 2> action,
                                                                rng::Generator& np_random,
                                                                std::span<float, kObsDim> obs) {
  const double a0 = std::clamp(action[0], -1.0, 1.0);  // line 510
  const double a1 = std::clamp(action[1], -1.0, 1.0);
  // Lines 528-534: main engine throttle 50%..100% when a0 > 0.
  const double m_power = a0 > 0.0 ? (std::clamp(a0, 0.0, 1.0) + 1.0) * 0.5 : 0.0;
  // Lines 573-580: side engines when |a1| > 0.5.
  const bool side = std::abs(a1) > 0.5;
  const double s_power = side ? std::clamp(std::abs(a1), 0.5, 1.0) : 0.0;
  return advance(m_power, s_power, side ? np_sign(a1) : 0.0, np_random, obs);
}

LunarLanderPhysics::Outcome LunarLanderPhysics::advance(double m_power, double s_power,
                                                        double direction,
                                                        rng::Generator& np_random,
                                                        std::span<float, kObsDim> obs) {
  // Wind and turbulence (lines 476-507): tanh(sin(2 k x) + sin(pi k x)), k = 0.01, applied
  // only while no leg touches the ground.
  if (cfg_.enable_wind && !(ground_contact_[0] || ground_contact_[1])) {
    const double wi = static_cast<double>(wind_idx_);
    const double wind_mag =
        std::tanh(std::sin(0.02 * wi) + std::sin(std::numbers::pi * 0.01 * wi)) * cfg_.wind_power;
    wind_idx_ += 1;
    lander_->ApplyForceToCenter(vec(wind_mag, 0.0), true);
    const double ti = static_cast<double>(torque_idx_);
    const double torque_mag = std::tanh(std::sin(0.02 * ti) + std::sin(std::numbers::pi * 0.01 * ti)) *
                              cfg_.turbulence_power;
    torque_idx_ += 1;
    lander_->ApplyTorque(static_cast<float>(torque_mag), true);
  }

  // Lines 519-525: orientation and the two dispersion draws (made every step).
  const double angle = lander_->GetAngle();
  const double tip[2] = {std::sin(angle), std::cos(angle)};
  const double side[2] = {-tip[1], tip[0]};
  double dispersion[2];
  for (double& d : dispersion) d = np_random.uniform(-1.0, +1.0) / kScale;

  if (m_power > 0.0) {  // main engine, lines 540-570
    const double ox = tip[0] * (kMainEngineYLocation / kScale + 2 * dispersion[0]) +
                      side[0] * dispersion[1];
    const double oy = -tip[1] * (kMainEngineYLocation / kScale + 2 * dispersion[0]) -
                      side[1] * dispersion[1];
    const b2Vec2 p = lander_->GetPosition();
    const b2Vec2 impulse_pos = vec(double(p.x) + ox, double(p.y) + oy);
    lander_->ApplyLinearImpulse(
        vec(-ox * kMainEnginePower * m_power, -oy * kMainEnginePower * m_power), impulse_pos, true);
  }

  if (s_power > 0.0) {  // side engines, lines 586-617
    const double ox =
        tip[0] * dispersion[0] + side[0] * (3 * dispersion[1] + direction * kSideEngineAway / kScale);
    const double oy =
        -tip[1] * dispersion[0] - side[1] * (3 * dispersion[1] + direction * kSideEngineAway / kScale);
    // Line 599: 17 where SIDE_ENGINE_HEIGHT (14) was presumably meant, kept as Gymnasium has it.
    const b2Vec2 p = lander_->GetPosition();
    const b2Vec2 impulse_pos = vec(double(p.x) + ox - tip[0] * 17 / kScale,
                                   double(p.y) + oy + tip[1] * kSideEngineHeight / kScale);
    lander_->ApplyLinearImpulse(
        vec(-ox * kSideEnginePower * s_power, -oy * kSideEnginePower * s_power), impulse_pos, true);
  }

  order_->next_batch();
  sort_contacts(true);
  world_->Step(static_cast<float>(1.0 / kFps), 6 * 30, 2 * 30);  // line 619

  // State (lines 621-633) in float64, rounded to float32 for the observation.
  const b2Vec2 pos = lander_->GetPosition();
  const b2Vec2 vel = lander_->GetLinearVelocity();
  double s[kObsDim];
  s[0] = (double(pos.x) - kViewportW / kScale / 2) / (kViewportW / kScale / 2);
  s[1] = (double(pos.y) - (helipad_y_ + kLegDown / kScale)) / (kViewportH / kScale / 2);
  s[2] = double(vel.x) * (kViewportW / kScale / 2) / kFps;
  s[3] = double(vel.y) * (kViewportH / kScale / 2) / kFps;
  s[4] = lander_->GetAngle();
  s[5] = 20.0 * double(lander_->GetAngularVelocity()) / kFps;
  s[6] = ground_contact_[0] ? 1.0 : 0.0;
  s[7] = ground_contact_[1] ? 1.0 : 0.0;
  for (int i = 0; i < kObsDim; ++i) obs[i] = static_cast<float>(s[i]);

  // Reward (lines 636-652).
  const double shaping = -100 * std::sqrt(s[0] * s[0] + s[1] * s[1]) -
                         100 * std::sqrt(s[2] * s[2] + s[3] * s[3]) - 100 * std::abs(s[4]) +
                         10 * s[6] + 10 * s[7];
  Outcome out;
  if (has_prev_shaping_) out.reward = shaping - prev_shaping_;
  prev_shaping_ = shaping;
  has_prev_shaping_ = true;
  out.reward -= m_power * 0.30;
  out.reward -= s_power * 0.03;

  // Termination (lines 654-660): crash or out of view, or at rest (the body fell asleep).
  if (game_over_ || std::abs(s[0]) >= 1.0) {
    out.terminated = true;
    out.reward = -100;
  }
  if (!lander_->IsAwake()) {
    out.terminated = true;
    out.reward = +100;
  }
  return out;
}

}  // namespace erts::envs::box2d
