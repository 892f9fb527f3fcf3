// Several Box2D worlds stepped together, with each world's bits: the velocity iterations of
// their islands in lockstep, the walkers' revolute rows of up to 8 worlds in the lanes of one
// vector.
//
// Why: a BipedalWalker step is 180 velocity iterations of 4 revolute rows and a few contacts,
// each row a chain of about 75 dependent cycles (docs/performance.md, "The physics in lanes"),
// so one world leaves the core's vector units idle. The 8 walkers of a ppo rollout are
// independent: row j of 8 worlds in 8 lanes costs about what one world's row costs.
//
// What: step_worlds_in_lockstep23 does worlds[k]->Step(dt, vi, pi) for every k. Each world's
// Step runs as box2d23_step.cpp and box2d23_island.cpp have it up to the velocity iterations of
// its first island, and stops there (when that island's joints are all erts's 2.3 revolute
// rows); the iterations of every stopped world then run here, iteration by iteration: the rows
// of each iteration (in lanes, or world by world), then each world's contacts; then every
// world finishes its step. A world's own operations are the same, in the same order, as in
// one Step call, so its bits are too (tests/box2d/box2d23_lockstep_test.cpp): lanes run each
// lane's scalar arithmetic, and a branch of the row (the motor, the limit's state, the release
// of the limit impulse) is a select between lane results each computed as the scalar code
// computes it.
//
// Lanes need AVX2 (checked at run time) and worlds whose islands have the same rows joining
// the same bodies (the walkers do); other worlds run their iterations one world at a time.
#pragma once
#include <box2d/b2_math.h>

#include <cstdint>
#include <span>

class b2World;

namespace erts::envs::box2d {

enum class Lanes23 { automatic, off };  // off: never in lanes (tests compare both ways)

void step_worlds_in_lockstep23(std::span<b2World* const> worlds, float dt, int32 velocity_iterations,
                               int32 position_iterations, Lanes23 lanes = Lanes23::automatic);

// How many world steps have had their velocity iterations in lanes, in this process.
std::uint64_t box2d23_laned_steps();

}  // namespace erts::envs::box2d
