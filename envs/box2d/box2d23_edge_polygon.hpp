// Box2D 2.3's edge-versus-polygon narrow phase, for edges inside a Box2D 2.4 world.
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
// Used from a b2ContactListener::PreSolve (replace_edge_polygon_manifold), which Box2D calls
// after its own narrow phase for every touching, enabled contact, with the previous manifold.
#pragma once

struct b2Manifold;
struct b2Transform;
class b2EdgeShape;
class b2PolygonShape;
class b2Contact;

namespace erts::envs::box2d {

// Box2D 2.3.10 b2CollideEdgeAndPolygon for an edge without adjacent (ghost) vertices.
void collide_edge_polygon_23(b2Manifold* manifold, const b2EdgeShape& edge_a, const b2Transform& xf_a,
                             const b2PolygonShape& polygon_b, const b2Transform& xf_b);

// If `contact` is between an edge (fixture A, as Box2D orders them) and a polygon, recomputes its
// manifold with collide_edge_polygon_23, carries the warm-start impulses over from
// `old_manifold` by feature id (as b2Contact::Update does), and disables the contact for this
// step if 2.3 finds no point. Call from b2ContactListener::PreSolve.
void replace_edge_polygon_manifold(b2Contact* contact, const b2Manifold* old_manifold);

}  // namespace erts::envs::box2d
