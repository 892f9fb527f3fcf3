// Box2D 2.3.10's b2World::Solve with its b2Island::Solve, interposing Box2D 2.4's (see
// box2d23_island.hpp). Sources followed: pybox2d 2.3.10 Box2D/Dynamics/b2World.cpp (Solve),
// b2Island.cpp (the constructor's arrays, Solve, Report) and b2Body.h (SetAwake); the contact
// solver is box2d23_contact_solver's. 2.3 times the island's phases and the broad phase into
// b2World::GetProfile(); erts reads none of those times, so this port does not take them (they
// stay 0, as box2d23_step.hpp says of the step's other phases).
// The velocity iterations are a chain of dependent float operations; GCC's SLP vectoriser packs
// b2Vec2 component pairs into SSE registers with shuffles and stack round trips that lengthen
// that chain (callgrind counts fewer instructions with it, the steps are 5% slower: measured).
// Without it the same IEEE operations are issued one by one in the same order: bit-identical.
// A world stepped in lockstep (box2d23_lockstep.hpp) stops at its first island's velocity
// iterations and resumes after them: Solve's state lives in a SolveFrame23
// (box2d23_island_frame.hpp), its own or the lockstep record's.
#pragma GCC optimize("no-tree-slp-vectorize")
#include "envs/box2d/box2d23_island.hpp"

#include <box2d/box2d.h>

#include <atomic>

#include "envs/box2d/box2d23_contact_solver.hpp"
#include "envs/box2d/box2d23_island_frame.hpp"
#include "envs/box2d/box2d23_revolute_joint.hpp"

namespace erts::envs::box2d {

namespace {
std::atomic<std::uint64_t> g_solve_calls{0};
}  // namespace

std::uint64_t box2d23_solve_calls() { return g_solve_calls.load(std::memory_order_relaxed); }

}  // namespace erts::envs::box2d

void b2World::Solve(const b2TimeStep& step) {
  using erts::envs::box2d::ContactSolver23;
  using erts::envs::box2d::integrate_position23;
  using erts::envs::box2d::JointRow23;
  erts::envs::box2d::WorldLockstep23* const lock = erts::envs::box2d::lockstep_of(this);
  const bool resuming = lock != nullptr && lock->pending;
  if (!resuming) erts::envs::box2d::g_solve_calls.fetch_add(1, std::memory_order_relaxed);
  erts::envs::box2d::SolveFrame23 own;
  erts::envs::box2d::SolveFrame23& f = lock != nullptr ? lock->frame : own;

  // b2Body::SetAwake(true) of 2.3: wakes a sleeping body, leaves an awake one's sleep timer. A
  // 2.4 static body is never awake and stays so, as 2.4 keeps it.
  auto set_awake = [](b2Body* b) {
    if (b->m_type == b2_staticBody) return;
    if ((b->m_flags & b2Body::e_awakeFlag) == 0) {
      b->m_flags |= b2Body::e_awakeFlag;
      b->m_sleepTime = 0.0f;
    }
  };
  b2StackAllocator& allocator = m_stackAllocator;
  b2ContactListener* const listener = m_contactManager.m_contactListener;

  // b2Island::Solve of 2.3, in three parts: up to the velocity iterations, the iterations, the
  // rest.
  auto init_island = [&] {
    const float h = step.dt;
    // Integrate velocities and apply damping. Initialize the body state.
    for (int32 i = 0; i < f.bodyCount; ++i) {
      b2Body* b = f.islandBodies[i];
      const b2Vec2 c = b->m_sweep.c;
      const float a = b->m_sweep.a;
      b2Vec2 v = b->m_linearVelocity;
      float w = b->m_angularVelocity;

      // Store positions for continuous collision.
      b->m_sweep.c0 = b->m_sweep.c;
      b->m_sweep.a0 = b->m_sweep.a;

      if (b->m_type == b2_dynamicBody) {
        // Integrate velocities (2.4: v += h * invMass * (gravityScale * mass * gravity + force)).
        v += h * (b->m_gravityScale * m_gravity + b->m_invMass * b->m_force);
        w += h * b->m_invI * b->m_torque;
        // Apply damping, 2.3's Taylor expansion v2 = (1 - c dt) v1 (2.4: Pade, v1 / (1 + c dt)).
        v *= b2Clamp(1.0f - h * b->m_linearDamping, 0.0f, 1.0f);
        w *= b2Clamp(1.0f - h * b->m_angularDamping, 0.0f, 1.0f);
      }

      f.positions[i].c = c;
      f.positions[i].a = a;
      f.velocities[i].v = v;
      f.velocities[i].w = w;
      f.invMass[i] = b->m_invMass;
      f.invI[i] = b->m_invI;
      f.localCenter[i] = b->m_sweep.localCenter;
    }
    for (int32 i = 0; i < f.contactCount; ++i) {
      f.indexA[i] = f.islandContacts[i]->m_fixtureA->m_body->m_islandIndex;
      f.indexB[i] = f.islandContacts[i]->m_fixtureB->m_body->m_islandIndex;
    }

    // Solver data
    f.solverData.step = step;
    f.solverData.positions = f.positions;
    f.solverData.velocities = f.velocities;

    // Initialize velocity constraints.
    f.contacts.emplace(erts::envs::box2d::ContactSolverInput23{
        step, f.islandContacts, f.contactCount, f.indexA, f.indexB, f.invMass, f.invI,
        f.localCenter, f.positions, f.velocities, &allocator});
    f.contacts->InitializeVelocityConstraints();
    if (step.warmStarting) f.contacts->WarmStart();
    for (int32 i = 0; i < f.jointCount; ++i) {
      JointRow23& r = f.jointRows[i];
      r.generic = !erts::envs::box2d::init_revolute_row23(f.islandJoints[i], f.solverData, r.row);
      if (r.generic) f.islandJoints[i]->InitVelocityConstraints(f.solverData);
    }
  };

  // Solve velocity constraints
  auto velocity_iterations = [&] {
    for (int32 i = 0; i < step.velocityIterations; ++i) {
      for (int32 j = 0; j < f.jointCount; ++j) {
        if (f.jointRows[j].generic)
          f.islandJoints[j]->SolveVelocityConstraints(f.solverData);
        else
          erts::envs::box2d::solve_revolute_row23(f.jointRows[j].row);
      }
      f.contacts->SolveVelocityConstraints();
    }
  };

  auto finish_island = [&] {
    const float h = step.dt;
    for (int32 j = 0; j < f.jointCount; ++j)
      if (!f.jointRows[j].generic)
        erts::envs::box2d::store_revolute_row23(f.islandJoints[j], f.jointRows[j].row);

    // Store impulses for warm starting
    f.contacts->StoreImpulses();

    // Integrate positions
    for (int32 i = 0; i < f.bodyCount; ++i) integrate_position23(h, f.positions[i], f.velocities[i]);

    // Solve position constraints
    bool positionSolved = false;
    for (int32 i = 0; i < step.positionIterations; ++i) {
      const bool contactsOkay = f.contacts->SolvePositionConstraints();
      bool jointsOkay = true;
      for (int32 j = 0; j < f.jointCount; ++j) {
        const bool jointOkay =
            f.jointRows[j].generic
                ? f.islandJoints[j]->SolvePositionConstraints(f.solverData)
                : erts::envs::box2d::solve_revolute_position23(f.islandJoints[j], f.solverData);
        jointsOkay = jointsOkay && jointOkay;
      }
      if (contactsOkay && jointsOkay) {
        // Exit early if the position errors are small.
        positionSolved = true;
        break;
      }
    }

    // Copy state buffers back to the bodies
    for (int32 i = 0; i < f.bodyCount; ++i) {
      b2Body* body = f.islandBodies[i];
      body->m_sweep.c = f.positions[i].c;
      body->m_sweep.a = f.positions[i].a;
      body->m_linearVelocity = f.velocities[i].v;
      body->m_angularVelocity = f.velocities[i].w;
      body->SynchronizeTransform();
    }

    f.contacts->Report(listener);

    if (m_allowSleep) {
      float minSleepTime = b2_maxFloat;
      const float linTolSqr = b2_linearSleepTolerance * b2_linearSleepTolerance;
      const float angTolSqr = b2_angularSleepTolerance * b2_angularSleepTolerance;
      for (int32 i = 0; i < f.bodyCount; ++i) {
        b2Body* b = f.islandBodies[i];
        if (b->GetType() == b2_staticBody) continue;
        if ((b->m_flags & b2Body::e_autoSleepFlag) == 0 ||
            b->m_angularVelocity * b->m_angularVelocity > angTolSqr ||
            b2Dot(b->m_linearVelocity, b->m_linearVelocity) > linTolSqr) {
          b->m_sleepTime = 0.0f;
          minSleepTime = 0.0f;
        } else {
          b->m_sleepTime += h;
          minSleepTime = b2Min(minSleepTime, b->m_sleepTime);
        }
      }
      if (minSleepTime >= b2_timeToSleep && positionSolved) {
        for (int32 i = 0; i < f.bodyCount; ++i) f.islandBodies[i]->SetAwake(false);
      }
    }
    f.contacts.reset();  // frees its constraints from the stack allocator

    // Post solve cleanup.
    for (int32 i = 0; i < f.bodyCount; ++i) {
      // Allow static bodies to participate in other islands.
      b2Body* b = f.islandBodies[i];
      if (b->GetType() == b2_staticBody) b->m_flags &= ~b2Body::e_islandFlag;
    }
  };

  // Build the island of `seed` by a depth first search (DFS) on the constraint graph.
  auto build_island = [&](b2Body* seed) {
    f.bodyCount = 0;
    f.contactCount = 0;
    f.jointCount = 0;
    int32 stackCount = 0;
    f.stack[stackCount++] = seed;
    seed->m_flags |= b2Body::e_islandFlag;

    while (stackCount > 0) {
      // Grab the next body off the stack and add it to the island.
      b2Body* b = f.stack[--stackCount];
      b->m_islandIndex = f.bodyCount;
      f.islandBodies[f.bodyCount++] = b;

      // Make sure the body is awake.
      set_awake(b);

      // To keep islands as small as possible, we don't propagate islands across static bodies.
      if (b->GetType() == b2_staticBody) continue;

      // Search all contacts connected to this body.
      for (b2ContactEdge* ce = b->m_contactList; ce; ce = ce->next) {
        b2Contact* contact = ce->contact;
        // Has this contact already been added to an island?
        if (contact->m_flags & b2Contact::e_islandFlag) continue;
        // Is this contact solid and touching?
        if (contact->IsEnabled() == false || contact->IsTouching() == false) continue;
        // Skip sensors.
        if (contact->m_fixtureA->m_isSensor || contact->m_fixtureB->m_isSensor) continue;

        f.islandContacts[f.contactCount++] = contact;
        contact->m_flags |= b2Contact::e_islandFlag;

        b2Body* other = ce->other;
        // Was the other body already added to this island?
        if (other->m_flags & b2Body::e_islandFlag) continue;
        f.stack[stackCount++] = other;
        other->m_flags |= b2Body::e_islandFlag;
      }

      // Search all joints connect to this body.
      for (b2JointEdge* je = b->m_jointList; je; je = je->next) {
        if (je->joint->m_islandFlag == true) continue;
        b2Body* other = je->other;
        // Don't simulate joints connected to disabled bodies.
        if (other->IsEnabled() == false) continue;

        f.islandJoints[f.jointCount++] = je->joint;
        je->joint->m_islandFlag = true;

        if (other->m_flags & b2Body::e_islandFlag) continue;
        f.stack[stackCount++] = other;
        other->m_flags |= b2Body::e_islandFlag;
      }
    }
  };

  if (resuming) {
    // The stopped island's velocity iterations: the driver's (in lanes) or its own now; then
    // finish it and go on from its seed.
    lock->pending = false;
    if (!lock->iterated) velocity_iterations();
    finish_island();
    f.seed = f.seed->m_next;
  } else {
    // The island, sized for the worst case (b2Island's constructor), and the solver's copies of
    // the bodies' masses and the contacts' island indices.
    const int32 bodyCapacity = m_bodyCount;
    const int32 contactCapacity = m_contactManager.m_contactCount;
    const int32 jointCapacity = m_jointCount;
    f.islandBodies = static_cast<b2Body**>(allocator.Allocate(bodyCapacity * sizeof(b2Body*)));
    f.islandContacts =
        static_cast<b2Contact**>(allocator.Allocate(contactCapacity * sizeof(b2Contact*)));
    f.islandJoints = static_cast<b2Joint**>(allocator.Allocate(jointCapacity * sizeof(b2Joint*)));
    f.velocities = static_cast<b2Velocity*>(allocator.Allocate(bodyCapacity * sizeof(b2Velocity)));
    f.positions = static_cast<b2Position*>(allocator.Allocate(bodyCapacity * sizeof(b2Position)));
    f.invMass = static_cast<float*>(allocator.Allocate(bodyCapacity * sizeof(float)));
    f.invI = static_cast<float*>(allocator.Allocate(bodyCapacity * sizeof(float)));
    f.localCenter = static_cast<b2Vec2*>(allocator.Allocate(bodyCapacity * sizeof(b2Vec2)));
    f.indexA = static_cast<int32*>(allocator.Allocate(contactCapacity * sizeof(int32)));
    f.indexB = static_cast<int32*>(allocator.Allocate(contactCapacity * sizeof(int32)));
    f.jointRows = static_cast<JointRow23*>(allocator.Allocate(jointCapacity * sizeof(JointRow23)));

    // Clear all the island flags.
    for (b2Body* b = m_bodyList; b; b = b->m_next) b->m_flags &= ~b2Body::e_islandFlag;
    for (b2Contact* c = m_contactManager.m_contactList; c; c = c->m_next)
      c->m_flags &= ~b2Contact::e_islandFlag;
    for (b2Joint* j = m_jointList; j; j = j->m_next) j->m_islandFlag = false;

    const int32 stackSize = m_bodyCount;
    f.stack = static_cast<b2Body**>(allocator.Allocate(stackSize * sizeof(b2Body*)));
    f.seed = m_bodyList;
  }

  // Build and simulate all awake islands.
  for (; f.seed; f.seed = f.seed->m_next) {
    b2Body* seed = f.seed;
    if (seed->m_flags & b2Body::e_islandFlag) continue;
    if (seed->IsAwake() == false || seed->IsEnabled() == false) continue;
    // The seed can be dynamic or kinematic.
    if (seed->GetType() == b2_staticBody) continue;

    build_island(seed);
    init_island();
    if (lock != nullptr && lock->may_stop) {
      lock->may_stop = false;  // the first island only
      bool rows_only = true;
      for (int32 j = 0; j < f.jointCount; ++j) rows_only = rows_only && !f.jointRows[j].generic;
      if (rows_only) {
        lock->pending = true;  // b2World::Step returns; the driver iterates; Step resumes here
        return;
      }
    }
    velocity_iterations();
    finish_island();
  }

  // The stack allocator frees in reverse order of allocation.
  for (void* p : {static_cast<void*>(f.stack), static_cast<void*>(f.jointRows),
                  static_cast<void*>(f.indexB), static_cast<void*>(f.indexA),
                  static_cast<void*>(f.localCenter), static_cast<void*>(f.invI),
                  static_cast<void*>(f.invMass), static_cast<void*>(f.positions),
                  static_cast<void*>(f.velocities), static_cast<void*>(f.islandJoints),
                  static_cast<void*>(f.islandContacts), static_cast<void*>(f.islandBodies)})
    allocator.Free(p);

  // Synchronize fixtures, check for out of range bodies.
  for (b2Body* b = m_bodyList; b; b = b->GetNext()) {
    // If a body was not in an island then it did not move.
    if ((b->m_flags & b2Body::e_islandFlag) == 0) continue;
    if (b->GetType() == b2_staticBody) continue;
    // Update fixtures (for broad-phase).
    b->SynchronizeFixtures();
  }
  // Look for new contacts.
  m_contactManager.FindNewContacts();
}
