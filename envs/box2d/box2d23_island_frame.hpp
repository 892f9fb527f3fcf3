// What b2World::Solve (box2d23_island.cpp) holds while it solves, kept outside the call so that
// a world stepped in lockstep (box2d23_lockstep.hpp) can stop at its first island's velocity
// iterations and resume after them. Internal to envs/box2d.
#pragma once
#include <box2d/box2d.h>
#include <box2d/b2_timer.h>

#include <optional>

#include "envs/box2d/box2d23_contact_solver.hpp"
#include "envs/box2d/box2d23_revolute_joint.hpp"

namespace erts::envs::box2d {

// A joint's velocity constraint: an erts 2.3 revolute joint as a row, or any other joint
// through its virtual functions (generic).
struct JointRow23 {
  RevoluteRow23 row;
  bool generic;
};

// b2World::Solve's state: the island arrays (on the world's stack allocator), the island being
// solved, and the next seed of the island search.
struct SolveFrame23 {
  b2Body** islandBodies = nullptr;
  b2Contact** islandContacts = nullptr;
  b2Joint** islandJoints = nullptr;
  b2Velocity* velocities = nullptr;
  b2Position* positions = nullptr;
  float* invMass = nullptr;
  float* invI = nullptr;
  b2Vec2* localCenter = nullptr;
  int32* indexA = nullptr;
  int32* indexB = nullptr;
  JointRow23* jointRows = nullptr;
  b2Body** stack = nullptr;
  int32 bodyCount = 0, contactCount = 0, jointCount = 0;
  b2Body* seed = nullptr;
  b2SolverData solverData{};
  std::optional<ContactSolver23> contacts;
};

// One world of a lockstep group: b2World::Step and Solve read it (lockstep_of), the group's
// driver runs the pending island's velocity iterations.
struct WorldLockstep23 {
  b2World* world = nullptr;
  bool may_stop = false;  // Solve may stop at its first island's velocity iterations
  bool pending = false;   // it did: Step resumes after the driver's turn
  bool iterated = false;  // the driver ran the iterations (in lanes); else Solve runs them on resuming
  b2TimeStep step{};              // the stopped Step's time step
  std::optional<b2Timer> timer;   // and its clock, if steps are timed (box2d23_step.hpp)
  SolveFrame23 frame;
};

// The lockstep record of `world` while a group steps it, else null.
WorldLockstep23* lockstep_of(const b2World* world);

}  // namespace erts::envs::box2d
