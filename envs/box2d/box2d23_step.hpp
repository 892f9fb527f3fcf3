// b2World::Step, defined by erts for EVERY b2World in the process, without the phase timers.
//
// Why: Box2D 2.4.1's b2World::Step times each of its phases (collide, solve, TOI) and the whole
// step with b2Timer, a gettimeofday each start and each reading: eight calls a step, and 2.3's
// island solver times three more phases (box2d23_island.cpp). erts reads none of those phase
// times; in a profile of walker_headline's trial the clock reads were about 1% of the samples
// (docs/performance.md, the row of the Box2D timers).
//
// What: box2d23_step.cpp defines b2World::Step as Debian's Box2D 2.4.1 src/dynamics/
// b2_world.cpp has it, statement for statement, except for the timers: the whole step is timed
// (b2Profile::step) only after time_box2d_steps(true) (bench/box2d_bench.cpp), and the phase
// times of b2World::GetProfile (collide, solve, solveInit, solveVelocity, solvePosition,
// solveTOI, broadphase) stay 0. Nothing in the step's arithmetic changes: the same calls in
// the same order. It also runs the worlds stepped in lockstep (box2d23_lockstep.hpp): their
// Step stops at the velocity iterations and is called again to finish.
//
// How it takes effect: erts's code and tests call b2World::Step by name, and the linker binds
// those calls to this definition (the object is forced into every executable linking erts_box2d,
// as box2d23_toi.hpp describes for the other replacements); libbox2d does not call Step itself.
// tests/box2d/box2d23_interpose_test.cpp counts the calls (box2d23_step_calls) and checks that
// the phase times stay 0.
#pragma once
#include <cstdint>

namespace erts::envs::box2d {

// How many times erts's b2World::Step has run in this process (all threads).
std::uint64_t box2d23_step_calls();

// Whether b2World::Step times the whole step into b2World::GetProfile().step (process-wide;
// off by default: a clock read costs more than it tells outside a benchmark).
void time_box2d_steps(bool on);

}  // namespace erts::envs::box2d
