// Box2D 2.3's polygon centroid and mass properties, for bodies in a Box2D 2.4 world.
//
// Why: Box2D 2.4 forms the triangles of b2PolygonShape::Set's centroid and of ComputeMass
// around the polygon's first vertex; 2.3 around the origin (centroid) and around the vertex
// average (mass). The results differ in the last bits (the walker's hull: centroid, mass and
// inertia; its boxes: a local centre of -2^-28 instead of 0 and a rotational inertia 1 ulp
// off), and a stiff, joint-driven body amplifies that to ~1e-6 after one step.
#pragma once

struct b2Vec2;
class b2Body;
class b2PolygonShape;

namespace erts::envs::box2d {

// Box2D 2.3.10 ComputeCentroid (b2PolygonShape.cpp): assign it to b2PolygonShape::m_centroid
// after Set(), before the shape is attached to a fixture.
b2Vec2 polygon_centroid_23(const b2Vec2* vertices, int count);

// b2PolygonShape::Set(vertices, count) with 2.3's centroid: every polygon fixture of the ported
// envs is made with this.
b2PolygonShape polygon_shape_23(const b2Vec2* vertices, int count);

// Box2D 2.3.10 b2Body::ResetMassData over the body's fixtures, with 2.3's
// b2PolygonShape::ComputeMass (polygon fixtures only; others are rejected), applied with
// b2Body::SetMassData. Call after the body's last CreateFixture.
void reset_mass_data_23(b2Body& body);

}  // namespace erts::envs::box2d
