// Box2D 2.3's contact solver (b2ContactSolver), for erts's ports of b2World::Solve and
// b2World::SolveTOI (box2d23_island.cpp, box2d23_toi.cpp). Internal to envs/box2d.
//
// libbox2d.so does not export b2ContactSolver, so the interposed solvers need their own. Box2D
// 2.4's solver is 2.3's with two additions that change nothing at their defaults (the per-contact
// restitution threshold, 1 m/s as 2.3's b2_velocityThreshold, kept here; g_blockSolve, true);
// this is pybox2d 2.3.10 Box2D/Dynamics/Contacts/b2ContactSolver.cpp operation for operation, on
// plain island data, so it needs no access to Box2D's private members: the caller passes the
// island indices and inverse masses b2ContactSolver reads from b2Body.
#pragma once
#include <box2d/box2d.h>

namespace erts::envs::box2d {

// What b2ContactSolverDef and the bodies give the solver, per island body and per contact.
struct ContactSolverInput23 {
  b2TimeStep step;
  b2Contact* const* contacts;
  int32 count;
  const int32* indexA;  // per contact: island index of fixture A's body
  const int32* indexB;
  const float* invMass;  // per island body: b2Body::m_invMass, m_invI, m_sweep.localCenter
  const float* invI;
  const b2Vec2* localCenter;
  b2Position* positions;
  b2Velocity* velocities;
  b2StackAllocator* allocator;
};

class ContactSolver23 {
 public:
  // b2ContactSolver::b2ContactSolver: the position-independent parts of the constraints, with
  // the warm-start impulses (step.dtRatio times the manifold's) when step.warmStarting.
  explicit ContactSolver23(const ContactSolverInput23& in);
  ~ContactSolver23();
  ContactSolver23(const ContactSolver23&) = delete;
  ContactSolver23& operator=(const ContactSolver23&) = delete;

  void InitializeVelocityConstraints();
  void WarmStart();
  void SolveVelocityConstraints();
  void StoreImpulses();
  bool SolvePositionConstraints();
  bool SolveTOIPositionConstraints(int32 toiIndexA, int32 toiIndexB);

  // b2Island::Report: PostSolve with each contact's accumulated impulses.
  void Report(b2ContactListener* listener) const;

  struct Constraint;  // b2ContactVelocityConstraint and b2ContactPositionConstraint in one

 private:
  friend class ContactLanes23;
  // Both position solvers: see the .cpp.
  template <class Moves>
  float solve_positions(float baumgarte, Moves moves);
  b2TimeStep step_;
  b2Contact* const* contacts_;
  int32 count_;
  b2Position* positions_;
  b2Velocity* velocities_;
  b2StackAllocator* allocator_;
  Constraint* constraints_;
};

// The velocity iterations of up to 8 contact solvers in the lanes of one AVX2 vector, solver
// k's constraints in lane k (box2d23_lockstep.hpp says why): iterate() does what
// SolveVelocityConstraints() of each solver in turn does, with each lane's bits (every branch a
// select of lane results computed in the scalar order). Made once per step: the constraints'
// parts that the iterations do not change go into lanes once; finish() writes the accumulated
// impulses back to the solvers' constraints. Needs AVX2 (revolute_lanes23_supported()); the
// solvers must not be used between construction and finish().
class ContactLanes23 {
 public:
  static constexpr int kLanes = 8;
  ContactLanes23(ContactSolver23* const* solvers, int n);
  void iterate();
  void finish();

  struct Slot;  // one constraint index, every lane (box2d23_contact_lanes.cpp)

 private:
  ContactSolver23* const* solvers_;
  int n_;
  int slots_ = 0;
};

// b2Island's position integration of one body over h, with 2.3's clamps of large velocities
// (b2_maxTranslation, b2_maxRotation per step), shared by Solve and SolveTOI. Writes the clamped
// velocity back.
inline void integrate_position23(float h, b2Position& p, b2Velocity& vel) {
  b2Vec2& c = p.c;
  float& a = p.a;
  b2Vec2& v = vel.v;
  float& w = vel.w;
  // Check for large velocities.
  const b2Vec2 translation = h * v;
  if (b2Dot(translation, translation) > b2_maxTranslationSquared) {
    const float ratio = b2_maxTranslation / translation.Length();
    v *= ratio;
  }
  const float rotation = h * w;
  if (rotation * rotation > b2_maxRotationSquared) {
    const float ratio = b2_maxRotation / b2Abs(rotation);
    w *= ratio;
  }
  // Integrate.
  c += h * v;
  a += h * w;
}

}  // namespace erts::envs::box2d
