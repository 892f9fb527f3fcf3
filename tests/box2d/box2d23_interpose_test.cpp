// erts's Box2D 2.3 ports that replace libbox2d functions process-wide (envs/box2d/box2d23_toi,
// box2d23_island, box2d23_broad_phase, box2d23_polygon_collision, box2d23_edge_polygon,
// box2d23_revolute_joint) are the ones running, in this test binary and in build/erts, and
// compute what Box2D 2.3.10 computes. Each test fails if an interposition stops binding (a
// -Bsymbolic or protected-visibility libbox2d, an inlined call, an object file not linked in).
#include <gtest/gtest.h>
#include <box2d/box2d.h>
#include <unistd.h>

#include <array>
#include <climits>
#include <cstdio>
#include <string>

#include "envs/box2d/box2d23_island.hpp"
#include "envs/box2d/box2d23_step.hpp"
#include "envs/box2d/box2d23_toi.hpp"

namespace erts::envs::box2d_test {
namespace {

// The libbox2d functions that libbox2d itself calls through its PLT and erts defines.
constexpr std::array<const char*, 6> kInterposed = {
    "_ZN7b2World5SolveERK10b2TimeStep",                          // b2World::Solve
    "_ZN7b2World8SolveTOIERK10b2TimeStep",                       // b2World::SolveTOI
    "_ZN9b2Fixture11SynchronizeEP12b2BroadPhaseRK11b2TransformS4_",  // b2Fixture::Synchronize
    "_ZN13b2DynamicTree9MoveProxyEiRK6b2AABBRK6b2Vec2",          // b2DynamicTree::MoveProxy
    "_Z17b2CollidePolygonsP10b2ManifoldPK14b2PolygonShapeRK11b2TransformS3_S6_",
    "_Z23b2CollideEdgeAndPolygonP10b2ManifoldPK11b2EdgeShapeRK11b2TransformPK14b2PolygonShapeS6_",
};

// What the dynamic linker reports binding, with every relocation resolved at start-up.
std::string bindings_of(const std::string& exe, const std::string& args) {
  const std::string cmd = "LD_BIND_NOW=1 LD_DEBUG=bindings '" + exe + "' " + args + " 2>&1 >/dev/null";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  pclose(p);
  return out;
}

void expect_libbox2d_binds_to(const std::string& exe, const std::string& args) {
  const std::string out = bindings_of(exe, args);
  ASSERT_NE(out.find("binding file"), std::string::npos) << "no LD_DEBUG output from " << exe;
  for (const char* sym : kInterposed) {
    const std::string line =
        "libbox2d.so.2 [0] to " + exe + " [0]: normal symbol `" + std::string(sym) + "'";
    EXPECT_NE(out.find(line), std::string::npos) << exe << ": libbox2d's " << sym << " not bound to it";
  }
}

TEST(Box2D23Interposition, LibBox2dBindsToThisTestBinary) {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  ASSERT_GT(n, 0);
  self[n] = '\0';
  expect_libbox2d_binds_to(self, "--gtest_list_tests");
}

TEST(Box2D23Interposition, LibBox2dBindsToErts) { expect_libbox2d_binds_to(ERTS_BINARY, "--help"); }

TEST(Box2D23Interposition, EveryStepRunsTheSolvePorts) {
  b2World world(b2Vec2(0.0f, -10.0f));
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  b2Body* body = world.CreateBody(&bd);
  b2CircleShape c;
  c.m_radius = 0.5f;
  body->CreateFixture(&c, 1.0f);
  const auto step0 = box2d::box2d23_step_calls();
  const auto solve0 = box2d::box2d23_solve_calls();
  const auto toi0 = box2d::box2d23_solve_toi_calls();
  for (int i = 0; i < 10; ++i) world.Step(1.0f / 60.0f, 8, 3);
  EXPECT_EQ(box2d::box2d23_step_calls() - step0, 10u);
  EXPECT_EQ(box2d::box2d23_solve_calls() - solve0, 10u);
  EXPECT_EQ(box2d::box2d23_solve_toi_calls() - toi0, 10u);
  world.SetContinuousPhysics(false);
  world.Step(1.0f / 60.0f, 8, 3);
  EXPECT_EQ(box2d::box2d23_step_calls() - step0, 11u);
  EXPECT_EQ(box2d::box2d23_solve_calls() - solve0, 11u);
  EXPECT_EQ(box2d::box2d23_solve_toi_calls() - toi0, 10u);
  // erts's Step times the whole step only (box2d23_step.hpp): the phases' times stay 0.
  const b2Profile& p = world.GetProfile();
  EXPECT_EQ(p.collide, 0.0f);
  EXPECT_EQ(p.solve, 0.0f);
  EXPECT_EQ(p.solveInit, 0.0f);
  EXPECT_EQ(p.solveVelocity, 0.0f);
  EXPECT_EQ(p.solvePosition, 0.0f);
  EXPECT_EQ(p.solveTOI, 0.0f);
  EXPECT_EQ(p.broadphase, 0.0f);
  EXPECT_GE(p.step, 0.0f);
}

// Scenarios that each exercise one replaced function. The expected values are what the same
// scenario computes built against Box2D 2.3.10 (pybox2d 2.3.10's Box2D/ sources, g++ -O2
// -ffp-contract=off, x86-64); stock Box2D 2.4.1 computes other values in every one (noted).
struct State {
  float x, y, a, vx, vy, w;
};

State state_of(const b2Body* b) {
  const b2Vec2 p = b->GetPosition(), v = b->GetLinearVelocity();
  return {p.x, p.y, b->GetAngle(), v.x, v.y, b->GetAngularVelocity()};
}

void expect_state(const State& got, const State& want, const char* what) {
  EXPECT_EQ(got.x, want.x) << what;
  EXPECT_EQ(got.y, want.y) << what;
  EXPECT_EQ(got.a, want.a) << what;
  EXPECT_EQ(got.vx, want.vx) << what;
  EXPECT_EQ(got.vy, want.vy) << what;
  EXPECT_EQ(got.w, want.w) << what;
}

b2Body* make_body(b2World& w, b2BodyType type, b2Vec2 p, float angle, const b2Shape& shape,
                  float mass = 0, float inertia = 0) {
  b2BodyDef bd;
  bd.type = type;
  bd.position = p;
  bd.angle = angle;
  b2Body* b = w.CreateBody(&bd);
  b2FixtureDef fd;
  fd.shape = &shape;
  fd.density = 1.0f;
  fd.friction = 0.6f;
  b->CreateFixture(&fd);
  if (type == b2_dynamicBody) {  // explicit mass: 2.4's polygon mass rounds differently
    b2MassData md;
    md.mass = mass;
    md.center.Set(0.0f, 0.0f);
    md.I = inertia;
    b->SetMassData(&md);
  }
  return b;
}

constexpr float kDt = 1.0f / 60.0f;

TEST(Box2D23Interposition, TimeOfImpactAsBox2D23) {
  // A fast small circle hits a static one: TOI sub-steps (2.4's b2Sweep::Advance rounds
  // differently: 2.4 ends at x 0x1.056d78p-5, y 0x1.82c56ep-4).
  b2World w(b2Vec2(0.0f, -10.0f));
  b2CircleShape big;
  big.m_radius = 1.0f;
  big.m_p.Set(0.0f, -1.0f);
  make_body(w, b2_staticBody, b2Vec2(0, 0), 0, big);
  b2CircleShape small;
  small.m_radius = 0.1f;
  b2Body* b = make_body(w, b2_dynamicBody, b2Vec2(0.05f, 1.0f), 0.0f, small, 1.0f, 0.5f);
  b->SetLinearVelocity(b2Vec2(0.5f, -70.0f));
  b->SetAngularVelocity(3.0f);
  for (int t = 0; t < 8; ++t) w.Step(kDt, 8, 3);
  expect_state(state_of(b),
               {0x1.056d78p-5f, 0x1.82c564p-4f, 0x1.30732p-2f, -0x1.ab45bp-3f, 0x1.ba2bf8p-8f,
                0x1.123bdcp+1f},
               "fast circle");
}

TEST(Box2D23Interposition, BroadPhaseAsBox2D23) {
  // A circle passes a static one without touching: the non-touching contact lives while the
  // fat AABBs overlap, steps 37 to 87 in 2.3 (2.4: to 90).
  b2World w(b2Vec2(0.0f, 0.0f));
  b2CircleShape c;
  c.m_radius = 0.5f;
  make_body(w, b2_staticBody, b2Vec2(0, 0), 0, c);
  b2Body* b = make_body(w, b2_dynamicBody, b2Vec2(-3.0f, 1.15f), 0.0f, c, 1.0f, 0.5f);
  b->SetLinearVelocity(b2Vec2(3.0f, 0.0f));
  int created = -1, destroyed = -1;
  for (int t = 0; t < 120; ++t) {
    w.Step(kDt, 8, 3);
    if (w.GetContactCount() == 1 && created < 0) created = t;
    if (w.GetContactCount() == 0 && created >= 0 && destroyed < 0) destroyed = t;
  }
  EXPECT_EQ(created, 37);
  EXPECT_EQ(destroyed, 88);
}

TEST(Box2D23Interposition, PolygonCollisionAsBox2D23) {
  // A tilted, spinning hexagon falls onto a static box (2.4: x 0x1.bae766p-2).
  b2World w(b2Vec2(0.0f, -10.0f));
  b2PolygonShape ground;
  ground.SetAsBox(2.0f, 0.5f, b2Vec2(0.0f, -0.5f), 0.0f);
  make_body(w, b2_staticBody, b2Vec2(0, 0), 0, ground);
  const b2Vec2 v[6] = {{-0.47f, 0.57f}, {-0.57f, 0.0f}, {-0.57f, -0.33f},
                       {0.57f, -0.33f}, {0.57f, 0.0f},  {0.47f, 0.57f}};
  b2PolygonShape hex;
  hex.Set(v, 6);
  b2Body* b = make_body(w, b2_dynamicBody, b2Vec2(0.1f, 0.8f), 0.3f, hex, 1.0f, 0.1f);
  b->SetAngularVelocity(2.0f);
  for (int t = 0; t < 60; ++t) w.Step(kDt, 8, 3);
  expect_state(state_of(b),
               {0x1.bae764p-2f, 0x1.613fb2p-2f, 0x1.2c5bbcp-18f, -0x1p-28f, 0x1p-26f,
                0x1.065a74p-26f},
               "hexagon on a box");
}

TEST(Box2D23Interposition, EdgePolygonCollisionAsBox2D23) {
  // A tilted, spinning box falls onto a sloped two-sided edge (2.4: x 0x1.2f499cp-2).
  b2World w(b2Vec2(0.0f, -10.0f));
  b2EdgeShape edge;
  edge.SetTwoSided(b2Vec2(-2.0f, 0.0f), b2Vec2(2.0f, 0.1f));
  make_body(w, b2_staticBody, b2Vec2(0, 0), 0, edge);
  b2PolygonShape box;
  box.SetAsBox(0.3f, 0.2f);
  b2Body* b = make_body(w, b2_dynamicBody, b2Vec2(0.1f, 0.6f), 0.3f, box, 1.0f, 0.05f);
  b->SetAngularVelocity(2.0f);
  for (int t = 0; t < 60; ++t) w.Step(kDt, 8, 3);
  expect_state(state_of(b),
               {0x1.2f499ep-2f, 0x1.178a64p-2f, 0x1.7c9a72p-6f, -0x1.796754p-27f,
                -0x1.0fea24p-27f, -0x1.7c442p-29f},
               "box on an edge");
}

TEST(Box2D23Interposition, IslandIntegrationAsBox2D23) {
  // A force on a body whose mass * inverse mass is not 1, with damping (2.4: x 0x1.5c682p-6).
  b2World w(b2Vec2(0.0f, -10.0f));
  b2CircleShape c;
  c.m_radius = 0.1f;
  b2Body* b = make_body(w, b2_dynamicBody, b2Vec2(0, 0), 0, c, 0.0711111203f, 0.001f);
  b->SetLinearDamping(0.5f);
  b->SetAngularDamping(0.3f);
  b->SetAngularVelocity(1.0f);
  for (int t = 0; t < 5; ++t) {
    b->ApplyForceToCenter(b2Vec2(0.37f, 0.11f), true);
    w.Step(kDt, 8, 3);
  }
  expect_state(state_of(b),
               {0x1.5c59c2p-6f, -0x1.1af832p-5f, 0x1.503f52p-4f, 0x1.b105c6p-2f, -0x1.5fbfe6p-1f,
                0x1.f353cep-1f},
               "forced, damped body");
}

TEST(Box2D23Interposition, MotorSettersLetBodiesSleepAsBox2D23) {
  // A pendulum at rest on a motor whose torque is set to another value every step falls asleep
  // at step 29 in 2.3; 2.4's setters restart its sleep timer every step, so it never sleeps.
  b2World w(b2Vec2(0.0f, -10.0f));
  b2PolygonShape box;
  box.SetAsBox(0.1f, 0.1f);
  b2Body* ground = make_body(w, b2_staticBody, b2Vec2(0, 0), 0, box);
  b2Body* bob = make_body(w, b2_dynamicBody, b2Vec2(0.0f, -1.0f), 0.0f, box, 1.0f, 0.01f);
  b2RevoluteJointDef jd;
  jd.Initialize(ground, bob, b2Vec2(0.0f, 0.0f));
  jd.enableMotor = true;
  jd.maxMotorTorque = 10.0f;
  auto* joint = static_cast<b2RevoluteJoint*>(w.CreateJoint(&jd));
  int asleep_at = -1;
  for (int t = 0; t < 120; ++t) {
    joint->SetMotorSpeed(0.0f);
    joint->SetMaxMotorTorque(t % 2 ? 10.0f : 10.5f);
    w.Step(kDt, 8, 3);
    if (!bob->IsAwake() && asleep_at < 0) asleep_at = t;
  }
  EXPECT_EQ(asleep_at, 29);
  // And a setter wakes a sleeping body, as in both versions.
  joint->SetMotorSpeed(1.0f);
  EXPECT_TRUE(bob->IsAwake());
}

}  // namespace
}  // namespace erts::envs::box2d_test
