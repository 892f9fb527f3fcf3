#include "envs/box2d/box2d23_mass.hpp"

#include <box2d/box2d.h>

#include <stdexcept>

namespace erts::envs::box2d {

b2Vec2 polygon_centroid_23(const b2Vec2* vs, int count) {
  b2Vec2 c(0.0f, 0.0f);
  float area = 0.0f;
  const b2Vec2 p_ref(0.0f, 0.0f);
  const float inv3 = 1.0f / 3.0f;
  for (int i = 0; i < count; ++i) {
    const b2Vec2 p1 = p_ref;
    const b2Vec2 p2 = vs[i];
    const b2Vec2 p3 = i + 1 < count ? vs[i + 1] : vs[0];
    const b2Vec2 e1 = p2 - p1;
    const b2Vec2 e2 = p3 - p1;
    const float d = b2Cross(e1, e2);
    const float triangle_area = 0.5f * d;
    area += triangle_area;
    c += triangle_area * inv3 * (p1 + p2 + p3);
  }
  c *= 1.0f / area;
  return c;
}

b2PolygonShape polygon_shape_23(const b2Vec2* vertices, int count) {
  b2PolygonShape shape;
  shape.Set(vertices, count);
  shape.m_centroid = polygon_centroid_23(shape.m_vertices, shape.m_count);
  return shape;
}

namespace {

// Box2D 2.3.10 b2PolygonShape::ComputeMass: triangles around the vertex average.
b2MassData polygon_mass_23(const b2PolygonShape& shape, float density) {
  const int count = shape.m_count;
  const b2Vec2* v = shape.m_vertices;
  b2Vec2 center(0.0f, 0.0f);
  float area = 0.0f;
  float inertia = 0.0f;
  b2Vec2 s(0.0f, 0.0f);
  for (int i = 0; i < count; ++i) s += v[i];
  s *= 1.0f / static_cast<float>(count);
  const float k_inv3 = 1.0f / 3.0f;
  for (int i = 0; i < count; ++i) {
    const b2Vec2 e1 = v[i] - s;
    const b2Vec2 e2 = i + 1 < count ? v[i + 1] - s : v[0] - s;
    const float d = b2Cross(e1, e2);
    const float triangle_area = 0.5f * d;
    area += triangle_area;
    center += triangle_area * k_inv3 * (e1 + e2);
    const float ex1 = e1.x, ey1 = e1.y;
    const float ex2 = e2.x, ey2 = e2.y;
    const float intx2 = ex1 * ex1 + ex2 * ex1 + ex2 * ex2;
    const float inty2 = ey1 * ey1 + ey2 * ey1 + ey2 * ey2;
    inertia += (0.25f * k_inv3 * d) * (intx2 + inty2);
  }
  b2MassData m;
  m.mass = density * area;
  center *= 1.0f / area;
  m.center = center + s;
  m.I = density * inertia;
  m.I += m.mass * (b2Dot(m.center, m.center) - b2Dot(center, center));
  return m;
}

}  // namespace

void reset_mass_data_23(b2Body& body) {
  if (body.GetType() != b2_dynamicBody) return;
  // b2Body::ResetMassData (2.3.10): accumulate mass, mass-weighted centre and inertia about the
  // body origin; SetMassData then shifts the inertia to the centre of mass as 2.3 does.
  float mass = 0.0f;
  float inertia = 0.0f;
  b2Vec2 local_center(0.0f, 0.0f);
  for (const b2Fixture* f = body.GetFixtureList(); f; f = f->GetNext()) {
    if (f->GetDensity() == 0.0f) continue;
    if (f->GetType() != b2Shape::e_polygon)
      throw std::logic_error("reset_mass_data_23: only polygon fixtures are supported");
    const b2MassData m =
        polygon_mass_23(*static_cast<const b2PolygonShape*>(f->GetShape()), f->GetDensity());
    mass += m.mass;
    local_center += m.mass * m.center;
    inertia += m.I;
  }
  if (mass > 0.0f) local_center *= 1.0f / mass;
  b2MassData data;
  data.mass = mass;
  data.center = local_center;
  data.I = inertia;
  body.SetMassData(&data);
}

}  // namespace erts::envs::box2d
