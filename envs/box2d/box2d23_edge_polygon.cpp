#include "envs/box2d/box2d23_edge_polygon.hpp"

#include <box2d/box2d.h>

#include <dlfcn.h>

#include <cfloat>

namespace erts::envs::box2d {

namespace {

// Box2D 2.3.10 Box2D/Collision/b2CollideEdge.cpp: b2EPAxis, b2TempPolygon, b2ReferenceFace.
struct EPAxis {
  enum Type { kUnknown, kEdgeA, kEdgeB };
  Type type;
  int index;
  float separation;
};

struct ReferenceFace {
  int i1, i2;
  b2Vec2 v1, v2;
  b2Vec2 normal;
  b2Vec2 side_normal1;
  float side_offset1;
  b2Vec2 side_normal2;
  float side_offset2;
};

}  // namespace

// b2EPCollider::Collide with hasVertex0 == hasVertex3 == false, operation for operation (the
// adjacency limits of an isolated edge, lowerLimit = upperLimit = -normal on the front side,
// never exclude a polygon axis, so that test is left out).
void collide_edge_polygon_23(b2Manifold* manifold, const b2EdgeShape& edge_a, const b2Transform& xf_a,
                             const b2PolygonShape& polygon_b, const b2Transform& xf_b) {
  const b2Transform xf = b2MulT(xf_a, xf_b);
  const b2Vec2 centroid_b = b2Mul(xf, polygon_b.m_centroid);
  const b2Vec2 v1 = edge_a.m_vertex1;
  const b2Vec2 v2 = edge_a.m_vertex2;

  b2Vec2 edge1 = v2 - v1;
  edge1.Normalize();
  b2Vec2 normal1;
  normal1.Set(edge1.y, -edge1.x);
  const float offset1 = b2Dot(normal1, centroid_b - v1);

  const bool front = offset1 >= 0.0f;
  const b2Vec2 normal = front ? normal1 : -normal1;

  // Polygon B in frame A.
  const int count = polygon_b.m_count;
  b2Vec2 vertices[b2_maxPolygonVertices];
  b2Vec2 normals[b2_maxPolygonVertices];
  for (int i = 0; i < count; ++i) {
    vertices[i] = b2Mul(xf, polygon_b.m_vertices[i]);
    normals[i] = b2Mul(xf.q, polygon_b.m_normals[i]);
  }

  const float radius = 2.0f * b2_polygonRadius;
  manifold->pointCount = 0;

  // ComputeEdgeSeparation.
  EPAxis edge_axis{EPAxis::kEdgeA, front ? 0 : 1, FLT_MAX};
  for (int i = 0; i < count; ++i) {
    const float s = b2Dot(normal, vertices[i] - v1);
    if (s < edge_axis.separation) edge_axis.separation = s;
  }
  if (edge_axis.separation > radius) return;

  // ComputePolygonSeparation.
  EPAxis polygon_axis{EPAxis::kUnknown, -1, -FLT_MAX};
  for (int i = 0; i < count; ++i) {
    const b2Vec2 n = -normals[i];
    const float s1 = b2Dot(n, vertices[i] - v1);
    const float s2 = b2Dot(n, vertices[i] - v2);
    const float s = b2Min(s1, s2);
    if (s > radius) return;  // no collision
    if (s > polygon_axis.separation) polygon_axis = {EPAxis::kEdgeB, i, s};
  }

  // Hysteresis for jitter reduction.
  const float relative_tol = 0.98f;
  const float absolute_tol = 0.001f;
  EPAxis primary;
  if (polygon_axis.type == EPAxis::kUnknown)
    primary = edge_axis;
  else if (polygon_axis.separation > relative_tol * edge_axis.separation + absolute_tol)
    primary = polygon_axis;
  else
    primary = edge_axis;

  b2ClipVertex ie[2];
  ReferenceFace rf;
  if (primary.type == EPAxis::kEdgeA) {
    manifold->type = b2Manifold::e_faceA;
    // The polygon normal most anti-parallel to the edge normal.
    int best = 0;
    float best_value = b2Dot(normal, normals[0]);
    for (int i = 1; i < count; ++i) {
      const float value = b2Dot(normal, normals[i]);
      if (value < best_value) {
        best_value = value;
        best = i;
      }
    }
    const int i1 = best;
    const int i2 = i1 + 1 < count ? i1 + 1 : 0;
    ie[0].v = vertices[i1];
    ie[0].id.cf.indexA = 0;
    ie[0].id.cf.indexB = static_cast<uint8>(i1);
    ie[0].id.cf.typeA = b2ContactFeature::e_face;
    ie[0].id.cf.typeB = b2ContactFeature::e_vertex;
    ie[1].v = vertices[i2];
    ie[1].id.cf.indexA = 0;
    ie[1].id.cf.indexB = static_cast<uint8>(i2);
    ie[1].id.cf.typeA = b2ContactFeature::e_face;
    ie[1].id.cf.typeB = b2ContactFeature::e_vertex;
    if (front) {
      rf.i1 = 0;
      rf.i2 = 1;
      rf.v1 = v1;
      rf.v2 = v2;
      rf.normal = normal1;
    } else {
      rf.i1 = 1;
      rf.i2 = 0;
      rf.v1 = v2;
      rf.v2 = v1;
      rf.normal = -normal1;
    }
  } else {
    manifold->type = b2Manifold::e_faceB;
    ie[0].v = v1;
    ie[0].id.cf.indexA = 0;
    ie[0].id.cf.indexB = static_cast<uint8>(primary.index);
    ie[0].id.cf.typeA = b2ContactFeature::e_vertex;
    ie[0].id.cf.typeB = b2ContactFeature::e_face;
    ie[1].v = v2;
    ie[1].id.cf.indexA = 0;
    ie[1].id.cf.indexB = static_cast<uint8>(primary.index);
    ie[1].id.cf.typeA = b2ContactFeature::e_vertex;
    ie[1].id.cf.typeB = b2ContactFeature::e_face;
    rf.i1 = primary.index;
    rf.i2 = rf.i1 + 1 < count ? rf.i1 + 1 : 0;
    rf.v1 = vertices[rf.i1];
    rf.v2 = vertices[rf.i2];
    rf.normal = normals[rf.i1];
  }

  rf.side_normal1.Set(rf.normal.y, -rf.normal.x);
  rf.side_normal2 = -rf.side_normal1;
  rf.side_offset1 = b2Dot(rf.side_normal1, rf.v1);
  rf.side_offset2 = b2Dot(rf.side_normal2, rf.v2);

  // Clip the incident edge against the reference face's side planes.
  b2ClipVertex clip1[2];
  b2ClipVertex clip2[2];
  if (b2ClipSegmentToLine(clip1, ie, rf.side_normal1, rf.side_offset1, rf.i1) < b2_maxManifoldPoints)
    return;
  if (b2ClipSegmentToLine(clip2, clip1, rf.side_normal2, rf.side_offset2, rf.i2) < b2_maxManifoldPoints)
    return;

  if (primary.type == EPAxis::kEdgeA) {
    manifold->localNormal = rf.normal;
    manifold->localPoint = rf.v1;
  } else {
    manifold->localNormal = polygon_b.m_normals[rf.i1];
    manifold->localPoint = polygon_b.m_vertices[rf.i1];
  }

  int point_count = 0;
  for (int i = 0; i < b2_maxManifoldPoints; ++i) {
    const float separation = b2Dot(rf.normal, clip2[i].v - rf.v1);
    if (separation <= radius) {
      b2ManifoldPoint* cp = manifold->points + point_count;
      if (primary.type == EPAxis::kEdgeA) {
        cp->localPoint = b2MulT(xf, clip2[i].v);
        cp->id = clip2[i].id;
      } else {
        cp->localPoint = clip2[i].v;
        cp->id.cf.typeA = clip2[i].id.cf.typeB;
        cp->id.cf.typeB = clip2[i].id.cf.typeA;
        cp->id.cf.indexA = clip2[i].id.cf.indexB;
        cp->id.cf.indexB = clip2[i].id.cf.indexA;
      }
      ++point_count;
    }
  }
  manifold->pointCount = point_count;
}

}  // namespace erts::envs::box2d

// The interposing definition (b2_collision.h declares it B2_API). One-sided edges (2.4's chain
// children, with ghost vertices) have no 2.3 counterpart here: they go to libbox2d's own
// definition, the next one in the dynamic linker's search order.
void b2CollideEdgeAndPolygon(b2Manifold* manifold, const b2EdgeShape* edgeA, const b2Transform& xfA,
                             const b2PolygonShape* polygonB, const b2Transform& xfB) {
  if (!edgeA->m_oneSided) {
    erts::envs::box2d::collide_edge_polygon_23(manifold, *edgeA, xfA, *polygonB, xfB);
    return;
  }
  using Collide = void (*)(b2Manifold*, const b2EdgeShape*, const b2Transform&,
                           const b2PolygonShape*, const b2Transform&);
  static const auto library = reinterpret_cast<Collide>(dlsym(
      RTLD_NEXT,
      "_Z23b2CollideEdgeAndPolygonP10b2ManifoldPK11b2EdgeShapeRK11b2TransformPK14b2PolygonShapeS6_"));
  library(manifold, edgeA, xfA, polygonB, xfB);
}
