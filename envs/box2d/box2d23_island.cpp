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
#pragma GCC optimize("no-tree-slp-vectorize")
#include "envs/box2d/box2d23_island.hpp"

#include <box2d/box2d.h>

#include <atomic>

#include "envs/box2d/box2d23_contact_solver.hpp"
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
  erts::envs::box2d::g_solve_calls.fetch_add(1, std::memory_order_relaxed);

  // b2Body::SetAwake(true) of 2.3: wakes a sleeping body, leaves an awake one's sleep timer. A
  // 2.4 static body is never awake and stays so, as 2.4 keeps it.
  auto set_awake = [](b2Body* b) {
    if (b->m_type == b2_staticBody) return;
    if ((b->m_flags & b2Body::e_awakeFlag) == 0) {
      b->m_flags |= b2Body::e_awakeFlag;
      b->m_sleepTime = 0.0f;
    }
  };

  // The island, sized for the worst case (b2Island's constructor).
  const int32 bodyCapacity = m_bodyCount;
  const int32 contactCapacity = m_contactManager.m_contactCount;
  const int32 jointCapacity = m_jointCount;
  b2StackAllocator& allocator = m_stackAllocator;
  auto** islandBodies = static_cast<b2Body**>(allocator.Allocate(bodyCapacity * sizeof(b2Body*)));
  auto** islandContacts =
      static_cast<b2Contact**>(allocator.Allocate(contactCapacity * sizeof(b2Contact*)));
  auto** islandJoints = static_cast<b2Joint**>(allocator.Allocate(jointCapacity * sizeof(b2Joint*)));
  auto* velocities = static_cast<b2Velocity*>(allocator.Allocate(bodyCapacity * sizeof(b2Velocity)));
  auto* positions = static_cast<b2Position*>(allocator.Allocate(bodyCapacity * sizeof(b2Position)));
  // The solver's copies of the bodies' masses and the contacts' island indices.
  auto* invMass = static_cast<float*>(allocator.Allocate(bodyCapacity * sizeof(float)));
  auto* invI = static_cast<float*>(allocator.Allocate(bodyCapacity * sizeof(float)));
  auto* localCenter = static_cast<b2Vec2*>(allocator.Allocate(bodyCapacity * sizeof(b2Vec2)));
  auto* indexA = static_cast<int32*>(allocator.Allocate(contactCapacity * sizeof(int32)));
  auto* indexB = static_cast<int32*>(allocator.Allocate(contactCapacity * sizeof(int32)));
  // The joints' velocity constraints: erts's 2.3 revolute joints as rows solved inline
  // (box2d23_revolute_joint.hpp), any other joint through its virtual functions.
  struct JointRow {
    erts::envs::box2d::RevoluteRow23 row;
    bool generic;
  };
  auto* jointRows = static_cast<JointRow*>(allocator.Allocate(jointCapacity * sizeof(JointRow)));
  int32 bodyCount = 0;
  int32 contactCount = 0;
  int32 jointCount = 0;
  b2ContactListener* const listener = m_contactManager.m_contactListener;

  // b2Island::Solve of 2.3.
  auto solve_island = [&] {
    const float h = step.dt;

    // Integrate velocities and apply damping. Initialize the body state.
    for (int32 i = 0; i < bodyCount; ++i) {
      b2Body* b = islandBodies[i];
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

      positions[i].c = c;
      positions[i].a = a;
      velocities[i].v = v;
      velocities[i].w = w;
      invMass[i] = b->m_invMass;
      invI[i] = b->m_invI;
      localCenter[i] = b->m_sweep.localCenter;
    }
    for (int32 i = 0; i < contactCount; ++i) {
      indexA[i] = islandContacts[i]->m_fixtureA->m_body->m_islandIndex;
      indexB[i] = islandContacts[i]->m_fixtureB->m_body->m_islandIndex;
    }

    // Solver data
    b2SolverData solverData;
    solverData.step = step;
    solverData.positions = positions;
    solverData.velocities = velocities;

    // Initialize velocity constraints.
    ContactSolver23 contactSolver({step, islandContacts, contactCount, indexA, indexB, invMass,
                                   invI, localCenter, positions, velocities, &allocator});
    contactSolver.InitializeVelocityConstraints();
    if (step.warmStarting) contactSolver.WarmStart();
    for (int32 i = 0; i < jointCount; ++i) {
      JointRow& r = jointRows[i];
      r.generic = !erts::envs::box2d::init_revolute_row23(islandJoints[i], solverData, r.row);
      if (r.generic) islandJoints[i]->InitVelocityConstraints(solverData);
    }

    // Solve velocity constraints
    for (int32 i = 0; i < step.velocityIterations; ++i) {
      for (int32 j = 0; j < jointCount; ++j) {
        if (jointRows[j].generic)
          islandJoints[j]->SolveVelocityConstraints(solverData);
        else
          erts::envs::box2d::solve_revolute_row23(jointRows[j].row);
      }
      contactSolver.SolveVelocityConstraints();
    }
    for (int32 j = 0; j < jointCount; ++j)
      if (!jointRows[j].generic) erts::envs::box2d::store_revolute_row23(islandJoints[j], jointRows[j].row);

    // Store impulses for warm starting
    contactSolver.StoreImpulses();

    // Integrate positions
    for (int32 i = 0; i < bodyCount; ++i) integrate_position23(h, positions[i], velocities[i]);

    // Solve position constraints
    bool positionSolved = false;
    for (int32 i = 0; i < step.positionIterations; ++i) {
      const bool contactsOkay = contactSolver.SolvePositionConstraints();
      bool jointsOkay = true;
      for (int32 j = 0; j < jointCount; ++j) {
        const bool jointOkay =
            jointRows[j].generic
                ? islandJoints[j]->SolvePositionConstraints(solverData)
                : erts::envs::box2d::solve_revolute_position23(islandJoints[j], solverData);
        jointsOkay = jointsOkay && jointOkay;
      }
      if (contactsOkay && jointsOkay) {
        // Exit early if the position errors are small.
        positionSolved = true;
        break;
      }
    }

    // Copy state buffers back to the bodies
    for (int32 i = 0; i < bodyCount; ++i) {
      b2Body* body = islandBodies[i];
      body->m_sweep.c = positions[i].c;
      body->m_sweep.a = positions[i].a;
      body->m_linearVelocity = velocities[i].v;
      body->m_angularVelocity = velocities[i].w;
      body->SynchronizeTransform();
    }

    contactSolver.Report(listener);

    if (m_allowSleep) {
      float minSleepTime = b2_maxFloat;
      const float linTolSqr = b2_linearSleepTolerance * b2_linearSleepTolerance;
      const float angTolSqr = b2_angularSleepTolerance * b2_angularSleepTolerance;
      for (int32 i = 0; i < bodyCount; ++i) {
        b2Body* b = islandBodies[i];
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
        for (int32 i = 0; i < bodyCount; ++i) islandBodies[i]->SetAwake(false);
      }
    }
  };

  // Clear all the island flags.
  for (b2Body* b = m_bodyList; b; b = b->m_next) b->m_flags &= ~b2Body::e_islandFlag;
  for (b2Contact* c = m_contactManager.m_contactList; c; c = c->m_next)
    c->m_flags &= ~b2Contact::e_islandFlag;
  for (b2Joint* j = m_jointList; j; j = j->m_next) j->m_islandFlag = false;

  // Build and simulate all awake islands.
  const int32 stackSize = m_bodyCount;
  auto** stack = static_cast<b2Body**>(allocator.Allocate(stackSize * sizeof(b2Body*)));
  for (b2Body* seed = m_bodyList; seed; seed = seed->m_next) {
    if (seed->m_flags & b2Body::e_islandFlag) continue;
    if (seed->IsAwake() == false || seed->IsEnabled() == false) continue;
    // The seed can be dynamic or kinematic.
    if (seed->GetType() == b2_staticBody) continue;

    // Reset island and stack.
    bodyCount = 0;
    contactCount = 0;
    jointCount = 0;
    int32 stackCount = 0;
    stack[stackCount++] = seed;
    seed->m_flags |= b2Body::e_islandFlag;

    // Perform a depth first search (DFS) on the constraint graph.
    while (stackCount > 0) {
      // Grab the next body off the stack and add it to the island.
      b2Body* b = stack[--stackCount];
      b->m_islandIndex = bodyCount;
      islandBodies[bodyCount++] = b;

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

        islandContacts[contactCount++] = contact;
        contact->m_flags |= b2Contact::e_islandFlag;

        b2Body* other = ce->other;
        // Was the other body already added to this island?
        if (other->m_flags & b2Body::e_islandFlag) continue;
        stack[stackCount++] = other;
        other->m_flags |= b2Body::e_islandFlag;
      }

      // Search all joints connect to this body.
      for (b2JointEdge* je = b->m_jointList; je; je = je->next) {
        if (je->joint->m_islandFlag == true) continue;
        b2Body* other = je->other;
        // Don't simulate joints connected to disabled bodies.
        if (other->IsEnabled() == false) continue;

        islandJoints[jointCount++] = je->joint;
        je->joint->m_islandFlag = true;

        if (other->m_flags & b2Body::e_islandFlag) continue;
        stack[stackCount++] = other;
        other->m_flags |= b2Body::e_islandFlag;
      }
    }

    solve_island();

    // Post solve cleanup.
    for (int32 i = 0; i < bodyCount; ++i) {
      // Allow static bodies to participate in other islands.
      b2Body* b = islandBodies[i];
      if (b->GetType() == b2_staticBody) b->m_flags &= ~b2Body::e_islandFlag;
    }
  }

  // The stack allocator frees in reverse order of allocation.
  allocator.Free(stack);
  allocator.Free(jointRows);
  allocator.Free(indexB);
  allocator.Free(indexA);
  allocator.Free(localCenter);
  allocator.Free(invI);
  allocator.Free(invMass);
  allocator.Free(positions);
  allocator.Free(velocities);
  allocator.Free(islandJoints);
  allocator.Free(islandContacts);
  allocator.Free(islandBodies);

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
