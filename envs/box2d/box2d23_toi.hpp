// Box2D 2.3's time-of-impact (continuous collision) solver, replacing Box2D 2.4's for EVERY
// b2World in the process.
//
// Why: b2World::Step ends with b2World::SolveTOI, which finds the earliest time of impact of a
// dynamic body with a static one during the step, moves both back to it, solves that contact
// alone for the rest of the step and repeats. Box2D 2.4 kept 2.3's algorithm but rewrote the
// inline b2Sweep::Advance it uses to move bodies to the impact time (2.3: c0 = (1 - beta) c0 +
// beta c; 2.4: c0 += beta (c - c0), the same for the angle), so every TOI event lands the body a
// rounding away from where Box2D 2.3 puts it, and 2.4's b2Body::SetAwake(true) restarts the
// body's sleep timer on every event where 2.3 only wakes a sleeping body. The walker's legs hit
// the ground in a quarter of all steps; the rounding grows into the 1e-4 separations of walker
// seed 2 after one step and Hardcore seed 1 after 16.
//
// What: box2d23_toi.cpp defines b2World::SolveTOI(const b2TimeStep&): Box2D 2.3.10's
// b2World::SolveTOI with its b2Island::SolveTOI and b2Island::Report, b2Sweep::Advance,
// b2Body::Advance and b2Body::SetAwake, ported operation for operation (pybox2d 2.3.10's Box2D/
// sources) so that float rounding matches too; the contact solver is 2.3's, ported in
// box2d23_contact_solver (libbox2d does not export its own). Everything else it calls is 2.4's
// and behaves as 2.3's (b2TimeOfImpact, b2Contact::Update with the listener's callbacks,
// b2WorldManifold::Initialize, b2Body::SynchronizeFixtures, b2ContactManager::FindNewContacts).
//
// How it takes effect (the same for every box2d23_* replacement of a libbox2d function):
// Debian's libbox2d.so exports b2World::SolveTOI with default visibility and calls it from
// b2World::Step through its PLT, so a definition in the executable interposes the library's (ELF
// symbol interposition: the linker exports an executable's definition of a symbol that a linked
// shared library defines, and the dynamic linker binds the library's PLT slot to it). The CMake
// target erts_box2d forces the object into every executable it links (-u b2World::SolveTOI), so
// that no link order can leave the library's in place. The Step that runs is erts's own
// (box2d23_step.hpp), which calls Solve and SolveTOI by name; libbox2d's PLT references, which
// its own Step would take, bind to the same definitions. b2World::SolveTOI is a b2World member, so it reads b2World, b2Body,
// b2Contact and b2Fixture internals as the friend Box2D declares b2World to be, with no access
// tricks.
//
// Scope: process-wide, not per world: LunarLander's worlds get 2.3's TOI solver too (Gymnasium
// runs both on 2.3). tests/box2d/box2d23_interpose_test.cpp fails if the interposition stops
// binding, in the test binary (box2d23_solve_toi_calls counts every call; a TOI scenario computes
// Box2D 2.3's numbers) and in build/erts (the dynamic linker's binding of libbox2d's SolveTOI
// reference to the erts executable).
//
// Speed: b2TimeOfImpact runs for each contact of a moving body with a static one, about 14 a
// walker step, most of them with shapes that only share fat AABBs. For a static fixture and a
// moving one, toi_surely_apart first bounds where the moving shape can be during the sweep; when
// that keeps it clear of the static fixture's AABB, b2TimeOfImpact could only report a state
// other than e_touching, whose alpha is 1, and is not called (a third of the calls).
#pragma once
#include <cstdint>

struct b2AABB;
struct b2DistanceProxy;
struct b2Sweep;

namespace erts::envs::box2d {

// True if b2TimeOfImpact of a static fixture whose AABB is `still` and of `proxy` swept by
// `sweep`, with the two proxies' radii summing to `radii`, surely reports a state other than
// e_touching (tests/box2d/box2d23_solver_test.cpp checks it against b2TimeOfImpact).
bool toi_surely_apart(const b2AABB& still, const b2DistanceProxy& proxy, const b2Sweep& sweep,
                      float radii);

// How many times b2World::SolveTOI has run erts's Box2D 2.3 port in this process (all threads).
// b2World::Step calls it once per step with continuous physics on and dt > 0.
std::uint64_t box2d23_solve_toi_calls();

}  // namespace erts::envs::box2d
