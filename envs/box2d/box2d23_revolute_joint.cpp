#include "envs/box2d/box2d23_revolute_joint.hpp"

#include <box2d/box2d.h>

#include <new>
#include <stdexcept>
#include <typeinfo>

namespace erts::envs::box2d {

namespace {

// Box2D 2.3's b2LimitState.
using LimitState = RevoluteLimit23;
constexpr LimitState kInactiveLimit = RevoluteLimit23::kInactive;
constexpr LimitState kAtLowerLimit = RevoluteLimit23::kAtLower;
constexpr LimitState kAtUpperLimit = RevoluteLimit23::kAtUpper;
constexpr LimitState kEqualLimits = RevoluteLimit23::kEqual;

class Box2D23RevoluteJoint final : public b2RevoluteJoint {
 public:
  // The links the world and the two bodies hold to the freshly created joint (it is the head of
  // the world's joint list and of both bodies' joint-edge lists right after CreateJoint).
  struct Links {
    b2Joint* next;
    b2JointEdge edge_a, edge_b;
  };

  Box2D23RevoluteJoint(const b2RevoluteJointDef* def, const Links& links) : b2RevoluteJoint(def) {
    m_prev = nullptr;
    m_next = links.next;
    m_edgeA = links.edge_a;
    m_edgeB = links.edge_b;
    set_limit_state(kInactiveLimit);
    limit_impulse() = 0.0f;
  }

 private:
  // Box2D 2.3 state kept in 2.4's members (no members may be added): the 3-vector impulse is
  // (m_impulse.x, m_impulse.y, m_lowerImpulse); the limit state is stored in m_upperImpulse.
  float& limit_impulse() { return m_lowerImpulse; }
  LimitState limit_state() const { return static_cast<LimitState>(static_cast<int>(m_upperImpulse)); }
  void set_limit_state(LimitState s) { m_upperImpulse = static_cast<float>(s); }

  // 2.3's m_mass, the 3x3 effective mass of (point, angle), from m_rA / m_rB (constant during a
  // step's velocity iterations; recomputing it is cheap and off the solve's critical path).
  b2Mat33 mass33() const {
    const float mA = m_invMassA, mB = m_invMassB, iA = m_invIA, iB = m_invIB;
    b2Mat33 m;
    m.ex.x = mA + mB + m_rA.y * m_rA.y * iA + m_rB.y * m_rB.y * iB;
    m.ey.x = -m_rA.y * m_rA.x * iA - m_rB.y * m_rB.x * iB;
    m.ez.x = -m_rA.y * iA - m_rB.y * iB;
    m.ex.y = m.ey.x;
    m.ey.y = mA + mB + m_rA.x * m_rA.x * iA + m_rB.x * m_rB.x * iB;
    m.ez.y = m_rA.x * iA + m_rB.x * iB;
    m.ex.z = m.ez.x;
    m.ey.z = m.ez.y;
    m.ez.z = iA + iB;
    return m;
  }

  // The parts of Solve33 / Solve22 that depend on the mass alone (the inverse determinants and
  // ey x ez), computed once per step in InitVelocityConstraints instead of on each of the 180
  // iterations. They live in 2.4's solver scratch members, which the overridden callbacks
  // otherwise never use: m_K (4 floats) and m_angle.
  void store_solve_factors() {
    const Solve33Factors f3 = solve33_factors(mass33());
    m_K.ex.x = f3.inv_det;
    m_K.ex.y = f3.ey_cross_ez.x;
    m_K.ey.x = f3.ey_cross_ez.y;
    m_K.ey.y = f3.ey_cross_ez.z;
    m_angle = solve22_inv_det(mass33());
  }
  Solve33Factors factors33() const { return {m_K.ex.x, b2Vec3(m_K.ex.y, m_K.ey.x, m_K.ey.y)}; }
  float inv_det22() const { return m_angle; }

  void InitVelocityConstraints(const b2SolverData& data) override {
    // 2.4's own initialisation fills the solver temporaries (island indices, local centres,
    // inverse masses, m_rA, m_rB, and m_axialMass == 2.3's m_motorMass). Its warm start is
    // neutralised by zeroing the impulses it would apply; 2.3's warm start follows.
    const b2Vec2 impulse = m_impulse;
    const float motor_impulse = m_motorImpulse;
    const float z = limit_impulse();
    const LimitState prev_state = limit_state();
    m_impulse.SetZero();
    m_motorImpulse = 0.0f;
    m_lowerImpulse = 0.0f;
    m_upperImpulse = 0.0f;
    b2RevoluteJoint::InitVelocityConstraints(data);
    m_impulse = impulse;
    m_motorImpulse = motor_impulse;
    float impulse_z = z;
    LimitState state = prev_state;
    store_solve_factors();  // after 2.4's initialisation: it sets m_rA, m_rB and writes m_K, m_angle

    const float mA = m_invMassA, mB = m_invMassB, iA = m_invIA, iB = m_invIB;
    const bool fixed_rotation = (iA + iB == 0.0f);
    const float aA = data.positions[m_indexA].a;
    const float aB = data.positions[m_indexB].a;
    b2Vec2 vA = data.velocities[m_indexA].v;
    float wA = data.velocities[m_indexA].w;
    b2Vec2 vB = data.velocities[m_indexB].v;
    float wB = data.velocities[m_indexB].w;

    if (m_enableMotor == false || fixed_rotation) m_motorImpulse = 0.0f;

    if (m_enableLimit && fixed_rotation == false) {
      const float joint_angle = aB - aA - m_referenceAngle;
      if (b2Abs(m_upperAngle - m_lowerAngle) < 2.0f * b2_angularSlop) {
        state = kEqualLimits;
      } else if (joint_angle <= m_lowerAngle) {
        if (state != kAtLowerLimit) impulse_z = 0.0f;
        state = kAtLowerLimit;
      } else if (joint_angle >= m_upperAngle) {
        if (state != kAtUpperLimit) impulse_z = 0.0f;
        state = kAtUpperLimit;
      } else {
        state = kInactiveLimit;
        impulse_z = 0.0f;
      }
    } else {
      state = kInactiveLimit;
    }

    if (data.step.warmStarting) {
      m_impulse *= data.step.dtRatio;
      impulse_z *= data.step.dtRatio;
      m_motorImpulse *= data.step.dtRatio;
      const b2Vec2 P(m_impulse.x, m_impulse.y);
      vA -= mA * P;
      wA -= iA * (b2Cross(m_rA, P) + m_motorImpulse + impulse_z);
      vB += mB * P;
      wB += iB * (b2Cross(m_rB, P) + m_motorImpulse + impulse_z);
    } else {
      m_impulse.SetZero();
      impulse_z = 0.0f;
      m_motorImpulse = 0.0f;
    }
    limit_impulse() = impulse_z;
    set_limit_state(state);

    data.velocities[m_indexA].v = vA;
    data.velocities[m_indexA].w = wA;
    data.velocities[m_indexB].v = vB;
    data.velocities[m_indexB].w = wB;
  }

  // The velocity-iteration state, for solve_revolute_row23 (box2d23_revolute_joint.hpp).
  // Valid after InitVelocityConstraints.
  RevoluteRow23 row(const b2SolverData& data) const {
    RevoluteRow23 r;
    r.velA = &data.velocities[m_indexA];
    r.velB = &data.velocities[m_indexB];
    r.mA = m_invMassA;
    r.mB = m_invMassB;
    r.iA = m_invIA;
    r.iB = m_invIB;
    r.rA = m_rA;
    r.rB = m_rB;
    const bool fixed_rotation = (r.iA + r.iB == 0.0f);
    r.state = limit_state();
    r.motor = m_enableMotor && r.state != kEqualLimits && fixed_rotation == false;
    r.limit = m_enableLimit && r.state != kInactiveLimit && fixed_rotation == false;
    r.motorSpeed = m_motorSpeed;
    r.axialMass = m_axialMass;
    r.maxImpulse = data.step.dt * m_maxMotorTorque;
    r.mass = mass33();
    r.factors33 = factors33();
    r.invDet22 = inv_det22();
    r.impulse = b2Vec3(m_impulse.x, m_impulse.y, m_lowerImpulse);  // z: limit_impulse()
    r.motorImpulse = m_motorImpulse;
    return r;
  }

 public:
  void store(const RevoluteRow23& r) {
    m_impulse.x = r.impulse.x;
    m_impulse.y = r.impulse.y;
    limit_impulse() = r.impulse.z;
    m_motorImpulse = r.motorImpulse;
  }

  void InitVelocityConstraints(const b2SolverData& data, RevoluteRow23& r) {
    InitVelocityConstraints(data);
    r = row(data);
  }

  void SolveVelocityConstraints(const b2SolverData& data) override {
    RevoluteRow23 r = row(data);
    solve_revolute_row23(r);
    store(r);
  }

  bool SolvePositionConstraints(const b2SolverData& data) override {
    b2Vec2 cA = data.positions[m_indexA].c;
    float aA = data.positions[m_indexA].a;
    b2Vec2 cB = data.positions[m_indexB].c;
    float aB = data.positions[m_indexB].a;
    b2Rot qA, qB;  // set below, after the limit's correction

    float angular_error = 0.0f;
    float position_error = 0.0f;
    const bool fixed_rotation = (m_invIA + m_invIB == 0.0f);
    const LimitState state = limit_state();

    if (m_enableLimit && state != kInactiveLimit && fixed_rotation == false) {
      const float angle = aB - aA - m_referenceAngle;
      float limit_impulse = 0.0f;
      if (state == kEqualLimits) {
        const float C =
            b2Clamp(angle - m_lowerAngle, -b2_maxAngularCorrection, b2_maxAngularCorrection);
        limit_impulse = -m_axialMass * C;
        angular_error = b2Abs(C);
      } else if (state == kAtLowerLimit) {
        float C = angle - m_lowerAngle;
        angular_error = -C;
        C = b2Clamp(C + b2_angularSlop, -b2_maxAngularCorrection, 0.0f);
        limit_impulse = -m_axialMass * C;
      } else if (state == kAtUpperLimit) {
        float C = angle - m_upperAngle;
        angular_error = C;
        C = b2Clamp(C - b2_angularSlop, 0.0f, b2_maxAngularCorrection);
        limit_impulse = -m_axialMass * C;
      }
      aA -= m_invIA * limit_impulse;
      aB += m_invIB * limit_impulse;
    }

    {
      qA.Set(aA);
      qB.Set(aB);
      const b2Vec2 rA = b2Mul(qA, m_localAnchorA - m_localCenterA);
      const b2Vec2 rB = b2Mul(qB, m_localAnchorB - m_localCenterB);
      const b2Vec2 C = cB + rB - cA - rA;
      position_error = C.Length();
      const float mA = m_invMassA, mB = m_invMassB, iA = m_invIA, iB = m_invIB;
      b2Mat22 K;
      K.ex.x = mA + mB + iA * rA.y * rA.y + iB * rB.y * rB.y;
      K.ex.y = -iA * rA.x * rA.y - iB * rB.x * rB.y;
      K.ey.x = K.ex.y;
      K.ey.y = mA + mB + iA * rA.x * rA.x + iB * rB.x * rB.x;
      const b2Vec2 impulse = -K.Solve(C);
      cA -= mA * impulse;
      aA -= iA * b2Cross(rA, impulse);
      cB += mB * impulse;
      aB += iB * b2Cross(rB, impulse);
    }

    data.positions[m_indexA].c = cA;
    data.positions[m_indexA].a = aA;
    data.positions[m_indexB].c = cB;
    data.positions[m_indexB].a = aB;
    return position_error <= b2_linearSlop && angular_error <= b2_angularSlop;
  }
};

static_assert(sizeof(Box2D23RevoluteJoint) == sizeof(b2RevoluteJoint),
              "the 2.3 solver must fit the storage Box2D allocates for a b2RevoluteJoint");

}  // namespace

b2RevoluteJoint* make_box2d23_revolute_joint(b2World& world, const b2RevoluteJointDef& def) {
  auto* stock = static_cast<b2RevoluteJoint*>(world.CreateJoint(&def));
  b2JointEdge* ea = def.bodyA->GetJointList();
  b2JointEdge* eb = def.bodyB->GetJointList();
  if (ea == nullptr || eb == nullptr || ea->joint != stock || eb->joint != stock ||
      world.GetJointList() != stock)
    throw std::logic_error("make_box2d23_revolute_joint: unexpected Box2D joint lists");
  const Box2D23RevoluteJoint::Links links{stock->GetNext(), *ea, *eb};
  // The stock joint's destructor is trivial in effect (Box2D never runs it either).
  return new (static_cast<void*>(stock)) Box2D23RevoluteJoint(&def, links);
}

bool init_revolute_row23(b2Joint* joint, const b2SolverData& data, RevoluteRow23& row) {
  // The class is final: an exact type test is the dynamic_cast, without its hierarchy walk.
  if (typeid(*joint) != typeid(Box2D23RevoluteJoint)) return false;
  static_cast<Box2D23RevoluteJoint*>(joint)->InitVelocityConstraints(data, row);
  return true;
}

void store_revolute_row23(b2Joint* joint, const RevoluteRow23& row) {
  static_cast<Box2D23RevoluteJoint*>(joint)->store(row);
}

bool solve_revolute_position23(b2Joint* joint, const b2SolverData& data) {
  return static_cast<Box2D23RevoluteJoint*>(joint)->SolvePositionConstraints(data);
}

}  // namespace erts::envs::box2d

// Box2D 2.3's motor setters, interposing Box2D 2.4's for every b2RevoluteJoint in the process
// (see box2d23_revolute_joint.hpp): both bodies are woken on every call with 2.3's
// b2Body::SetAwake(true), which wakes a sleeping body and leaves an awake one's sleep timer
// running. 2.4 wakes only when the value changes, but with a SetAwake that restarts the timer of
// an awake body, so a walker whose torques change every step never falls asleep as in 2.3.
// b2RevoluteJoint is a friend of b2Body.
void b2RevoluteJoint::SetMotorSpeed(float speed) {
  for (b2Body* b : {m_bodyA, m_bodyB}) {
    if (b->m_type != b2_staticBody && (b->m_flags & b2Body::e_awakeFlag) == 0) {
      b->m_flags |= b2Body::e_awakeFlag;
      b->m_sleepTime = 0.0f;
    }
  }
  m_motorSpeed = speed;
}

void b2RevoluteJoint::SetMaxMotorTorque(float torque) {
  for (b2Body* b : {m_bodyA, m_bodyB}) {
    if (b->m_type != b2_staticBody && (b->m_flags & b2Body::e_awakeFlag) == 0) {
      b->m_flags |= b2Body::e_awakeFlag;
      b->m_sleepTime = 0.0f;
    }
  }
  m_maxMotorTorque = torque;
}
