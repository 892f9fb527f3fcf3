// b2World::Step of Box2D 2.4.1 without its phase timers (see box2d23_step.hpp).
#include "envs/box2d/box2d23_step.hpp"

#include "envs/box2d/box2d23_island_frame.hpp"

#include <box2d/b2_timer.h>
#include <box2d/box2d.h>

#include <atomic>
#include <optional>

namespace erts::envs::box2d {

namespace {
std::atomic<std::uint64_t> g_step_calls{0};
std::atomic<bool> g_time_steps{false};
}  // namespace

std::uint64_t box2d23_step_calls() { return g_step_calls.load(std::memory_order_relaxed); }

void time_box2d_steps(bool on) { g_time_steps.store(on, std::memory_order_relaxed); }

}  // namespace erts::envs::box2d

void b2World::Step(float dt, int32 velocityIterations, int32 positionIterations) {
  erts::envs::box2d::WorldLockstep23* const lock = erts::envs::box2d::lockstep_of(this);
  b2TimeStep step;
  // The whole step's time, for b2World::GetProfile(), only where it is asked for.
  const bool timed = erts::envs::box2d::g_time_steps.load(std::memory_order_relaxed);
  std::optional<b2Timer> stepTimer;
  if (timed) stepTimer.emplace();
  if (lock != nullptr && lock->pending) {
    // Stepped in lockstep (box2d23_lockstep.hpp): the first call stopped in Solve at its first
    // island's velocity iterations, which the group's driver has run; Solve resumes there.
    step = lock->step;
    stepTimer = lock->timer;
    Solve(step);
  } else {
    erts::envs::box2d::g_step_calls.fetch_add(1, std::memory_order_relaxed);

    // If new fixtures were added, we need to find the new contacts.
    if (m_newContacts) {
      m_contactManager.FindNewContacts();
      m_newContacts = false;
    }

    m_locked = true;

    step.dt = dt;
    step.velocityIterations = velocityIterations;
    step.positionIterations = positionIterations;
    if (dt > 0.0f)
      step.inv_dt = 1.0f / dt;
    else
      step.inv_dt = 0.0f;
    step.dtRatio = m_inv_dt0 * dt;
    step.warmStarting = m_warmStarting;

    // Update contacts. This is where some contacts are destroyed.
    m_contactManager.Collide();

    // Integrate velocities, solve velocity constraints, and integrate positions.
    if (m_stepComplete && step.dt > 0.0f) {
      Solve(step);
      if (lock != nullptr && lock->pending) {  // stopped at the velocity iterations
        lock->step = step;
        lock->timer = stepTimer;
        return;
      }
    }
  }

  // Handle TOI events.
  if (m_continuousPhysics && step.dt > 0.0f) SolveTOI(step);

  if (step.dt > 0.0f) m_inv_dt0 = step.inv_dt;

  if (m_clearForces) ClearForces();

  m_locked = false;

  m_profile.step = stepTimer ? stepTimer->GetMilliseconds() : 0.0f;
}
