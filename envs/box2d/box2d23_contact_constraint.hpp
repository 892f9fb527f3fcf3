// ContactSolver23's constraint (box2d23_contact_solver.hpp), shared by the solver and its
// lanes (box2d23_contact_lanes.cpp). Internal to envs/box2d.
#pragma once
#include "envs/box2d/box2d23_contact_solver.hpp"

namespace erts::envs::box2d {

struct ContactSolver23::Constraint {
  struct Point {
    b2Vec2 rA, rB;
    float normalImpulse, tangentImpulse;
    float normalMass, tangentMass;
    float velocityBias;
  };
  // Velocity constraint.
  Point points[b2_maxManifoldPoints];
  b2Vec2 normal;
  b2Mat22 normalMass;
  b2Mat22 K;
  int32 indexA, indexB;
  b2Velocity* velA;  // &velocities[indexA], &velocities[indexB]
  b2Velocity* velB;
  float invMassA, invMassB;
  float invIA, invIB;
  float friction, restitution, threshold, tangentSpeed;
  int32 pointCount;
  int32 contactIndex;
  // Position constraint (its own point count: the velocity one may drop to 1).
  b2Vec2 localPoints[b2_maxManifoldPoints];
  b2Vec2 localNormal;
  b2Vec2 localPoint;
  b2Vec2 localCenterA, localCenterB;
  b2Manifold::Type type;
  float radiusA, radiusB;
  int32 positionPointCount;
};

}  // namespace erts::envs::box2d
