// Box2D 2.3.10's b2Fixture::Synchronize and b2DynamicTree::MoveProxy, interposing Box2D 2.4's
// (see box2d23_broad_phase.hpp).
#include "envs/box2d/box2d23_broad_phase.hpp"

#include <box2d/box2d.h>

// pybox2d 2.3.10 Box2D/Collision/b2DynamicTree.cpp, b2DynamicTree::MoveProxy. A member of
// b2DynamicTree, so it reaches the tree's nodes and leaf operations directly.
bool b2DynamicTree::MoveProxy(int32 proxyId, const b2AABB& aabb, const b2Vec2& displacement) {
  b2Assert(0 <= proxyId && proxyId < m_nodeCapacity);
  b2Assert(m_nodes[proxyId].IsLeaf());

  if (m_nodes[proxyId].aabb.Contains(aabb)) return false;

  RemoveLeaf(proxyId);

  // Extend AABB.
  b2AABB b = aabb;
  const b2Vec2 r(b2_aabbExtension, b2_aabbExtension);
  b.lowerBound = b.lowerBound - r;
  b.upperBound = b.upperBound + r;

  // Predict AABB displacement.
  const b2Vec2 d = erts::envs::box2d::kAabbMultiplier23 * displacement;
  if (d.x < 0.0f) {
    b.lowerBound.x += d.x;
  } else {
    b.upperBound.x += d.x;
  }
  if (d.y < 0.0f) {
    b.lowerBound.y += d.y;
  } else {
    b.upperBound.y += d.y;
  }

  m_nodes[proxyId].aabb = b;
  InsertLeaf(proxyId);
  // 2.4's bookkeeping (no 2.3 counterpart): b2BroadPhase::QueryCallback reports a pair of two
  // moved proxies once, from the higher id's query, and UpdatePairs clears the mark.
  m_nodes[proxyId].moved = true;
  return true;
}

// pybox2d 2.3.10 Box2D/Dynamics/b2Fixture.cpp, b2Fixture::Synchronize: the displacement is the
// body origin's (2.4: the difference of the two AABB centres, which rounds differently).
void b2Fixture::Synchronize(b2BroadPhase* broadPhase, const b2Transform& transform1,
                            const b2Transform& transform2) {
  if (m_proxyCount == 0) return;
  for (int32 i = 0; i < m_proxyCount; ++i) {
    b2FixtureProxy* proxy = m_proxies + i;
    // Compute an AABB that covers the swept shape (may miss some rotation effect).
    b2AABB aabb1, aabb2;
    m_shape->ComputeAABB(&aabb1, transform1, proxy->childIndex);
    m_shape->ComputeAABB(&aabb2, transform2, proxy->childIndex);
    proxy->aabb.Combine(aabb1, aabb2);
    const b2Vec2 displacement = transform2.p - transform1.p;
    broadPhase->MoveProxy(proxy->proxyId, proxy->aabb, displacement);
  }
}
