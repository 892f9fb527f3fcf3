// The velocity iterations of up to kRevoluteLanes23 worlds' revolute rows in the lanes of one
// AVX2 vector, one world a lane (box2d23_lockstep.hpp says why). Internal to envs/box2d.
//
// Each lane computes box2d23_revolute_joint.hpp's solve_revolute_row23, operation for
// operation in the same order; where the row branches (the motor, the limit's state, whether
// the limit impulse is released), the lane takes, by a select, the result it would have
// computed on its branch, so the other branch's arithmetic never reaches it. Lanes are
// independent, so each lane's bits are its world's scalar bits
// (tests/box2d/box2d23_lockstep_test.cpp).
#pragma once
#include <box2d/b2_math.h>
#include <box2d/b2_time_step.h>

#include "envs/box2d/box2d23_revolute_joint.hpp"

namespace erts::envs::box2d {

inline constexpr int kRevoluteLanes23 = 8;

// True if this CPU runs the lanes (AVX2).
bool revolute_lanes23_supported();

// The bodies rows join, numbered in order of first appearance (row 0's A, row 0's B, row 1's
// A, ...): slot_a[j], slot_b[j] for row j; `slots` of them. Worlds whose rows give the same
// numbering (the same rows sharing the same bodies) can share lanes.
struct RowSlots23 {
  static constexpr int kMaxRows = 8;
  int rows = 0, slots = 0;
  int slot_a[kMaxRows], slot_b[kMaxRows];
  b2Velocity* body[2 * kMaxRows];  // each slot's body, in this world's island
  bool same_shape(const RowSlots23& o) const;
};
// False if the world has more than RowSlots23::kMaxRows rows.
bool row_slots23(const RevoluteRow23* rows, int row_count, RowSlots23& out);

// Runs `iterations` velocity iterations over `n` (1..kRevoluteLanes23) worlds of one row shape
// (slots[k].same_shape(slots[0])): each iteration the rows of every world, then
// contacts(context), which runs every world's contact iteration on its island's velocities.
// The rows' accumulated impulses are written back to rows[k] at the end; every velocity is in
// its island's array before each call of contacts and at the end.
using Contacts23 = void (*)(void* context);
void solve_revolute_lanes23(RevoluteRow23* const* rows, const RowSlots23* slots, int n,
                            int iterations, Contacts23 contacts, void* context);

}  // namespace erts::envs::box2d
