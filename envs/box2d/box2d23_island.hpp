// Box2D 2.3's discrete solver (b2World::Solve and b2Island::Solve), replacing Box2D 2.4's for
// EVERY b2World in the process.
//
// Why: b2World::Step's main phase builds islands of touching bodies and solves each one: it
// integrates velocities, solves joints and contacts, integrates positions. Box2D 2.4 integrates
// gravity and forces as v += h * invMass * (gravityScale * mass * gravity + force) where 2.3 has
// v += h * (gravityScale * gravity + invMass * force), and damps with a Pade approximation,
// v / (1 + h c), where 2.3 has (1 - h c) v. The two round differently whenever a force acts
// (the walkers' and lander's random push in the reset step; the lander's wind) or mass * invMass
// is not exactly 1 (LunarLander's legs: gravity gives -0.200000003 instead of -0.199999988 each
// step), and Gymnasium's chaotic walkers grow one ulp into a different episode.
//
// What: box2d23_island.cpp defines b2World::Solve(const b2TimeStep&): Box2D 2.3.10's
// b2World::Solve with b2Island::Solve and b2Island::Report (pybox2d 2.3.10 Box2D/Dynamics/), and
// 2.3's b2Body::SetAwake(true), ported operation for operation; the contact solver is
// box2d23_contact_solver's (2.3's), the joint solvers are the joints' own virtual functions,
// except that erts's 2.3 revolute joints (the envs' only joints) are solved as plain rows
// without virtual calls (box2d23_revolute_joint.hpp, RevoluteRow23). It reads and writes b2World,
// b2Body, b2Contact and b2Joint internals as the friend Box2D declares b2World to be.
//
// How it takes effect: erts's own b2World::Step (box2d23_step.hpp), the one every step runs,
// calls it by name; libbox2d's Step, which no longer runs, would reach it through the PLT, as
// box2d23_toi.hpp describes for b2World::SolveTOI, since libbox2d.so exports it; erts_box2d's
// CMake target forces the object into every executable (-u).
// Process-wide. tests/box2d/box2d23_interpose_test.cpp fails if the interposition stops binding,
// in the test binary (box2d23_solve_calls counts every call) and in build/erts.
#pragma once
#include <cstdint>

namespace erts::envs::box2d {

// How many times b2World::Solve has run erts's Box2D 2.3 port in this process (all threads).
// b2World::Step calls it once per step with dt > 0.
std::uint64_t box2d23_solve_calls();

}  // namespace erts::envs::box2d
