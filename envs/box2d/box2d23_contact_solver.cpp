// Box2D 2.3.10's b2ContactSolver (see box2d23_contact_solver.hpp), from pybox2d 2.3.10
// Box2D/Dynamics/Contacts/b2ContactSolver.cpp.
// The velocity iterations are a chain of dependent float operations; GCC's SLP vectoriser packs
// b2Vec2 component pairs into SSE registers with shuffles and stack round trips that lengthen
// that chain (callgrind counts fewer instructions with it, the steps are 5% slower: measured).
// Without it the same IEEE operations are issued one by one in the same order: bit-identical.
#pragma GCC optimize("no-tree-slp-vectorize")
#include "envs/box2d/box2d23_contact_solver.hpp"

#include "envs/box2d/box2d23_contact_constraint.hpp"

namespace erts::envs::box2d {


namespace {

// Box2D 2.3's b2PositionSolverManifold.
struct PositionSolverManifold {
  void Initialize(const ContactSolver23::Constraint& pc, const b2Transform& xfA, const b2Transform& xfB,
                  int32 index) {
    if (pc.type == b2Manifold::e_circles) {
      b2Vec2 pointA = b2Mul(xfA, pc.localPoint);
      b2Vec2 pointB = b2Mul(xfB, pc.localPoints[0]);
      normal = pointB - pointA;
      normal.Normalize();
      point = 0.5f * (pointA + pointB);
      separation = b2Dot(pointB - pointA, normal) - pc.radiusA - pc.radiusB;
    } else if (pc.type == b2Manifold::e_faceA) {
      normal = b2Mul(xfA.q, pc.localNormal);
      b2Vec2 planePoint = b2Mul(xfA, pc.localPoint);
      b2Vec2 clipPoint = b2Mul(xfB, pc.localPoints[index]);
      separation = b2Dot(clipPoint - planePoint, normal) - pc.radiusA - pc.radiusB;
      point = clipPoint;
    } else {  // e_faceB
      normal = b2Mul(xfB.q, pc.localNormal);
      b2Vec2 planePoint = b2Mul(xfB, pc.localPoint);
      b2Vec2 clipPoint = b2Mul(xfA, pc.localPoints[index]);
      separation = b2Dot(clipPoint - planePoint, normal) - pc.radiusA - pc.radiusB;
      point = clipPoint;
      normal = -normal;  // from A to B
    }
  }
  b2Vec2 normal;
  b2Vec2 point;
  float separation;
};

}  // namespace

ContactSolver23::ContactSolver23(const ContactSolverInput23& in)
    : step_(in.step),
      contacts_(in.contacts),
      count_(in.count),
      positions_(in.positions),
      velocities_(in.velocities),
      allocator_(in.allocator),
      constraints_(static_cast<Constraint*>(allocator_->Allocate(count_ * sizeof(Constraint)))) {
  // Initialize position independent portions of the constraints.
  for (int32 i = 0; i < count_; ++i) {
    b2Contact* contact = contacts_[i];
    const b2Fixture* fixtureA = contact->GetFixtureA();
    const b2Fixture* fixtureB = contact->GetFixtureB();
    const b2Manifold* manifold = contact->GetManifold();
    const int32 pointCount = manifold->pointCount;
    const int32 a = in.indexA[i];
    const int32 b = in.indexB[i];

    Constraint& k = constraints_[i];
    k.friction = contact->GetFriction();
    k.restitution = contact->GetRestitution();
    k.threshold = contact->GetRestitutionThreshold();
    k.tangentSpeed = contact->GetTangentSpeed();
    k.indexA = a;
    k.indexB = b;
    k.velA = &velocities_[a];
    k.velB = &velocities_[b];
    k.invMassA = in.invMass[a];
    k.invMassB = in.invMass[b];
    k.invIA = in.invI[a];
    k.invIB = in.invI[b];
    k.contactIndex = i;
    k.pointCount = pointCount;
    k.K.SetZero();
    k.normalMass.SetZero();

    k.localCenterA = in.localCenter[a];
    k.localCenterB = in.localCenter[b];
    k.localNormal = manifold->localNormal;
    k.localPoint = manifold->localPoint;
    k.positionPointCount = pointCount;
    k.radiusA = fixtureA->GetShape()->m_radius;
    k.radiusB = fixtureB->GetShape()->m_radius;
    k.type = manifold->type;

    for (int32 j = 0; j < pointCount; ++j) {
      const b2ManifoldPoint& cp = manifold->points[j];
      Constraint::Point& p = k.points[j];
      if (step_.warmStarting) {
        p.normalImpulse = step_.dtRatio * cp.normalImpulse;
        p.tangentImpulse = step_.dtRatio * cp.tangentImpulse;
      } else {
        p.normalImpulse = 0.0f;
        p.tangentImpulse = 0.0f;
      }
      p.rA.SetZero();
      p.rB.SetZero();
      p.normalMass = 0.0f;
      p.tangentMass = 0.0f;
      p.velocityBias = 0.0f;
      k.localPoints[j] = cp.localPoint;
    }
  }
}

ContactSolver23::~ContactSolver23() { allocator_->Free(constraints_); }

void ContactSolver23::InitializeVelocityConstraints() {
  for (int32 i = 0; i < count_; ++i) {
    Constraint& vc = constraints_[i];
    const float radiusA = vc.radiusA;
    const float radiusB = vc.radiusB;
    const int32 indexA = vc.indexA;
    const int32 indexB = vc.indexB;
    const float mA = vc.invMassA;
    const float mB = vc.invMassB;
    const float iA = vc.invIA;
    const float iB = vc.invIB;
    const b2Vec2 localCenterA = vc.localCenterA;
    const b2Vec2 localCenterB = vc.localCenterB;

    const b2Vec2 cA = positions_[indexA].c;
    const float aA = positions_[indexA].a;
    const b2Vec2 vA = velocities_[indexA].v;
    const float wA = velocities_[indexA].w;
    const b2Vec2 cB = positions_[indexB].c;
    const float aB = positions_[indexB].a;
    const b2Vec2 vB = velocities_[indexB].v;
    const float wB = velocities_[indexB].w;

    b2Transform xfA, xfB;
    xfA.q.Set(aA);
    xfB.q.Set(aB);
    xfA.p = cA - b2Mul(xfA.q, localCenterA);
    xfB.p = cB - b2Mul(xfB.q, localCenterB);

    b2WorldManifold worldManifold;
    worldManifold.Initialize(contacts_[vc.contactIndex]->GetManifold(), xfA, radiusA, xfB, radiusB);

    vc.normal = worldManifold.normal;

    const int32 pointCount = vc.pointCount;
    for (int32 j = 0; j < pointCount; ++j) {
      Constraint::Point& vcp = vc.points[j];
      vcp.rA = worldManifold.points[j] - cA;
      vcp.rB = worldManifold.points[j] - cB;

      const float rnA = b2Cross(vcp.rA, vc.normal);
      const float rnB = b2Cross(vcp.rB, vc.normal);
      const float kNormal = mA + mB + iA * rnA * rnA + iB * rnB * rnB;
      vcp.normalMass = kNormal > 0.0f ? 1.0f / kNormal : 0.0f;

      const b2Vec2 tangent = b2Cross(vc.normal, 1.0f);
      const float rtA = b2Cross(vcp.rA, tangent);
      const float rtB = b2Cross(vcp.rB, tangent);
      const float kTangent = mA + mB + iA * rtA * rtA + iB * rtB * rtB;
      vcp.tangentMass = kTangent > 0.0f ? 1.0f / kTangent : 0.0f;

      // Velocity bias for restitution. 2.3's threshold is b2_velocityThreshold (1 m/s), 2.4's
      // the contact's (its fixtures' restitutionThreshold, by default the same 1 m/s).
      vcp.velocityBias = 0.0f;
      const float vRel =
          b2Dot(vc.normal, vB + b2Cross(wB, vcp.rB) - vA - b2Cross(wA, vcp.rA));
      if (vRel < -vc.threshold) vcp.velocityBias = -vc.restitution * vRel;
    }

    // Two points: prepare the block solver.
    if (vc.pointCount == 2) {
      const Constraint::Point& vcp1 = vc.points[0];
      const Constraint::Point& vcp2 = vc.points[1];
      const float rn1A = b2Cross(vcp1.rA, vc.normal);
      const float rn1B = b2Cross(vcp1.rB, vc.normal);
      const float rn2A = b2Cross(vcp2.rA, vc.normal);
      const float rn2B = b2Cross(vcp2.rB, vc.normal);

      const float k11 = mA + mB + iA * rn1A * rn1A + iB * rn1B * rn1B;
      const float k22 = mA + mB + iA * rn2A * rn2A + iB * rn2B * rn2B;
      const float k12 = mA + mB + iA * rn1A * rn2A + iB * rn1B * rn2B;

      const float k_maxConditionNumber = 1000.0f;
      if (k11 * k11 < k_maxConditionNumber * (k11 * k22 - k12 * k12)) {
        vc.K.ex.Set(k11, k12);
        vc.K.ey.Set(k12, k22);
        vc.normalMass = vc.K.GetInverse();
      } else {
        vc.pointCount = 1;  // redundant constraints: use one
      }
    }
  }
}

void ContactSolver23::WarmStart() {
  for (int32 i = 0; i < count_; ++i) {
    const Constraint& vc = constraints_[i];
    const int32 indexA = vc.indexA;
    const int32 indexB = vc.indexB;
    const float mA = vc.invMassA;
    const float iA = vc.invIA;
    const float mB = vc.invMassB;
    const float iB = vc.invIB;
    const int32 pointCount = vc.pointCount;

    b2Vec2 vA = velocities_[indexA].v;
    float wA = velocities_[indexA].w;
    b2Vec2 vB = velocities_[indexB].v;
    float wB = velocities_[indexB].w;

    const b2Vec2 normal = vc.normal;
    const b2Vec2 tangent = b2Cross(normal, 1.0f);

    for (int32 j = 0; j < pointCount; ++j) {
      const Constraint::Point& vcp = vc.points[j];
      const b2Vec2 P = vcp.normalImpulse * normal + vcp.tangentImpulse * tangent;
      wA -= iA * b2Cross(vcp.rA, P);
      vA -= mA * P;
      wB += iB * b2Cross(vcp.rB, P);
      vB += mB * P;
    }

    velocities_[indexA].v = vA;
    velocities_[indexA].w = wA;
    velocities_[indexB].v = vB;
    velocities_[indexB].w = wB;
  }
}

void ContactSolver23::SolveVelocityConstraints() {
  for (int32 i = 0; i < count_; ++i) {
    Constraint& vc = constraints_[i];
    b2Velocity* const velA = vc.velA;
    b2Velocity* const velB = vc.velB;
    const float mA = vc.invMassA;
    const float iA = vc.invIA;
    const float mB = vc.invMassB;
    const float iB = vc.invIB;
    const int32 pointCount = vc.pointCount;

    b2Vec2 vA = velA->v;
    float wA = velA->w;
    b2Vec2 vB = velB->v;
    float wB = velB->w;

    const b2Vec2 normal = vc.normal;
    const b2Vec2 tangent = b2Cross(normal, 1.0f);
    const float friction = vc.friction;

    // Tangent constraints first: non-penetration matters more than friction.
    for (int32 j = 0; j < pointCount; ++j) {
      Constraint::Point& vcp = vc.points[j];
      const b2Vec2 dv = vB + b2Cross(wB, vcp.rB) - vA - b2Cross(wA, vcp.rA);
      const float vt = b2Dot(dv, tangent) - vc.tangentSpeed;
      float lambda = vcp.tangentMass * (-vt);
      const float maxFriction = friction * vcp.normalImpulse;
      const float newImpulse = b2Clamp(vcp.tangentImpulse + lambda, -maxFriction, maxFriction);
      lambda = newImpulse - vcp.tangentImpulse;
      vcp.tangentImpulse = newImpulse;
      const b2Vec2 P = lambda * tangent;
      vA -= mA * P;
      wA -= iA * b2Cross(vcp.rA, P);
      vB += mB * P;
      wB += iB * b2Cross(vcp.rB, P);
    }

    if (vc.pointCount == 1) {
      Constraint::Point& vcp = vc.points[0];
      const b2Vec2 dv = vB + b2Cross(wB, vcp.rB) - vA - b2Cross(wA, vcp.rA);
      const float vn = b2Dot(dv, normal);
      float lambda = -vcp.normalMass * (vn - vcp.velocityBias);
      const float newImpulse = b2Max(vcp.normalImpulse + lambda, 0.0f);
      lambda = newImpulse - vcp.normalImpulse;
      vcp.normalImpulse = newImpulse;
      const b2Vec2 P = lambda * normal;
      vA -= mA * P;
      wA -= iA * b2Cross(vcp.rA, P);
      vB += mB * P;
      wB += iB * b2Cross(vcp.rB, P);
    } else {
      // Block solver (Box2D's "total enumeration" of the 2-point LCP), on the accumulated
      // impulse a: x = a + d, vn = A x + b', b' = b - A a.
      Constraint::Point& cp1 = vc.points[0];
      Constraint::Point& cp2 = vc.points[1];
      const b2Vec2 a(cp1.normalImpulse, cp2.normalImpulse);

      const b2Vec2 dv1 = vB + b2Cross(wB, cp1.rB) - vA - b2Cross(wA, cp1.rA);
      const b2Vec2 dv2 = vB + b2Cross(wB, cp2.rB) - vA - b2Cross(wA, cp2.rA);
      const float vn1 = b2Dot(dv1, normal);
      const float vn2 = b2Dot(dv2, normal);

      b2Vec2 b;
      b.x = vn1 - cp1.velocityBias;
      b.y = vn2 - cp2.velocityBias;
      b -= b2Mul(vc.K, a);

      // Applies the incremental impulse x - a and accumulates x.
      auto apply = [&](const b2Vec2& x) {
        const b2Vec2 d = x - a;
        const b2Vec2 P1 = d.x * normal;
        const b2Vec2 P2 = d.y * normal;
        vA -= mA * (P1 + P2);
        wA -= iA * (b2Cross(cp1.rA, P1) + b2Cross(cp2.rA, P2));
        vB += mB * (P1 + P2);
        wB += iB * (b2Cross(cp1.rB, P1) + b2Cross(cp2.rB, P2));
        cp1.normalImpulse = x.x;
        cp2.normalImpulse = x.y;
      };

      // The first of the four cases whose solution is feasible (x >= 0, vn >= 0).
      // Case 1: vn = 0, x = -inv(A) b'.
      const b2Vec2 x1 = -b2Mul(vc.normalMass, b);
      // Case 2: vn1 = 0 and x2 = 0. Case 3: vn2 = 0 and x1 = 0. Case 4: x1 = 0 and x2 = 0.
      const b2Vec2 x2(-cp1.normalMass * b.x, 0.0f);
      const b2Vec2 x3(0.0f, -cp2.normalMass * b.y);
      if (x1.x >= 0.0f && x1.y >= 0.0f)
        apply(x1);
      else if (x2.x >= 0.0f && vc.K.ex.y * x2.x + b.y >= 0.0f)
        apply(x2);
      else if (x3.y >= 0.0f && vc.K.ey.x * x3.y + b.x >= 0.0f)
        apply(x3);
      else if (b.x >= 0.0f && b.y >= 0.0f)
        apply(b2Vec2(0.0f, 0.0f));
      // Otherwise no solution: give up (as Box2D does).
    }

    velA->v = vA;
    velA->w = wA;
    velB->v = vB;
    velB->w = wB;
  }
}

void ContactSolver23::StoreImpulses() {
  for (int32 i = 0; i < count_; ++i) {
    const Constraint& vc = constraints_[i];
    b2Manifold* manifold = contacts_[vc.contactIndex]->GetManifold();
    for (int32 j = 0; j < vc.pointCount; ++j) {
      manifold->points[j].normalImpulse = vc.points[j].normalImpulse;
      manifold->points[j].tangentImpulse = vc.points[j].tangentImpulse;
    }
  }
}

// Sequential position solver (2.3's SolvePositionConstraints and SolveTOIPositionConstraints,
// which differ only in the Baumgarte factor, which bodies move and the success threshold).
// `moves(index)` says whether a body takes part; the others keep inverse mass 0. Returns the
// smallest separation seen.
template <class Moves>
float ContactSolver23::solve_positions(float baumgarte, Moves moves) {
  float minSeparation = 0.0f;
  for (int32 i = 0; i < count_; ++i) {
    const Constraint& pc = constraints_[i];
    const int32 indexA = pc.indexA;
    const int32 indexB = pc.indexB;
    const b2Vec2 localCenterA = pc.localCenterA;
    const b2Vec2 localCenterB = pc.localCenterB;
    const int32 pointCount = pc.positionPointCount;
    const bool movesA = moves(indexA), movesB = moves(indexB);
    const float mA = movesA ? pc.invMassA : 0.0f;
    const float iA = movesA ? pc.invIA : 0.0f;
    const float mB = movesB ? pc.invMassB : 0.0f;
    const float iB = movesB ? pc.invIB : 0.0f;

    b2Vec2 cA = positions_[indexA].c;
    float aA = positions_[indexA].a;
    b2Vec2 cB = positions_[indexB].c;
    float aB = positions_[indexB].a;

    for (int32 j = 0; j < pointCount; ++j) {
      b2Transform xfA, xfB;
      xfA.q.Set(aA);
      xfB.q.Set(aB);
      xfA.p = cA - b2Mul(xfA.q, localCenterA);
      xfB.p = cB - b2Mul(xfB.q, localCenterB);

      PositionSolverManifold psm;
      psm.Initialize(pc, xfA, xfB, j);
      const b2Vec2 normal = psm.normal;
      const b2Vec2 point = psm.point;
      const float separation = psm.separation;

      const b2Vec2 rA = point - cA;
      const b2Vec2 rB = point - cB;

      // Track max constraint error.
      minSeparation = b2Min(minSeparation, separation);

      // Prevent large corrections and allow slop.
      const float C =
          b2Clamp(baumgarte * (separation + b2_linearSlop), -b2_maxLinearCorrection, 0.0f);

      // Compute the effective mass.
      const float rnA = b2Cross(rA, normal);
      const float rnB = b2Cross(rB, normal);
      const float K = mA + mB + iA * rnA * rnA + iB * rnB * rnB;

      // Compute normal impulse
      const float impulse = K > 0.0f ? -C / K : 0.0f;
      const b2Vec2 P = impulse * normal;

      cA -= mA * P;
      aA -= iA * b2Cross(rA, P);
      cB += mB * P;
      aB += iB * b2Cross(rB, P);
    }

    positions_[indexA].c = cA;
    positions_[indexA].a = aA;
    positions_[indexB].c = cB;
    positions_[indexB].a = aB;
  }
  return minSeparation;
}

bool ContactSolver23::SolvePositionConstraints() {
  // We can't expect minSeparation >= -b2_linearSlop because we don't push the separation above
  // -b2_linearSlop.
  return solve_positions(b2_baumgarte, [](int32) { return true; }) >= -3.0f * b2_linearSlop;
}

// TOI sub-steps: only the two TOI bodies move.
bool ContactSolver23::SolveTOIPositionConstraints(int32 toiIndexA, int32 toiIndexB) {
  const auto toi_body = [=](int32 index) { return index == toiIndexA || index == toiIndexB; };
  return solve_positions(b2_toiBaumgarte, toi_body) >= -1.5f * b2_linearSlop;
}

void ContactSolver23::Report(b2ContactListener* listener) const {
  if (listener == nullptr) return;
  for (int32 i = 0; i < count_; ++i) {
    const Constraint& vc = constraints_[i];
    b2ContactImpulse impulse;
    impulse.count = vc.pointCount;
    for (int32 j = 0; j < vc.pointCount; ++j) {
      impulse.normalImpulses[j] = vc.points[j].normalImpulse;
      impulse.tangentImpulses[j] = vc.points[j].tangentImpulse;
    }
    listener->PostSolve(contacts_[i], &impulse);
  }
}

}  // namespace erts::envs::box2d
