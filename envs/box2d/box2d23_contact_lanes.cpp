// Several contact solvers' velocity iterations in vector lanes (ContactLanes23,
// box2d23_contact_solver.hpp): ContactSolver23::SolveVelocityConstraints, operation for
// operation in the same order, on one constraint index of up to 8 solvers at once. Hand-written
// on GCC's vector extensions (no Debian library solves Box2D's contacts in lanes); no FMA
// contraction (the attribute below; the build has no -ffast-math and no -march).
#include <algorithm>
#include <cstring>
#include <vector>

#include "envs/box2d/box2d23_contact_constraint.hpp"
#include "envs/box2d/box2d23_contact_solver.hpp"

namespace erts::envs::box2d {

namespace {
#define ERTS_LANES __attribute__((target("avx2"), optimize("fp-contract=off")))
// 32-byte aligned explicitly: outside an AVX function GCC aligns a 32-byte vector to 16 only,
// and the slots are filled outside the lanes' functions.
typedef float F8 __attribute__((vector_size(32), aligned(32)));
typedef int I8 __attribute__((vector_size(32), aligned(32)));
constexpr int kL = ContactLanes23::kLanes;
}  // namespace

struct alignas(32) ContactLanes23::Slot {
  ContactSolver23::Constraint* c[kL];  // null: the lane's solver has no constraint here
  I8 active, two;                      // a constraint; with two points
  F8 mA, iA, mB, iB, nx, ny, tx, ty, friction, tangentSpeed;
  F8 rAx[2], rAy[2], rBx[2], rBy[2], normalMass[2], tangentMass[2], bias[2];
  F8 normalImpulse[2], tangentImpulse[2];
  F8 Kexx, Kexy, Keyx, Keyy, Mexx, Mexy, Meyx, Meyy;
};

namespace {
thread_local std::vector<ContactLanes23::Slot> g_slots;  // kept between steps: no allocation once warm
}  // namespace

ContactLanes23::ContactLanes23(ContactSolver23* const* solvers, int n) : solvers_(solvers), n_(n) {
  for (int k = 0; k < n; ++k) slots_ = std::max(slots_, static_cast<int>(solvers[k]->count_));
  if (static_cast<int>(g_slots.size()) < slots_) g_slots.resize(static_cast<std::size_t>(slots_));
  for (int i = 0; i < slots_; ++i) {
    Slot& s = g_slots[static_cast<std::size_t>(i)];
    std::memset(static_cast<void*>(&s), 0, sizeof s);  // lanes without a constraint: zeros
    for (int k = 0; k < n; ++k) {
      if (i >= solvers[k]->count_) continue;
      ContactSolver23::Constraint& vc = solvers[k]->constraints_[i];
      s.c[k] = &vc;
      s.active[k] = -1;
      s.two[k] = vc.pointCount == 2 ? -1 : 0;
      s.mA[k] = vc.invMassA, s.iA[k] = vc.invIA, s.mB[k] = vc.invMassB, s.iB[k] = vc.invIB;
      s.nx[k] = vc.normal.x, s.ny[k] = vc.normal.y;
      const b2Vec2 tangent = b2Cross(vc.normal, 1.0f);
      s.tx[k] = tangent.x, s.ty[k] = tangent.y;
      s.friction[k] = vc.friction, s.tangentSpeed[k] = vc.tangentSpeed;
      for (int j = 0; j < vc.pointCount; ++j) {
        const ContactSolver23::Constraint::Point& p = vc.points[j];
        s.rAx[j][k] = p.rA.x, s.rAy[j][k] = p.rA.y, s.rBx[j][k] = p.rB.x, s.rBy[j][k] = p.rB.y;
        s.normalMass[j][k] = p.normalMass, s.tangentMass[j][k] = p.tangentMass;
        s.bias[j][k] = p.velocityBias;
        s.normalImpulse[j][k] = p.normalImpulse, s.tangentImpulse[j][k] = p.tangentImpulse;
      }
      s.Kexx[k] = vc.K.ex.x, s.Kexy[k] = vc.K.ex.y, s.Keyx[k] = vc.K.ey.x, s.Keyy[k] = vc.K.ey.y;
      s.Mexx[k] = vc.normalMass.ex.x, s.Mexy[k] = vc.normalMass.ex.y;
      s.Meyx[k] = vc.normalMass.ey.x, s.Meyy[k] = vc.normalMass.ey.y;
    }
  }
}

namespace {

struct Vel8 {
  F8 vAx, vAy, wA, vBx, vBy, wB;
};

// One constraint of every lane: SolveVelocityConstraints' loop body.
ERTS_LANES __attribute__((always_inline)) inline void solve_slot(ContactLanes23::Slot& s, Vel8& v) {
  F8 vAx = v.vAx, vAy = v.vAy, wA = v.wA, vBx = v.vBx, vBy = v.vBy, wB = v.wB;
  const F8 zero{};
  // Tangent constraints first: point 0 of every lane, point 1 where there are two.
  for (int j = 0; j < 2; ++j) {
    const F8 dvx = vBx + (-wB * s.rBy[j]) - vAx - (-wA * s.rAy[j]);
    const F8 dvy = vBy + wB * s.rBx[j] - vAy - wA * s.rAx[j];
    const F8 vt = (dvx * s.tx + dvy * s.ty) - s.tangentSpeed;
    F8 lambda = s.tangentMass[j] * (-vt);
    const F8 maxFriction = s.friction * s.normalImpulse[j];
    const F8 sum = s.tangentImpulse[j] + lambda;
    const F8 lo = sum < maxFriction ? sum : maxFriction;  // b2Min(a, high)
    const F8 neg = -maxFriction;
    const F8 newImpulse = neg > lo ? neg : lo;            // b2Max(low, .)
    lambda = newImpulse - s.tangentImpulse[j];
    const F8 Px = lambda * s.tx, Py = lambda * s.ty;
    const I8 on = j == 0 ? s.active : s.two;
    s.tangentImpulse[j] = on ? newImpulse : s.tangentImpulse[j];
    vAx = on ? vAx - s.mA * Px : vAx;
    vAy = on ? vAy - s.mA * Py : vAy;
    wA = on ? wA - s.iA * (s.rAx[j] * Py - s.rAy[j] * Px) : wA;
    vBx = on ? vBx + s.mB * Px : vBx;
    vBy = on ? vBy + s.mB * Py : vBy;
    wB = on ? wB + s.iB * (s.rBx[j] * Py - s.rBy[j] * Px) : wB;
  }

  // One point.
  F8 oAx, oAy, oA, oBx, oBy, oB, oImp0;
  {
    const F8 dvx = vBx + (-wB * s.rBy[0]) - vAx - (-wA * s.rAy[0]);
    const F8 dvy = vBy + wB * s.rBx[0] - vAy - wA * s.rAx[0];
    const F8 vn = dvx * s.nx + dvy * s.ny;
    F8 lambda = -s.normalMass[0] * (vn - s.bias[0]);
    const F8 sum = s.normalImpulse[0] + lambda;
    const F8 newImpulse = sum > zero ? sum : zero;  // b2Max(a, 0)
    lambda = newImpulse - s.normalImpulse[0];
    oImp0 = newImpulse;
    const F8 Px = lambda * s.nx, Py = lambda * s.ny;
    oAx = vAx - s.mA * Px;
    oAy = vAy - s.mA * Py;
    oA = wA - s.iA * (s.rAx[0] * Py - s.rAy[0] * Px);
    oBx = vBx + s.mB * Px;
    oBy = vBy + s.mB * Py;
    oB = wB + s.iB * (s.rBx[0] * Py - s.rBy[0] * Px);
  }

  // Two points: the block solver's first feasible case.
  F8 tAx, tAy, tA, tBx, tBy, tB, x_x, x_y;
  I8 solved;
  {
    const F8 ax = s.normalImpulse[0], ay = s.normalImpulse[1];
    const F8 dv1x = vBx + (-wB * s.rBy[0]) - vAx - (-wA * s.rAy[0]);
    const F8 dv1y = vBy + wB * s.rBx[0] - vAy - wA * s.rAx[0];
    const F8 dv2x = vBx + (-wB * s.rBy[1]) - vAx - (-wA * s.rAy[1]);
    const F8 dv2y = vBy + wB * s.rBx[1] - vAy - wA * s.rAx[1];
    const F8 vn1 = dv1x * s.nx + dv1y * s.ny;
    const F8 vn2 = dv2x * s.nx + dv2y * s.ny;
    F8 bx = vn1 - s.bias[0];
    F8 by = vn2 - s.bias[1];
    const F8 Kax = s.Kexx * ax + s.Keyx * ay, Kay = s.Kexy * ax + s.Keyy * ay;  // b2Mul(K, a)
    bx = bx - Kax;
    by = by - Kay;
    const F8 x1x = -(s.Mexx * bx + s.Meyx * by), x1y = -(s.Mexy * bx + s.Meyy * by);
    const F8 x2x = -s.normalMass[0] * bx;
    const F8 x3y = -s.normalMass[1] * by;
    const I8 c1 = (x1x >= zero) & (x1y >= zero);
    const I8 c2 = (x2x >= zero) & (s.Kexy * x2x + by >= zero);
    const I8 c3 = (x3y >= zero) & (s.Keyx * x3y + bx >= zero);
    const I8 c4 = (bx >= zero) & (by >= zero);
    x_x = c1 ? x1x : c2 ? x2x : zero;  // case 3 and 4: x.x = 0
    x_y = c1 ? x1y : c2 ? zero : c3 ? x3y : zero;
    solved = c1 | c2 | c3 | c4;
    const F8 dx = x_x - ax, dy = x_y - ay;
    const F8 P1x = dx * s.nx, P1y = dx * s.ny, P2x = dy * s.nx, P2y = dy * s.ny;
    const F8 Sx = P1x + P2x, Sy = P1y + P2y;
    tAx = vAx - s.mA * Sx;
    tAy = vAy - s.mA * Sy;
    tA = wA - s.iA * ((s.rAx[0] * P1y - s.rAy[0] * P1x) + (s.rAx[1] * P2y - s.rAy[1] * P2x));
    tBx = vBx + s.mB * Sx;
    tBy = vBy + s.mB * Sy;
    tB = wB + s.iB * ((s.rBx[0] * P1y - s.rBy[0] * P1x) + (s.rBx[1] * P2y - s.rBy[1] * P2x));
  }

  const I8 one = s.active & ~s.two, two = s.two & solved;
  s.normalImpulse[0] = one ? oImp0 : two ? x_x : s.normalImpulse[0];
  s.normalImpulse[1] = two ? x_y : s.normalImpulse[1];
  v.vAx = one ? oAx : two ? tAx : vAx;
  v.vAy = one ? oAy : two ? tAy : vAy;
  v.wA = one ? oA : two ? tA : wA;
  v.vBx = one ? oBx : two ? tBx : vBx;
  v.vBy = one ? oBy : two ? tBy : vBy;
  v.wB = one ? oB : two ? tB : wB;
}

ERTS_LANES void iterate_slots(ContactLanes23::Slot* slots, int count, int n) {
  for (int i = 0; i < count; ++i) {
    ContactLanes23::Slot& s = slots[i];
    Vel8 v{};
    for (int k = 0; k < n; ++k) {
      if (s.c[k] == nullptr) continue;
      const b2Velocity& a = *s.c[k]->velA;
      const b2Velocity& b = *s.c[k]->velB;
      v.vAx[k] = a.v.x, v.vAy[k] = a.v.y, v.wA[k] = a.w;
      v.vBx[k] = b.v.x, v.vBy[k] = b.v.y, v.wB[k] = b.w;
    }
    solve_slot(s, v);
    for (int k = 0; k < n; ++k) {
      if (s.c[k] == nullptr) continue;
      b2Velocity& a = *s.c[k]->velA;
      b2Velocity& b = *s.c[k]->velB;
      a.v.x = v.vAx[k], a.v.y = v.vAy[k], a.w = v.wA[k];
      b.v.x = v.vBx[k], b.v.y = v.vBy[k], b.w = v.wB[k];
    }
  }
}

}  // namespace

void ContactLanes23::iterate() { iterate_slots(g_slots.data(), slots_, n_); }

void ContactLanes23::finish() {
  for (int i = 0; i < slots_; ++i) {
    const Slot& s = g_slots[static_cast<std::size_t>(i)];
    for (int k = 0; k < n_; ++k) {
      if (s.c[k] == nullptr) continue;
      for (int j = 0; j < s.c[k]->pointCount; ++j) {
        s.c[k]->points[j].normalImpulse = s.normalImpulse[j][k];
        s.c[k]->points[j].tangentImpulse = s.tangentImpulse[j][k];
      }
    }
  }
}

}  // namespace erts::envs::box2d
