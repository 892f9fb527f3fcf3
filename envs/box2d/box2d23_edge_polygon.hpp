// Box2D 2.3's edge-versus-polygon narrow phase, replacing Box2D 2.4's for EVERY b2World in the
// process (two-sided edges).
//
// Why: Box2D 2.4 rewrote b2CollideEdgeAndPolygon. For the isolated two-sided edges Gymnasium's
// terrains are made of (pybox2d edgeShape(vertices=[a, b]): no ghost vertices), 2.3's
// b2EPCollider and 2.4's new function differ in three ways that change every contact:
//  - the choice between the edge's normal and a polygon face's normal: 2.3 takes the polygon
//    axis when sepP > 0.98 sepE + 0.001, 2.4 when sepP - r > 0.98 (sepE - r) + 0.001
//    (r = 0.02, the two skins), so a slightly tilted box resting on flat ground gets the tilted
//    face normal in 2.4 and the ground normal in 2.3;
//  - with a polygon face as reference, 2.3 clips the edge from vertex1 to vertex2 and gives both
//    points the feature id (vertex 0, face i), 2.4 from vertex2 to vertex1 with vertex ids 1, 0
//    (the manifold's point order and its warm-start matching differ);
//  - the edge side: 2.3 takes the side of the polygon's centroid, 2.4 the side of least
//    penetration.
// 2.4 also finds no point for some contacts 2.3 finds one for (so correcting the manifold in a
// PreSolve callback, which Box2D makes only for touching contacts, misses them).
//
// How it takes effect: box2d23_edge_polygon.cpp defines the global b2CollideEdgeAndPolygon,
// which libbox2d.so exports and b2EdgeAndPolygonContact::Evaluate calls through the PLT, so the
// executable's definition interposes it (as box2d23_toi.hpp describes; erts_box2d's CMake target
// forces the object into every executable with -u). Process-wide: every two-sided edge against
// a polygon in every b2World (the walkers' ground, LunarLander's moon) gets 2.3's manifold inside
// b2Contact::Update, so touching, Begin/EndContact and warm starting follow it too. One-sided
// edges (2.4 chains) keep 2.4's collider. tests/box2d/box2d23_interpose_test.cpp fails if the
// interposition stops binding.
#pragma once

struct b2Manifold;
struct b2Transform;
class b2EdgeShape;
class b2PolygonShape;

namespace erts::envs::box2d {

// Box2D 2.3.10 b2CollideEdgeAndPolygon for an edge without adjacent (ghost) vertices. 2.3 reads
// the polygon's m_centroid: set it with polygon_centroid_23 (box2d23_mass.hpp) for 2.3's value.
void collide_edge_polygon_23(b2Manifold* manifold, const b2EdgeShape& edge_a, const b2Transform& xf_a,
                             const b2PolygonShape& polygon_b, const b2Transform& xf_b);

}  // namespace erts::envs::box2d
