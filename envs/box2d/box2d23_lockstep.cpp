// Several worlds' steps in lockstep (see box2d23_lockstep.hpp).
#include "envs/box2d/box2d23_lockstep.hpp"

#include <box2d/box2d.h>

#include <atomic>
#include <memory>
#include <vector>

#include "envs/box2d/box2d23_island_frame.hpp"
#include "envs/box2d/box2d23_revolute_lanes.hpp"

namespace erts::envs::box2d {

namespace {
std::atomic<std::uint64_t> g_laned_steps{0};

// The group being stepped on this thread (b2World::Step and Solve look their world up in it).
// (A record holds a contact solver, which does not move: the group holds pointers.)
thread_local std::span<const std::unique_ptr<WorldLockstep23>> g_group;

struct GroupScope {
  explicit GroupScope(std::span<const std::unique_ptr<WorldLockstep23>> g) { g_group = g; }
  ~GroupScope() { g_group = {}; }
};
}  // namespace

std::uint64_t box2d23_laned_steps() { return g_laned_steps.load(std::memory_order_relaxed); }

WorldLockstep23* lockstep_of(const b2World* world) {
  for (const auto& w : g_group)
    if (w->world == world) return w.get();
  return nullptr;
}

void step_worlds_in_lockstep23(std::span<b2World* const> worlds, float dt, int32 velocity_iterations,
                               int32 position_iterations, Lanes23 lanes) {
  thread_local std::vector<std::unique_ptr<WorldLockstep23>> records;
  while (records.size() < worlds.size()) records.push_back(std::make_unique<WorldLockstep23>());
  const std::span<const std::unique_ptr<WorldLockstep23>> group(records.data(), worlds.size());
  for (std::size_t k = 0; k < worlds.size(); ++k) {
    WorldLockstep23& w = *group[k];
    w.world = worlds[k];
    w.may_stop = true;
    w.pending = false;
    w.iterated = false;
  }
  const GroupScope scope(group);
  // Each world's step up to its first island's velocity iterations (or whole, if it has no
  // island of rows alone).
  for (b2World* w : worlds) w->Step(dt, velocity_iterations, position_iterations);

  // The stopped islands' iterations: rows and contacts in lanes where a group of worlds has one
  // row shape; any other world runs its own when its Step resumes.
  // (The scratch is the thread's, kept between calls: a step allocates nothing once warm.)
  thread_local std::vector<WorldLockstep23*> pending;
  thread_local std::vector<RowSlots23> slots;
  thread_local std::vector<RevoluteRow23*> rows;
  thread_local std::vector<RevoluteRow23> scratch;
  pending.clear();
  for (const auto& w : group)
    if (w->pending) pending.push_back(w.get());
  slots.resize(pending.size());
  rows.resize(pending.size());
  if (lanes == Lanes23::automatic && revolute_lanes23_supported()) {
    // Row arrays: JointRow23 interleaves a flag with each row, so copy the rows out.
    std::size_t total = 0;
    for (WorldLockstep23* w : pending) total += static_cast<std::size_t>(w->frame.jointCount);
    scratch.resize(total);
    std::size_t at = 0;
    for (std::size_t p = 0; p < pending.size(); ++p) {
      const SolveFrame23& f = pending[p]->frame;
      rows[p] = scratch.data() + at;
      for (int32 j = 0; j < f.jointCount; ++j) rows[p][j] = f.jointRows[j].row;
      at += static_cast<std::size_t>(f.jointCount);
      if (f.jointCount == 0 || !row_slots23(rows[p], f.jointCount, slots[p])) slots[p].rows = -1;
    }
    // Lane groups: consecutive pending worlds of one shape, up to kRevoluteLanes23 each.
    for (std::size_t p = 0; p < pending.size();) {
      if (slots[p].rows < 0) {
        ++p;
        continue;
      }
      std::size_t q = p + 1;
      while (q < pending.size() && q - p < kRevoluteLanes23 && slots[q].rows >= 0 &&
             slots[q].same_shape(slots[p]))
        ++q;
      if (q - p >= 2) {
        // The group's contact solvers, their constraints in lanes too.
        ContactSolver23* solvers[kRevoluteLanes23];
        for (std::size_t r = p; r < q; ++r) solvers[r - p] = &*pending[r]->frame.contacts;
        ContactLanes23 contact_lanes(solvers, static_cast<int>(q - p));
        solve_revolute_lanes23(
            rows.data() + p, slots.data() + p, static_cast<int>(q - p),
            pending[p]->step.velocityIterations,
            [](void* context) { static_cast<ContactLanes23*>(context)->iterate(); }, &contact_lanes);
        contact_lanes.finish();
        for (std::size_t r = p; r < q; ++r) {
          SolveFrame23& f = pending[r]->frame;
          for (int32 j = 0; j < f.jointCount; ++j) f.jointRows[j].row = rows[r][j];
          pending[r]->iterated = true;
        }
        g_laned_steps.fetch_add(q - p, std::memory_order_relaxed);
      }
      p = q;
    }
  }
  // Every stopped step, finished (a world whose rows were not in lanes runs its own iterations).
  for (WorldLockstep23* w : pending) w->world->Step(dt, velocity_iterations, position_iterations);
}

}  // namespace erts::envs::box2d
