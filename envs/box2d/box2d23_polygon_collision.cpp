// Box2D 2.3.10's b2CollidePolygons, interposing Box2D 2.4's (see box2d23_polygon_collision.hpp).
// Ported from pybox2d 2.3.10 Box2D/Collision/b2CollidePolygon.cpp, operation for operation.
#include "envs/box2d/box2d23_polygon_collision.hpp"

#include <box2d/box2d.h>

namespace erts::envs::box2d {

namespace {

// The separation between poly1 and poly2 along edge normal edge1 of poly1.
float edge_separation(const b2PolygonShape* poly1, const b2Transform& xf1, int32 edge1,
                      const b2PolygonShape* poly2, const b2Transform& xf2) {
  const b2Vec2* vertices1 = poly1->m_vertices;
  const b2Vec2* normals1 = poly1->m_normals;
  const int32 count2 = poly2->m_count;
  const b2Vec2* vertices2 = poly2->m_vertices;

  // Convert normal from poly1's frame into poly2's frame.
  const b2Vec2 normal1World = b2Mul(xf1.q, normals1[edge1]);
  const b2Vec2 normal1 = b2MulT(xf2.q, normal1World);

  // Find support vertex on poly2 for -normal.
  int32 index = 0;
  float minDot = b2_maxFloat;
  for (int32 i = 0; i < count2; ++i) {
    const float dot = b2Dot(vertices2[i], normal1);
    if (dot < minDot) {
      minDot = dot;
      index = i;
    }
  }

  const b2Vec2 v1 = b2Mul(xf1, vertices1[edge1]);
  const b2Vec2 v2 = b2Mul(xf2, vertices2[index]);
  return b2Dot(v2 - v1, normal1World);
}

// The max separation between poly1 and poly2 over poly1's edge normals: 2.3 starts from the
// normal closest to the centroid direction and climbs to a local maximum (2.4 tries them all).
float find_max_separation(int32* edgeIndex, const b2PolygonShape* poly1, const b2Transform& xf1,
                          const b2PolygonShape* poly2, const b2Transform& xf2) {
  const int32 count1 = poly1->m_count;
  const b2Vec2* normals1 = poly1->m_normals;

  // Vector pointing from the centroid of poly1 to the centroid of poly2.
  const b2Vec2 d = b2Mul(xf2, poly2->m_centroid) - b2Mul(xf1, poly1->m_centroid);
  const b2Vec2 dLocal1 = b2MulT(xf1.q, d);

  // Find edge normal on poly1 that has the largest projection onto d.
  int32 edge = 0;
  float maxDot = -b2_maxFloat;
  for (int32 i = 0; i < count1; ++i) {
    const float dot = b2Dot(normals1[i], dLocal1);
    if (dot > maxDot) {
      maxDot = dot;
      edge = i;
    }
  }

  float s = edge_separation(poly1, xf1, edge, poly2, xf2);
  const int32 prevEdge = edge - 1 >= 0 ? edge - 1 : count1 - 1;
  const float sPrev = edge_separation(poly1, xf1, prevEdge, poly2, xf2);
  const int32 nextEdge = edge + 1 < count1 ? edge + 1 : 0;
  const float sNext = edge_separation(poly1, xf1, nextEdge, poly2, xf2);

  // Find the best edge and the search direction.
  int32 bestEdge;
  float bestSeparation;
  int32 increment;
  if (sPrev > s && sPrev > sNext) {
    increment = -1;
    bestEdge = prevEdge;
    bestSeparation = sPrev;
  } else if (sNext > s) {
    increment = 1;
    bestEdge = nextEdge;
    bestSeparation = sNext;
  } else {
    *edgeIndex = edge;
    return s;
  }

  // Perform a local search for the best edge normal.
  for (;;) {
    if (increment == -1)
      edge = bestEdge - 1 >= 0 ? bestEdge - 1 : count1 - 1;
    else
      edge = bestEdge + 1 < count1 ? bestEdge + 1 : 0;
    s = edge_separation(poly1, xf1, edge, poly2, xf2);
    if (s > bestSeparation) {
      bestEdge = edge;
      bestSeparation = s;
    } else {
      break;
    }
  }
  *edgeIndex = bestEdge;
  return bestSeparation;
}

void find_incident_edge(b2ClipVertex c[2], const b2PolygonShape* poly1, const b2Transform& xf1,
                        int32 edge1, const b2PolygonShape* poly2, const b2Transform& xf2) {
  const b2Vec2* normals1 = poly1->m_normals;
  const int32 count2 = poly2->m_count;
  const b2Vec2* vertices2 = poly2->m_vertices;
  const b2Vec2* normals2 = poly2->m_normals;

  // Get the normal of the reference edge in poly2's frame.
  const b2Vec2 normal1 = b2MulT(xf2.q, b2Mul(xf1.q, normals1[edge1]));

  // Find the incident edge on poly2.
  int32 index = 0;
  float minDot = b2_maxFloat;
  for (int32 i = 0; i < count2; ++i) {
    const float dot = b2Dot(normal1, normals2[i]);
    if (dot < minDot) {
      minDot = dot;
      index = i;
    }
  }

  // Build the clip vertices for the incident edge.
  const int32 i1 = index;
  const int32 i2 = i1 + 1 < count2 ? i1 + 1 : 0;
  c[0].v = b2Mul(xf2, vertices2[i1]);
  c[0].id.cf.indexA = static_cast<uint8>(edge1);
  c[0].id.cf.indexB = static_cast<uint8>(i1);
  c[0].id.cf.typeA = b2ContactFeature::e_face;
  c[0].id.cf.typeB = b2ContactFeature::e_vertex;
  c[1].v = b2Mul(xf2, vertices2[i2]);
  c[1].id.cf.indexA = static_cast<uint8>(edge1);
  c[1].id.cf.indexB = static_cast<uint8>(i2);
  c[1].id.cf.typeA = b2ContactFeature::e_face;
  c[1].id.cf.typeB = b2ContactFeature::e_vertex;
}

}  // namespace

void collide_polygons_23(b2Manifold* manifold, const b2PolygonShape* polyA, const b2Transform& xfA,
                         const b2PolygonShape* polyB, const b2Transform& xfB) {
  manifold->pointCount = 0;
  const float totalRadius = polyA->m_radius + polyB->m_radius;

  int32 edgeA = 0;
  const float separationA = find_max_separation(&edgeA, polyA, xfA, polyB, xfB);
  if (separationA > totalRadius) return;

  int32 edgeB = 0;
  const float separationB = find_max_separation(&edgeB, polyB, xfB, polyA, xfA);
  if (separationB > totalRadius) return;

  const b2PolygonShape* poly1;  // reference polygon
  const b2PolygonShape* poly2;  // incident polygon
  b2Transform xf1, xf2;
  int32 edge1;  // reference edge
  uint8 flip;
  const float k_relativeTol = 0.98f;
  const float k_absoluteTol = 0.001f;

  if (separationB > k_relativeTol * separationA + k_absoluteTol) {
    poly1 = polyB;
    poly2 = polyA;
    xf1 = xfB;
    xf2 = xfA;
    edge1 = edgeB;
    manifold->type = b2Manifold::e_faceB;
    flip = 1;
  } else {
    poly1 = polyA;
    poly2 = polyB;
    xf1 = xfA;
    xf2 = xfB;
    edge1 = edgeA;
    manifold->type = b2Manifold::e_faceA;
    flip = 0;
  }

  b2ClipVertex incidentEdge[2];
  find_incident_edge(incidentEdge, poly1, xf1, edge1, poly2, xf2);

  const int32 count1 = poly1->m_count;
  const b2Vec2* vertices1 = poly1->m_vertices;
  const int32 iv1 = edge1;
  const int32 iv2 = edge1 + 1 < count1 ? edge1 + 1 : 0;

  b2Vec2 v11 = vertices1[iv1];
  b2Vec2 v12 = vertices1[iv2];

  b2Vec2 localTangent = v12 - v11;
  localTangent.Normalize();

  const b2Vec2 localNormal = b2Cross(localTangent, 1.0f);
  const b2Vec2 planePoint = 0.5f * (v11 + v12);

  const b2Vec2 tangent = b2Mul(xf1.q, localTangent);
  const b2Vec2 normal = b2Cross(tangent, 1.0f);

  v11 = b2Mul(xf1, v11);
  v12 = b2Mul(xf1, v12);

  // Face offset.
  const float frontOffset = b2Dot(normal, v11);

  // Side offsets, extended by polytope skin thickness.
  const float sideOffset1 = -b2Dot(tangent, v11) + totalRadius;
  const float sideOffset2 = b2Dot(tangent, v12) + totalRadius;

  // Clip incident edge against extruded edge1 side edges.
  b2ClipVertex clipPoints1[2];
  b2ClipVertex clipPoints2[2];
  if (b2ClipSegmentToLine(clipPoints1, incidentEdge, -tangent, sideOffset1, iv1) < 2) return;
  if (b2ClipSegmentToLine(clipPoints2, clipPoints1, tangent, sideOffset2, iv2) < 2) return;

  // Now clipPoints2 contains the clipped points.
  manifold->localNormal = localNormal;
  manifold->localPoint = planePoint;

  int32 pointCount = 0;
  for (int32 i = 0; i < b2_maxManifoldPoints; ++i) {
    const float separation = b2Dot(normal, clipPoints2[i].v) - frontOffset;
    if (separation <= totalRadius) {
      b2ManifoldPoint* cp = manifold->points + pointCount;
      cp->localPoint = b2MulT(xf2, clipPoints2[i].v);
      cp->id = clipPoints2[i].id;
      if (flip) {
        // Swap features
        const b2ContactFeature cf = cp->id.cf;
        cp->id.cf.indexA = cf.indexB;
        cp->id.cf.indexB = cf.indexA;
        cp->id.cf.typeA = cf.typeB;
        cp->id.cf.typeB = cf.typeA;
      }
      ++pointCount;
    }
  }
  manifold->pointCount = pointCount;
}

}  // namespace erts::envs::box2d

// The interposing definition (b2_collision.h declares it B2_API).
void b2CollidePolygons(b2Manifold* manifold, const b2PolygonShape* polygonA, const b2Transform& xfA,
                       const b2PolygonShape* polygonB, const b2Transform& xfB) {
  erts::envs::box2d::collide_polygons_23(manifold, polygonA, xfA, polygonB, xfB);
}
