// The revolute rows of several worlds in vector lanes (see box2d23_revolute_lanes.hpp).
// Hand-written on GCC's vector extensions: no Debian library solves Box2D's rows in lanes.
// Built without contraction into FMA (a lane must round as the scalar row does): the GCC
// attribute below, and the build's flags (no -ffast-math, no -march).
#include "envs/box2d/box2d23_revolute_lanes.hpp"

#include <cstring>

namespace erts::envs::box2d {

bool RowSlots23::same_shape(const RowSlots23& o) const {
  if (rows != o.rows || slots != o.slots) return false;
  for (int j = 0; j < rows; ++j)
    if (slot_a[j] != o.slot_a[j] || slot_b[j] != o.slot_b[j]) return false;
  return true;
}

bool row_slots23(const RevoluteRow23* rows, int row_count, RowSlots23& out) {
  if (row_count > RowSlots23::kMaxRows) return false;
  out.rows = row_count;
  out.slots = 0;
  auto slot_of = [&](b2Velocity* v) {
    for (int s = 0; s < out.slots; ++s)
      if (out.body[s] == v) return s;
    out.body[out.slots] = v;
    return out.slots++;
  };
  for (int j = 0; j < row_count; ++j) {
    out.slot_a[j] = slot_of(rows[j].velA);
    out.slot_b[j] = slot_of(rows[j].velB);
  }
  return true;
}

bool revolute_lanes23_supported() {
  static const bool ok = __builtin_cpu_supports("avx2");
  return ok;
}

namespace {

#define ERTS_LANES __attribute__((target("avx2"), optimize("fp-contract=off")))
typedef float F8 __attribute__((vector_size(32), aligned(32)));  // (box2d23_contact_lanes.cpp)
typedef int I8 __attribute__((vector_size(32), aligned(32)));

// A row of every lane, as RevoluteRow23 holds it (masks: -1 where true).
struct Row8 {
  F8 mA, mB, iA, iB, rAx, rAy, rBx, rBy, speed, axial, maxI;
  I8 motor, limit, equal, lower;
  F8 exx, exy, exz, eyx, eyy, eyz, ezx, ezy, ezz, invDet, ecx, ecy, ecz, invDet22;
  F8 ix, iy, iz, im;
};
struct Body8 {
  F8 vx, vy, w;
};

// solve_revolute_row23 in lanes: the same operations in the same order, each branch a select.
ERTS_LANES __attribute__((always_inline)) inline void solve_row8(Row8& r, Body8& A, Body8& B) {
  const F8 vAx = A.vx, vAy = A.vy, vBx = B.vx, vBy = B.vy;
  F8 wA = A.w, wB = B.w;
  {  // Motor: Cdot = wB - wA - speed; impulse = -axialMass * Cdot; the clamp of 2.3's b2Clamp.
    const F8 Cdot = wB - wA - r.speed;
    F8 impulse = -r.axial * Cdot;
    const F8 old = r.im;
    const F8 sum = r.im + impulse;
    const F8 lo = sum < r.maxI ? sum : r.maxI;       // b2Min(a, high)
    const F8 neg = -r.maxI;
    const F8 clamped = neg > lo ? neg : lo;           // b2Max(low, .)
    impulse = clamped - old;
    const I8 on = r.motor != 0;
    r.im = on ? clamped : r.im;
    wA = on ? wA - r.iA * impulse : wA;
    wB = on ? wB + r.iB * impulse : wB;
  }
  // Cdot1 = vB + b2Cross(wB, rB) - vA - b2Cross(wA, rA), with b2Cross(s, a) = (-s a.y, s a.x).
  const F8 c1x = vBx + (-wB * r.rBy) - vAx - (-wA * r.rAy);
  const F8 c1y = vBy + wB * r.rBx - vAy - wA * r.rAx;

  // The point constraint alone: impulse = solve22(mass, invDet22, -Cdot).
  const F8 bx = -c1x, by = -c1y;
  const F8 px = r.invDet22 * (r.eyy * bx - r.eyx * by);
  const F8 py = r.invDet22 * (r.exx * by - r.exy * bx);

  // The limit block: impulse = -solve33(mass, factors33, (Cdot1, Cdot2)).
  const F8 c2 = wB - wA;
  const F8 sx = r.invDet * (c1x * r.ecx + c1y * r.ecy + c2 * r.ecz);
  const F8 kx = c1y * r.ezz - c2 * r.ezy, ky = c2 * r.ezx - c1x * r.ezz, kz = c1x * r.ezy - c1y * r.ezx;
  const F8 sy = r.invDet * (r.exx * kx + r.exy * ky + r.exz * kz);
  const F8 qx = r.eyy * c2 - r.eyz * c1y, qy = r.eyz * c1x - r.eyx * c2, qz = r.eyx * c1y - r.eyy * c1x;
  const F8 sz = r.invDet * (r.exx * qx + r.exy * qy + r.exz * qz);
  const F8 lx3 = -sx, ly3 = -sy, lz3 = -sz;
  const F8 new_z = r.iz + lz3;
  const I8 release = (r.equal == 0) & (r.lower != 0 ? new_z < 0.0f : new_z > 0.0f);
  // Released: rhs = -Cdot1 + acc_z * (ez.x, ez.y); reduced = solve22(mass, invDet22, rhs).
  const F8 hx = -c1x + r.iz * r.ezx, hy = -c1y + r.iz * r.ezy;
  const F8 rx = r.invDet22 * (r.eyy * hx - r.eyx * hy);
  const F8 ry = r.invDet22 * (r.exx * hy - r.exy * hx);
  const F8 lx = release ? rx : lx3, ly = release ? ry : ly3, lz = release ? -r.iz : lz3;
  const F8 acc_x = r.ix + lx, acc_y = r.iy + ly;
  const F8 acc_z = release ? F8{} : r.iz + lz3;
  // The limit block's velocities: P = (impulse.x, impulse.y).
  const F8 LvAx = vAx - r.mA * lx, LvAy = vAy - r.mA * ly;
  const F8 LwA = wA - r.iA * ((r.rAx * ly - r.rAy * lx) + lz);
  const F8 LvBx = vBx + r.mB * lx, LvBy = vBy + r.mB * ly;
  const F8 LwB = wB + r.iB * ((r.rBx * ly - r.rBy * lx) + lz);
  // The point constraint's.
  const F8 PvAx = vAx - r.mA * px, PvAy = vAy - r.mA * py;
  const F8 PwA = wA - r.iA * (r.rAx * py - r.rAy * px);
  const F8 PvBx = vBx + r.mB * px, PvBy = vBy + r.mB * py;
  const F8 PwB = wB + r.iB * (r.rBx * py - r.rBy * px);

  const I8 lim = r.limit != 0;
  r.ix = lim ? acc_x : r.ix + px;
  r.iy = lim ? acc_y : r.iy + py;
  r.iz = lim ? acc_z : r.iz;
  A.vx = lim ? LvAx : PvAx;
  A.vy = lim ? LvAy : PvAy;
  A.w = lim ? LwA : PwA;
  B.vx = lim ? LvBx : PvBx;
  B.vy = lim ? LvBy : PvBy;
  B.w = lim ? LwB : PwB;
}

}  // namespace

ERTS_LANES void solve_revolute_lanes23(RevoluteRow23* const* rows, const RowSlots23* slots, int n,
                                       int iterations, Contacts23 contacts, void* context) {
  const int R = slots[0].rows, S = slots[0].slots;
  Row8 row[RowSlots23::kMaxRows];
  Body8 body[2 * RowSlots23::kMaxRows];
  std::memset(static_cast<void*>(row), 0, sizeof row);  // unused lanes compute on zeros
  std::memset(static_cast<void*>(body), 0, sizeof body);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < R; ++j) {
      const RevoluteRow23& q = rows[k][j];
      Row8& o = row[j];
      o.mA[k] = q.mA, o.mB[k] = q.mB, o.iA[k] = q.iA, o.iB[k] = q.iB;
      o.rAx[k] = q.rA.x, o.rAy[k] = q.rA.y, o.rBx[k] = q.rB.x, o.rBy[k] = q.rB.y;
      o.speed[k] = q.motorSpeed, o.axial[k] = q.axialMass, o.maxI[k] = q.maxImpulse;
      o.motor[k] = q.motor ? -1 : 0;
      o.limit[k] = q.limit ? -1 : 0;
      o.equal[k] = q.state == RevoluteLimit23::kEqual ? -1 : 0;
      o.lower[k] = q.state == RevoluteLimit23::kAtLower ? -1 : 0;
      o.exx[k] = q.mass.ex.x, o.exy[k] = q.mass.ex.y, o.exz[k] = q.mass.ex.z;
      o.eyx[k] = q.mass.ey.x, o.eyy[k] = q.mass.ey.y, o.eyz[k] = q.mass.ey.z;
      o.ezx[k] = q.mass.ez.x, o.ezy[k] = q.mass.ez.y, o.ezz[k] = q.mass.ez.z;
      o.invDet[k] = q.factors33.inv_det;
      o.ecx[k] = q.factors33.ey_cross_ez.x, o.ecy[k] = q.factors33.ey_cross_ez.y;
      o.ecz[k] = q.factors33.ey_cross_ez.z;
      o.invDet22[k] = q.invDet22;
      o.ix[k] = q.impulse.x, o.iy[k] = q.impulse.y, o.iz[k] = q.impulse.z, o.im[k] = q.motorImpulse;
    }
  auto gather = [&] {
    for (int k = 0; k < n; ++k)
      for (int s = 0; s < S; ++s) {
        const b2Velocity& v = *slots[k].body[s];
        body[s].vx[k] = v.v.x, body[s].vy[k] = v.v.y, body[s].w[k] = v.w;
      }
  };
  auto scatter = [&] {
    for (int k = 0; k < n; ++k)
      for (int s = 0; s < S; ++s) {
        b2Velocity& v = *slots[k].body[s];
        v.v.x = body[s].vx[k], v.v.y = body[s].vy[k], v.w = body[s].w[k];
      }
  };
  gather();
  for (int i = 0; i < iterations; ++i) {
    for (int j = 0; j < R; ++j) solve_row8(row[j], body[slots[0].slot_a[j]], body[slots[0].slot_b[j]]);
    scatter();
    contacts(context);
    gather();
  }
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < R; ++j) {
      RevoluteRow23& q = rows[k][j];
      q.impulse = b2Vec3(row[j].ix[k], row[j].iy[k], row[j].iz[k]);
      q.motorImpulse = row[j].im[k];
    }
}

}  // namespace erts::envs::box2d
