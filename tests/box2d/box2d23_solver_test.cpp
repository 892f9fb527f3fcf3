// The revolute joint's inlined, split 3x3 / 2x2 solves (envs/box2d/box2d23_revolute_joint.hpp) are
// bit-identical to libbox2d's own b2Mat33::Solve33 / Solve22, which they replace for speed; the
// TOI solver skips b2TimeOfImpact only where it could not have reported e_touching.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include <box2d/box2d.h>
#include <box2d/b2_time_of_impact.h>

#include "envs/box2d/box2d23_revolute_joint.hpp"
#include "envs/box2d/box2d23_toi.hpp"

namespace {

using erts::envs::box2d::solve22;
using erts::envs::box2d::solve22_inv_det;
using erts::envs::box2d::solve33;
using erts::envs::box2d::solve33_factors;

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Symmetric effective-mass-like matrices (as the joint builds them) and general ones, at
// magnitudes from 1e-4 to 1e4, plus singular ones (det == 0 takes the library's zero branch).
b2Mat33 random_matrix(std::mt19937& g, int kind) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> e(-4, 4);
  auto val = [&] { return u(g) * std::pow(10.0f, static_cast<float>(e(g))); };
  b2Mat33 m;
  m.ex.Set(val(), val(), val());
  m.ey.Set(val(), val(), val());
  m.ez.Set(val(), val(), val());
  if (kind == 1) {  // symmetric
    m.ex.y = m.ey.x;
    m.ex.z = m.ez.x;
    m.ey.z = m.ez.y;
  } else if (kind == 2) {  // singular: two equal columns
    m.ez = m.ey;
  }
  return m;
}

TEST(Box2D23Solver, Solve33AndSolve22AreBitIdenticalToLibbox2d) {
  std::mt19937 g(12345);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  int compared = 0;
  for (int i = 0; i < 200000; ++i) {
    const b2Mat33 m = random_matrix(g, i % 3);
    const b2Vec3 b(u(g), u(g), u(g));
    const b2Vec3 lib3 = m.Solve33(b), own3 = solve33(m, solve33_factors(m), b);
    ASSERT_TRUE(same_bits(lib3.x, own3.x) && same_bits(lib3.y, own3.y) && same_bits(lib3.z, own3.z))
        << "Solve33 differs at case " << i;
    const b2Vec2 b2v(b.x, b.y);
    const b2Vec2 lib2 = m.Solve22(b2v), own2 = solve22(m, solve22_inv_det(m), b2v);
    ASSERT_TRUE(same_bits(lib2.x, own2.x) && same_bits(lib2.y, own2.y))
        << "Solve22 differs at case " << i;
    ++compared;
  }
  EXPECT_EQ(compared, 200000);
}

// Random boxes swept past a static edge (as the walker's legs past the ground): wherever
// toi_surely_apart lets SolveTOI skip b2TimeOfImpact, b2TimeOfImpact reports no touching.
TEST(Box2D23Solver, TimeOfImpactIsSkippedOnlyWhereItCannotTouch) {
  std::mt19937 g(777);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto in = [&](float lo, float hi) { return lo + (hi - lo) * u(g); };
  int skipped = 0, touching = 0, near_not_skipped = 0;
  for (int i = 0; i < 100000; ++i) {
    b2EdgeShape edge;
    const b2Vec2 e1(in(-1.0f, 0.0f), in(-0.3f, 0.3f)), e2(in(0.1f, 1.0f), in(-0.3f, 0.3f));
    edge.SetTwoSided(e1, e2);
    b2AABB still;
    b2Transform identity;
    identity.SetIdentity();
    edge.ComputeAABB(&still, identity, 0);
    b2PolygonShape box;
    box.SetAsBox(in(0.02f, 0.6f), in(0.02f, 0.6f));
    b2Sweep moving;
    moving.localCenter.Set(in(-0.05f, 0.05f), in(-0.05f, 0.05f));
    moving.c0.Set(in(-1.8f, 1.8f), in(-0.4f, 1.0f));
    moving.c = moving.c0 + b2Vec2(in(-0.4f, 0.4f), in(-0.4f, 0.4f));
    moving.a0 = in(-3.0f, 3.0f);
    moving.a = moving.a0 + in(-0.6f, 0.6f);
    moving.alpha0 = 0.0f;
    b2TOIInput input;
    input.proxyA.Set(&edge, 0);
    input.proxyB.Set(&box, 0);
    input.sweepA.localCenter.SetZero();
    input.sweepA.c0.SetZero();
    input.sweepA.c.SetZero();
    input.sweepA.a0 = input.sweepA.a = 0.0f;
    input.sweepA.alpha0 = 0.0f;
    input.sweepB = moving;
    input.tMax = 1.0f;
    b2TOIOutput output;
    b2TimeOfImpact(&output, &input);
    const bool skip = erts::envs::box2d::toi_surely_apart(
        still, input.proxyB, moving, input.proxyA.m_radius + input.proxyB.m_radius);
    if (output.state == b2TOIOutput::e_touching) ++touching;
    if (skip) {
      ++skipped;
      ASSERT_NE(output.state, b2TOIOutput::e_touching) << "case " << i;
    } else if (output.state != b2TOIOutput::e_touching) {
      ++near_not_skipped;
    }
  }
  std::printf("TOI shortcut: %d of 100000 skipped, %d touching, %d neither\n", skipped, touching,
              near_not_skipped);
  EXPECT_GT(skipped, 20000);
  EXPECT_GT(touching, 5000);
}

}  // namespace
