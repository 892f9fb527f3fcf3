// Box2D 2.3's polygon-versus-polygon narrow phase, replacing Box2D 2.4's for EVERY b2World in
// the process.
//
// Why: Box2D 2.4 rewrote b2CollidePolygons. 2.3 finds each polygon's axis of greatest
// separation by a hill climb from the edge normal facing the other polygon's centroid (2.4 tries
// every normal and computes the separation differently), and takes polygon B's face as reference
// when sepB > 0.98 sepA + 0.001 (2.4: when sepB > sepA + 0.1 b2_linearSlop). A box resting on a
// box gets a different reference face, so different contact points, feature ids and warm starts.
// Gymnasium's BipedalWalkerHardcore walks on polygon stumps, pit walls and stairs.
//
// What: box2d23_polygon_collision.cpp ports pybox2d 2.3.10 Box2D/Collision/b2CollidePolygon.cpp
// (b2EdgeSeparation, b2FindMaxSeparation, b2FindIncidentEdge, b2CollidePolygons) operation for
// operation as collide_polygons_23, and defines the global b2CollidePolygons as it.
//
// How it takes effect: as box2d23_toi.hpp describes: libbox2d.so exports b2CollidePolygons and
// b2PolygonContact::Evaluate calls it through the PLT, so the executable's definition interposes
// it; erts_box2d's CMake target forces the object into every executable (-u). Process-wide.
// tests/box2d/box2d23_interpose_test.cpp fails if the interposition stops binding.
#pragma once

struct b2Manifold;
struct b2Transform;
class b2PolygonShape;

namespace erts::envs::box2d {

// Box2D 2.3.10 b2CollidePolygons. 2.3 reads the polygons' m_centroid: set it with
// polygon_centroid_23 (box2d23_mass.hpp) for 2.3's value.
void collide_polygons_23(b2Manifold* manifold, const b2PolygonShape* polyA, const b2Transform& xfA,
                         const b2PolygonShape* polyB, const b2Transform& xfB);

}  // namespace erts::envs::box2d
