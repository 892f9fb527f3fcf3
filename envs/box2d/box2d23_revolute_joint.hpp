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
// overrides only the three solver callbacks; everything else (GetJointAngle, SetMotorSpeed,
// ...) is 2.4's own, which behaves as 2.3's. The solver follows Box2D 2.3.10
// Box2D/Dynamics/Joints/b2RevoluteJoint.cpp (InitVelocityConstraints, SolveVelocityConstraints,
// SolvePositionConstraints) operation for operation, so that float rounding matches too.
//
// Constraints on use: the world must never DestroyJoint() these joints (destroying the world is
// fine: Box2D frees joint storage without running destructors).
#pragma once

class b2World;
class b2RevoluteJoint;
struct b2RevoluteJointDef;

namespace erts::envs::box2d {

b2RevoluteJoint* make_box2d23_revolute_joint(b2World& world, const b2RevoluteJointDef& def);

}  // namespace erts::envs::box2d
