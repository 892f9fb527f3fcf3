// Box2D 2.3.10's b2World::SolveTOI and what it needs, interposing Box2D 2.4's (see
// box2d23_toi.hpp). Sources followed: pybox2d 2.3.10 Box2D/Dynamics/b2World.cpp (SolveTOI),
// b2Island.cpp (SolveTOI, Report), Common/b2Math.h (b2Sweep::Advance) and b2Body.h (Advance,
// SetAwake); the contact solver is box2d23_contact_solver's.
#include "envs/box2d/box2d23_toi.hpp"

#include "envs/box2d/box2d23_contact_solver.hpp"

#include <box2d/box2d.h>
#include <box2d/b2_time_of_impact.h>

#include <atomic>
#include <cmath>

namespace erts::envs::box2d {

namespace {

std::atomic<std::uint64_t> g_solve_toi_calls{0};

// b2Sweep::Advance of Box2D 2.3 (2.4: c0 += beta * (c - c0), a0 += beta * (a - a0)).
void advance_sweep_23(b2Sweep& s, float alpha) {
  const float beta = (alpha - s.alpha0) / (1.0f - s.alpha0);
  s.c0 = (1.0f - beta) * s.c0 + beta * s.c;
  s.a0 = (1.0f - beta) * s.a0 + beta * s.a;
  s.alpha0 = alpha;
}

}  // namespace

// toi_surely_apart (box2d23_toi.hpp): b2TimeOfImpact cannot report e_touching for a static
// fixture (its AABB, `still`) and a moving proxy when their core shapes stay farther apart, along
// x or along y, than the TOI's target separation plus tolerance (and 0.01 more, far above float
// rounding) over the whole sweep: e_touching needs b2Distance's distance at some time of the
// sweeps, or the separation along the closest features' axis there (no smaller), to fall under
// target + tolerance. Where the moving proxy can be: its centre moves along the segment c0 c, and
// a vertex at q from the centre turns by at most |a - a0| about it, so it stays within
// |q| |a - a0| of c(t) + R(a0) q (and always within |q| of c(t)).
bool toi_surely_apart(const b2AABB& still, const b2DistanceProxy& proxy, const b2Sweep& s,
                      float radii) {
  const float target = b2Max(b2_linearSlop, radii - 3.0f * b2_linearSlop);
  const float gap = target + 0.25f * b2_linearSlop + 0.01f;
  const auto apart = [&](const b2Vec2& lo, const b2Vec2& hi) {
    return still.lowerBound.x - hi.x > gap || lo.x - still.upperBound.x > gap ||
           still.lowerBound.y - hi.y > gap || lo.y - still.upperBound.y > gap;
  };
  float r2 = 0.0f;
  for (int32 i = 0; i < proxy.m_count; ++i) {
    const b2Vec2 q = proxy.m_vertices[i] - s.localCenter;
    r2 = b2Max(r2, b2Dot(q, q));
  }
  const float r = std::sqrt(r2);
  const b2Vec2 cmin = b2Min(s.c0, s.c), cmax = b2Max(s.c0, s.c);
  // First without the rotation: every vertex stays within r of the centre.
  if (apart(cmin - b2Vec2(r, r), cmax + b2Vec2(r, r))) return true;
  const b2Rot r0(s.a0);
  b2Vec2 lo(b2_maxFloat, b2_maxFloat), hi(-b2_maxFloat, -b2_maxFloat);
  for (int32 i = 0; i < proxy.m_count; ++i) {
    const b2Vec2 p = b2Mul(r0, proxy.m_vertices[i] - s.localCenter);
    lo = b2Min(lo, p);
    hi = b2Max(hi, p);
  }
  const float bulge = r * b2Abs(s.a - s.a0);
  return apart(cmin + lo - b2Vec2(bulge, bulge), cmax + hi + b2Vec2(bulge, bulge));
}

std::uint64_t box2d23_solve_toi_calls() { return g_solve_toi_calls.load(std::memory_order_relaxed); }

}  // namespace erts::envs::box2d

// Box2D 2.3.10 b2World::SolveTOI with its b2Island (capacity 2 * b2_maxTOIContacts bodies,
// b2_maxTOIContacts contacts, no joints) and b2Island::SolveTOI inlined as local arrays.
void b2World::SolveTOI(const b2TimeStep& step) {
  using erts::envs::box2d::ContactSolver23;
  using erts::envs::box2d::integrate_position23;
  using erts::envs::box2d::advance_sweep_23;
  erts::envs::box2d::g_solve_toi_calls.fetch_add(1, std::memory_order_relaxed);

  // b2Body::Advance of 2.3 (2.4's differs only by its b2Sweep::Advance).
  auto advance_body = [](b2Body* b, float alpha) {
    advance_sweep_23(b->m_sweep, alpha);
    b->m_sweep.c = b->m_sweep.c0;
    b->m_sweep.a = b->m_sweep.a0;
    b->m_xf.q.Set(b->m_sweep.a);
    b->m_xf.p = b->m_sweep.c - b2Mul(b->m_xf.q, b->m_sweep.localCenter);
  };
  // b2Body::SetAwake(true) of 2.3: wakes a sleeping body, leaves an awake one's sleep timer (2.4
  // restarts it). A 2.4 static body is never awake and stays so, as 2.4's SetAwake keeps it.
  auto set_awake = [](b2Body* b) {
    if (b->m_type == b2_staticBody) return;
    if ((b->m_flags & b2Body::e_awakeFlag) == 0) {
      b->m_flags |= b2Body::e_awakeFlag;
      b->m_sleepTime = 0.0f;
    }
  };

  constexpr int32 kBodyCapacity = 2 * b2_maxTOIContacts;
  constexpr int32 kContactCapacity = b2_maxTOIContacts;
  b2Body* islandBodies[kBodyCapacity];
  b2Contact* islandContacts[kContactCapacity];
  int32 bodyCount = 0;
  int32 contactCount = 0;
  auto add_body = [&](b2Body* b) {
    b->m_islandIndex = bodyCount;
    islandBodies[bodyCount++] = b;
  };
  b2ContactListener* const listener = m_contactManager.m_contactListener;

  if (m_stepComplete) {
    for (b2Body* b = m_bodyList; b; b = b->m_next) {
      b->m_flags &= ~b2Body::e_islandFlag;
      b->m_sweep.alpha0 = 0.0f;
    }
    for (b2Contact* c = m_contactManager.m_contactList; c; c = c->m_next) {
      // Invalidate TOI
      c->m_flags &= ~(b2Contact::e_toiFlag | b2Contact::e_islandFlag);
      c->m_toiCount = 0;
      c->m_toi = 1.0f;
    }
  }

  // Find TOI events and solve them.
  for (;;) {
    // Find the first TOI.
    b2Contact* minContact = nullptr;
    float minAlpha = 1.0f;

    for (b2Contact* c = m_contactManager.m_contactList; c; c = c->m_next) {
      if (c->IsEnabled() == false) continue;
      if (c->m_toiCount > b2_maxSubSteps) continue;  // prevent excessive sub-stepping

      float alpha = 1.0f;
      if (c->m_flags & b2Contact::e_toiFlag) {
        alpha = c->m_toi;  // valid cached TOI
      } else {
        b2Fixture* fA = c->GetFixtureA();
        b2Fixture* fB = c->GetFixtureB();
        if (fA->IsSensor() || fB->IsSensor()) continue;

        b2Body* bA = fA->GetBody();
        b2Body* bB = fB->GetBody();
        const b2BodyType typeA = bA->m_type;
        const b2BodyType typeB = bB->m_type;

        const bool activeA = bA->IsAwake() && typeA != b2_staticBody;
        const bool activeB = bB->IsAwake() && typeB != b2_staticBody;
        // Is at least one body active (awake and dynamic or kinematic)?
        if (activeA == false && activeB == false) continue;

        const bool collideA = bA->IsBullet() || typeA != b2_dynamicBody;
        const bool collideB = bB->IsBullet() || typeB != b2_dynamicBody;
        // Are these two non-bullet dynamic bodies?
        if (collideA == false && collideB == false) continue;

        // Put the sweeps onto the same time interval.
        float alpha0 = bA->m_sweep.alpha0;
        if (bA->m_sweep.alpha0 < bB->m_sweep.alpha0) {
          alpha0 = bB->m_sweep.alpha0;
          advance_sweep_23(bA->m_sweep, alpha0);
        } else if (bB->m_sweep.alpha0 < bA->m_sweep.alpha0) {
          alpha0 = bA->m_sweep.alpha0;
          advance_sweep_23(bB->m_sweep, alpha0);
        }

        // Compute the time of impact in interval [0, minTOI].
        b2TOIInput input;
        input.proxyA.Set(fA->GetShape(), c->GetChildIndexA());
        input.proxyB.Set(fB->GetShape(), c->GetChildIndexB());
        input.sweepA = bA->m_sweep;
        input.sweepB = bB->m_sweep;
        input.tMax = 1.0f;

        // Shortcut: a moving shape that surely stays away from a static one gives a state
        // other than e_touching, that is alpha 1, without b2TimeOfImpact (which would change
        // nothing else than libbox2d's TOI statistics and timers).
        const float radii = input.proxyA.m_radius + input.proxyB.m_radius;
        const bool apart =
            typeA == b2_staticBody && typeB != b2_staticBody
                ? erts::envs::box2d::toi_surely_apart(fA->GetAABB(c->GetChildIndexA()), input.proxyB,
                                                  input.sweepB, radii)
            : typeB == b2_staticBody && typeA != b2_staticBody
                ? erts::envs::box2d::toi_surely_apart(fB->GetAABB(c->GetChildIndexB()), input.proxyA,
                                                  input.sweepA, radii)
                : false;
        if (apart) {
          alpha = 1.0f;
        } else {
          b2TOIOutput output;
          b2TimeOfImpact(&output, &input);

          // Beta is the fraction of the remaining portion of the step.
          const float beta = output.t;
          if (output.state == b2TOIOutput::e_touching) {
            alpha = b2Min(alpha0 + (1.0f - alpha0) * beta, 1.0f);
          } else {
            alpha = 1.0f;
          }
        }
        c->m_toi = alpha;
        c->m_flags |= b2Contact::e_toiFlag;
      }

      if (alpha < minAlpha) {
        minContact = c;
        minAlpha = alpha;
      }
    }

    if (minContact == nullptr || 1.0f - 10.0f * b2_epsilon < minAlpha) {
      // No more TOI events. Done!
      m_stepComplete = true;
      break;
    }

    // Advance the bodies to the TOI.
    b2Body* bA = minContact->GetFixtureA()->GetBody();
    b2Body* bB = minContact->GetFixtureB()->GetBody();
    const b2Sweep backup1 = bA->m_sweep;
    const b2Sweep backup2 = bB->m_sweep;
    advance_body(bA, minAlpha);
    advance_body(bB, minAlpha);

    // The TOI contact likely has some new contact points.
    minContact->Update(listener);
    minContact->m_flags &= ~b2Contact::e_toiFlag;
    ++minContact->m_toiCount;

    // Is the contact solid?
    if (minContact->IsEnabled() == false || minContact->IsTouching() == false) {
      // Restore the sweeps.
      minContact->SetEnabled(false);
      bA->m_sweep = backup1;
      bB->m_sweep = backup2;
      bA->SynchronizeTransform();
      bB->SynchronizeTransform();
      continue;
    }

    set_awake(bA);
    set_awake(bB);

    // Build the island.
    bodyCount = 0;
    contactCount = 0;
    add_body(bA);
    add_body(bB);
    islandContacts[contactCount++] = minContact;

    bA->m_flags |= b2Body::e_islandFlag;
    bB->m_flags |= b2Body::e_islandFlag;
    minContact->m_flags |= b2Contact::e_islandFlag;

    // Get contacts on bodyA and bodyB.
    b2Body* const pair[2] = {bA, bB};
    for (b2Body* body : pair) {
      if (body->m_type != b2_dynamicBody) continue;
      for (b2ContactEdge* ce = body->m_contactList; ce; ce = ce->next) {
        if (bodyCount == kBodyCapacity) break;
        if (contactCount == kContactCapacity) break;

        b2Contact* contact = ce->contact;
        // Has this contact already been added to the island?
        if (contact->m_flags & b2Contact::e_islandFlag) continue;

        // Only add static, kinematic, or bullet bodies.
        b2Body* other = ce->other;
        if (other->m_type == b2_dynamicBody && body->IsBullet() == false &&
            other->IsBullet() == false)
          continue;

        // Skip sensors.
        if (contact->m_fixtureA->m_isSensor || contact->m_fixtureB->m_isSensor) continue;

        // Tentatively advance the body to the TOI.
        const b2Sweep backup = other->m_sweep;
        if ((other->m_flags & b2Body::e_islandFlag) == 0) advance_body(other, minAlpha);

        // Update the contact points.
        contact->Update(listener);

        // Was the contact disabled by the user? Are there contact points?
        if (contact->IsEnabled() == false || contact->IsTouching() == false) {
          other->m_sweep = backup;
          other->SynchronizeTransform();
          continue;
        }

        // Add the contact to the island.
        contact->m_flags |= b2Contact::e_islandFlag;
        islandContacts[contactCount++] = contact;

        // Has the other body already been added to the island?
        if (other->m_flags & b2Body::e_islandFlag) continue;

        // Add the other body to the island.
        other->m_flags |= b2Body::e_islandFlag;
        if (other->m_type != b2_staticBody) set_awake(other);
        add_body(other);
      }
    }

    b2TimeStep subStep;
    subStep.dt = (1.0f - minAlpha) * step.dt;
    subStep.inv_dt = 1.0f / subStep.dt;
    subStep.dtRatio = 1.0f;
    subStep.positionIterations = 20;
    subStep.velocityIterations = step.velocityIterations;
    subStep.warmStarting = false;

    // b2Island::SolveTOI(subStep, bA->m_islandIndex, bB->m_islandIndex).
    {
      const int32 toiIndexA = bA->m_islandIndex;
      const int32 toiIndexB = bB->m_islandIndex;
      b2Position positions[kBodyCapacity];
      b2Velocity velocities[kBodyCapacity];
      float invMass[kBodyCapacity];
      float invI[kBodyCapacity];
      b2Vec2 localCenter[kBodyCapacity];
      for (int32 i = 0; i < bodyCount; ++i) {
        const b2Body* b = islandBodies[i];
        positions[i].c = b->m_sweep.c;
        positions[i].a = b->m_sweep.a;
        velocities[i].v = b->m_linearVelocity;
        velocities[i].w = b->m_angularVelocity;
        invMass[i] = b->m_invMass;
        invI[i] = b->m_invI;
        localCenter[i] = b->m_sweep.localCenter;
      }
      int32 indexA[kContactCapacity];
      int32 indexB[kContactCapacity];
      for (int32 i = 0; i < contactCount; ++i) {
        indexA[i] = islandContacts[i]->m_fixtureA->m_body->m_islandIndex;
        indexB[i] = islandContacts[i]->m_fixtureB->m_body->m_islandIndex;
      }
      ContactSolver23 solver({subStep, islandContacts, contactCount, indexA, indexB, invMass, invI,
                              localCenter, positions, velocities, &m_stackAllocator});

      // Solve position constraints.
      for (int32 i = 0; i < subStep.positionIterations; ++i)
        if (solver.SolveTOIPositionConstraints(toiIndexA, toiIndexB)) break;

      // Leap of faith to new safe state.
      islandBodies[toiIndexA]->m_sweep.c0 = positions[toiIndexA].c;
      islandBodies[toiIndexA]->m_sweep.a0 = positions[toiIndexA].a;
      islandBodies[toiIndexB]->m_sweep.c0 = positions[toiIndexB].c;
      islandBodies[toiIndexB]->m_sweep.a0 = positions[toiIndexB].a;

      // No warm starting: the discrete solver applied the warm-start impulses.
      solver.InitializeVelocityConstraints();
      for (int32 i = 0; i < subStep.velocityIterations; ++i) solver.SolveVelocityConstraints();
      // The TOI impulses are not stored for warm starting (they can be quite large).

      const float h = subStep.dt;
      // Integrate positions.
      for (int32 i = 0; i < bodyCount; ++i) {
        integrate_position23(h, positions[i], velocities[i]);

        // Sync bodies.
        b2Body* body = islandBodies[i];
        body->m_sweep.c = positions[i].c;
        body->m_sweep.a = positions[i].a;
        body->m_linearVelocity = velocities[i].v;
        body->m_angularVelocity = velocities[i].w;
        body->SynchronizeTransform();
      }

      solver.Report(listener);
    }

    // Reset island flags and synchronize broad-phase proxies.
    for (int32 i = 0; i < bodyCount; ++i) {
      b2Body* body = islandBodies[i];
      body->m_flags &= ~b2Body::e_islandFlag;
      if (body->m_type != b2_dynamicBody) continue;
      body->SynchronizeFixtures();
      // Invalidate all contact TOIs on this displaced body.
      for (b2ContactEdge* ce = body->m_contactList; ce; ce = ce->next)
        ce->contact->m_flags &= ~(b2Contact::e_toiFlag | b2Contact::e_islandFlag);
    }

    // Commit fixture proxy movements to the broad-phase so that new contacts are created.
    // Also, some contacts can be destroyed.
    m_contactManager.FindNewContacts();

    if (m_subStepping) {
      m_stepComplete = false;
      break;
    }
  }
}
