// Box2D 2.3's fat AABBs in the broad phase, replacing Box2D 2.4's for EVERY b2World in the
// process.
//
// Why: the broad phase keeps each fixture in a dynamic tree under a "fat" AABB (the fixture's
// AABB grown by b2_aabbExtension and by a multiple of its last displacement), re-inserting it
// when it leaves that box; a contact exists while two fat AABBs overlap. Box2D 2.4 predicts
// the displacement with b2_aabbMultiplier 4 (2.3: 2) and also re-inserts proxies whose fat AABB
// has grown "huge" (2.3 never shrinks one). So 2.4 creates and destroys non-touching contacts at
// other steps than 2.3, and the order of the contact lists (newest first; the order the solver
// visits contacts in, restored as 2.3's by box2d23_contact_order) changes with them. With 2.3's
// TOI solver (box2d23_toi) in place, this was the last difference: it separated walker seed 3
// after 66 steps, Hardcore seed 1 after 101, Hardcore seed 3 after 34.
//
// What: box2d23_broad_phase.cpp defines b2DynamicTree::MoveProxy(int32, const b2AABB&,
// const b2Vec2&): Box2D 2.3.10's (pybox2d Box2D/Collision/b2DynamicTree.cpp), operation for
// operation, plus the `moved` mark 2.4's b2BroadPhase needs to report a pair of two moving
// proxies once. The tree's insertion, removal and balancing are 2.4's, identical to 2.3's.
//
// How it takes effect: as box2d23_toi.hpp describes for b2World::SolveTOI: libbox2d.so exports
// b2DynamicTree::MoveProxy and b2BroadPhase::MoveProxy calls it through the PLT, so the
// executable's definition interposes it; erts_box2d's CMake target forces the object into every
// executable (-u). Process-wide: LunarLander's worlds get 2.3's fat AABBs too.
// tests/box2d/box2d23_interpose_test.cpp fails if the interposition stops binding, in the test
// binary (a proxy's fat AABB grows by 2, not 4, displacements) and in build/erts (the dynamic
// linker's bindings).
#pragma once

namespace erts::envs::box2d {

// Box2D 2.3's b2_aabbMultiplier (2.4's is 4).
inline constexpr float kAabbMultiplier23 = 2.0f;

}  // namespace erts::envs::box2d
