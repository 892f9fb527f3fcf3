// A revolute joint that solves its limit the way Box2D 2.3 does, inside a Box2D 2.4 world.
//
// Why: Gymnasium runs on pybox2d 2.3.10 (Box2D 2.3). Box2D 2.4 rewrote the revolute joint's
// limit: 2.3 solves an active limit together with the point constraint as one 3x3 block with a
// lower/upper/inactive state chosen at the start of the step; 2.4 solves separate speculative
// lower and upper angular constraints. Both Gymnasium Box2D envs start with joints beyond their
// limits (the walker's knees at 0 with upper limit -0.1, the lander's legs at 0 outside
// [0.4, 0.9] / [-0.9, -0.4]), so with 2.4's joint the very first physics step (inside reset)
// already differs from Gymnasium by ~1e-2 (walker joint angles) and ~2e-4 (lander spin).
//
// How: Box2D 2.4 builds joints only through b2World::CreateJoint. make_box2d23_revolute_joint
// creates a stock b2RevoluteJoint there, then constructs this subclass in the same storage
// (same size, static_assert'ed), keeping the world's and bodies' links to it. The subclass
// overrides only the three solver callbacks; everything else (GetJointAngle, GetMotorSpeed,
// ...) is 2.4's own, which behaves as 2.3's, except the two motor setters below. The solver follows Box2D 2.3.10
// Box2D/Dynamics/Joints/b2RevoluteJoint.cpp (InitVelocityConstraints, SolveVelocityConstraints,
// SolvePositionConstraints) operation for operation, so that float rounding matches too.
//
// The file also defines b2RevoluteJoint::SetMotorSpeed and SetMaxMotorTorque as Box2D 2.3 has
// them, for every b2RevoluteJoint in the process (erts's calls bind to them at link time, and
// libbox2d's own would through its PLT; erts_box2d's CMake target forces them in with -u): 2.3
// wakes both bodies on every call, waking only sleeping ones; 2.4 wakes them only when the value
// changes, restarting an awake body's sleep timer, so the walkers, whose motors change every
// step, never fall asleep where Gymnasium's do (94 of 100 Hardcore heuristic episodes agreed
// before, 100 after).
//
// Constraints on use: the world must never DestroyJoint() these joints (destroying the world is
// fine: Box2D frees joint storage without running destructors).
//
//
// Speed: the velocity solve runs 4 joints x 180 iterations per walker step and is latency-bound,
// so it inlines b2Mat33::Solve33 / Solve22 and takes their mass-only parts (the inverse
// determinants, ey x ez: one division each) out of the iterations, computed once per step.
// solve33 / solve22 below are the library's operations in the library's order, so bit-identical
// (checked against libbox2d by tests/box2d/box2d23_solver_test.cpp). b2World::Solve's port
// goes further: it solves these joints as RevoluteRow23 (below) without a virtual call, the
// effective mass and the motor's bound computed once per step as well.
#pragma once

#include <box2d/b2_math.h>
#include <box2d/b2_time_step.h>

class b2World;
class b2Joint;
class b2RevoluteJoint;
struct b2RevoluteJointDef;

namespace erts::envs::box2d {

// b2Mat33::Solve33 of Box2D 2.4.1 (b2_math.cpp), split: the factors depend on the matrix
// alone, so a caller solving many right-hand sides with one matrix computes them once.
// solve33(m, solve33_factors(m), b) == m.Solve33(b), bit for bit (0 for a singular matrix).
struct Solve33Factors {
  float inv_det;       // 1 / (ex . (ey x ez)), or 0 if that is 0
  b2Vec3 ey_cross_ez;
};
inline Solve33Factors solve33_factors(const b2Mat33& m) {
  Solve33Factors f;
  f.ey_cross_ez = b2Cross(m.ey, m.ez);
  float det = b2Dot(m.ex, f.ey_cross_ez);
  if (det != 0.0f) det = 1.0f / det;
  f.inv_det = det;
  return f;
}
inline b2Vec3 solve33(const b2Mat33& m, const Solve33Factors& f, const b2Vec3& b) {
  b2Vec3 x;
  x.x = f.inv_det * b2Dot(b, f.ey_cross_ez);
  x.y = f.inv_det * b2Dot(m.ex, b2Cross(b, m.ez));
  x.z = f.inv_det * b2Dot(m.ex, b2Cross(m.ey, b));
  return x;
}

// b2Mat33::Solve22 of Box2D 2.4.1 (the upper-left 2x2 block), split the same way:
// solve22(m, solve22_inv_det(m), b) == m.Solve22(b), bit for bit.
inline float solve22_inv_det(const b2Mat33& m) {
  float det = m.ex.x * m.ey.y - m.ey.x * m.ex.y;
  if (det != 0.0f) det = 1.0f / det;
  return det;
}
inline b2Vec2 solve22(const b2Mat33& m, float inv_det, const b2Vec2& b) {
  b2Vec2 x;
  x.x = inv_det * (m.ey.y * b.x - m.ey.x * b.y);
  x.y = inv_det * (m.ex.x * b.y - m.ex.y * b.x);
  return x;
}

b2RevoluteJoint* make_box2d23_revolute_joint(b2World& world, const b2RevoluteJointDef& def);

// The island solver's fast path (box2d23_island.cpp): one step's velocity constraint of a 2.3
// revolute joint as plain data, solved without a virtual call and with everything that is
// constant over the velocity iterations (the effective mass, its Solve33 / Solve22 factors, the
// motor's impulse bound, which parts are active) computed once, in InitVelocityConstraints, not
// on each of the 180 iterations. solve_revolute_row23 is the joint's SolveVelocityConstraints
// (which calls it too), the same operations in the same order, so bit-identical.
enum class RevoluteLimit23 : int32 { kInactive = 0, kAtLower = 1, kAtUpper = 2, kEqual = 3 };
struct RevoluteRow23 {
  b2Velocity* velA;  // the island's velocities of body A and body B
  b2Velocity* velB;
  float mA, mB, iA, iB;
  b2Vec2 rA, rB;
  bool motor;  // the motor is solved (enabled, not equal limits, not fixed rotation)
  bool limit;  // the 3x3 limit block is solved (enabled, active, not fixed rotation)
  RevoluteLimit23 state;
  float motorSpeed, axialMass, maxImpulse;  // maxImpulse = h * maxMotorTorque
  b2Mat33 mass;                             // 2.3's m_mass, the 3x3 effective mass
  Solve33Factors factors33;
  float invDet22;
  // Accumulated impulses: the point constraint's (x, y), the limit's z, the motor's.
  b2Vec3 impulse;
  float motorImpulse;
};

// If `joint` was made by make_box2d23_revolute_joint: runs its InitVelocityConstraints (2.4's
// initialisation, 2.3's warm start) and fills `row`; returns false (doing nothing) otherwise.
bool init_revolute_row23(b2Joint* joint, const b2SolverData& data, RevoluteRow23& row);
// Writes the row's accumulated impulses back to its joint (after the velocity iterations).
void store_revolute_row23(b2Joint* joint, const RevoluteRow23& row);
// The joint's SolvePositionConstraints, without the virtual call (joint: one with a row).
bool solve_revolute_position23(b2Joint* joint, const b2SolverData& data);

// Box2D 2.3.10's b2RevoluteJoint::SolveVelocityConstraints on a row.
[[gnu::always_inline]] inline void solve_revolute_row23(RevoluteRow23& r) {
  b2Vec2 vA = r.velA->v;
  float wA = r.velA->w;
  b2Vec2 vB = r.velB->v;
  float wB = r.velB->w;
  const float mA = r.mA, mB = r.mB, iA = r.iA, iB = r.iB;

  // Motor.
  if (r.motor) {
    const float Cdot = wB - wA - r.motorSpeed;
    float impulse = -r.axialMass * Cdot;
    const float old_impulse = r.motorImpulse;
    const float max_impulse = r.maxImpulse;
    r.motorImpulse = b2Clamp(r.motorImpulse + impulse, -max_impulse, max_impulse);
    impulse = r.motorImpulse - old_impulse;
    wA -= iA * impulse;
    wB += iB * impulse;
  }

  if (r.limit) {
    // Limit and point constraint as one 3x3 block; drop to the 2x2 point constraint when the
    // accumulated limit impulse would pull instead of push.
    const b2Mat33& mass = r.mass;
    const b2Vec2 Cdot1 = vB + b2Cross(wB, r.rB) - vA - b2Cross(wA, r.rA);
    const float Cdot2 = wB - wA;
    const b2Vec3 Cdot(Cdot1.x, Cdot1.y, Cdot2);
    b2Vec3 impulse = -solve33(mass, r.factors33, Cdot);
    float& acc_z = r.impulse.z;

    if (r.state == RevoluteLimit23::kEqual) {
      r.impulse.x += impulse.x;
      r.impulse.y += impulse.y;
      acc_z += impulse.z;
    } else {
      const float new_impulse = acc_z + impulse.z;
      const bool release =
          r.state == RevoluteLimit23::kAtLower ? new_impulse < 0.0f : new_impulse > 0.0f;
      if (release) {
        const b2Vec2 rhs = -Cdot1 + acc_z * b2Vec2(mass.ez.x, mass.ez.y);
        const b2Vec2 reduced = solve22(mass, r.invDet22, rhs);
        impulse.x = reduced.x;
        impulse.y = reduced.y;
        impulse.z = -acc_z;
        r.impulse.x += reduced.x;
        r.impulse.y += reduced.y;
        acc_z = 0.0f;
      } else {
        r.impulse.x += impulse.x;
        r.impulse.y += impulse.y;
        acc_z += impulse.z;
      }
    }

    const b2Vec2 P(impulse.x, impulse.y);
    vA -= mA * P;
    wA -= iA * (b2Cross(r.rA, P) + impulse.z);
    vB += mB * P;
    wB += iB * (b2Cross(r.rB, P) + impulse.z);
  } else {
    // Point constraint alone.
    const b2Vec2 Cdot = vB + b2Cross(wB, r.rB) - vA - b2Cross(wA, r.rA);
    const b2Vec2 impulse = solve22(r.mass, r.invDet22, -Cdot);
    r.impulse.x += impulse.x;
    r.impulse.y += impulse.y;
    vA -= mA * impulse;
    wA -= iA * b2Cross(r.rA, impulse);
    vB += mB * impulse;
    wB += iB * b2Cross(r.rB, impulse);
  }

  r.velA->v = vA;
  r.velA->w = wA;
  r.velB->v = vB;
  r.velB->w = wB;
}

}  // namespace erts::envs::box2d
