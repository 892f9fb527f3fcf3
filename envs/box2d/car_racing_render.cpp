#include "envs/box2d/car_racing_render.hpp"
#include "envs/box2d/car_racing_text.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "envs/box2d/car_racing_physics.hpp"

namespace erts::envs::box2d {

using namespace car_racing;

namespace {

constexpr int kW = 1000, kH = 800;  // WINDOW_W, WINDOW_H
constexpr double kZoom = 2.7;
constexpr double kGrassDim = kPlayfield / 20.0;
const double kMaxShapeDim =
    std::max({kGrassDim, kTrackWidth, kTrackDetailStep}) * std::sqrt(2.0) * kZoom * kScale;
constexpr double kSize = 0.02;
constexpr double kWheelR = 27, kWheelW = 14;

using Pt = std::array<double, 2>;

// Ascending insertion sort of a few ints (qsort's result; std::sort on these small arrays trips
// GCC 12's -Warray-bounds false positive).
void sort_small(int* a, int n) {
  for (int i = 1; i < n; ++i) {
    const int v = a[i];
    int j = i - 1;
    while (j >= 0 && a[j] > v) {
      a[j + 1] = a[j];
      --j;
    }
    a[j + 1] = v;
  }
}

std::uint32_t rgb(int r, int g, int b) {
  return (std::uint32_t(r & 255) << 16) | (std::uint32_t(g & 255) << 8) | std::uint32_t(b & 255);
}

// pygame.math.Vector2(c).rotate_rad(angle) (math.c _vector2_rotate_helper, epsilon 1e-6).
Pt rotate_rad(Pt c, double angle) {
  constexpr double kTwoPi = 2. * std::numbers::pi;
  constexpr double kHalfPi = std::numbers::pi / 2;
  constexpr double eps = 1e-6;
  angle = std::fmod(angle, kTwoPi);
  if (angle < 0) angle += kTwoPi;
  if (std::fmod(angle + eps, kHalfPi) < 2 * eps) {
    switch (static_cast<int>((angle + eps) / kHalfPi)) {
      case 1: return {-c[1], c[0]};
      case 2: return {-c[0], -c[1]};
      case 3: return {c[1], -c[0]};
      default: return c;
    }
  }
  const double s = std::sin(angle), co = std::cos(angle);
  return {co * c[0] - s * c[1], s * c[0] + co * c[1]};
}

// The 1000x800 32-bit surface (XRGB8888: R << 16 | G << 8 | B, no alpha channel).
struct Canvas {
  std::vector<std::uint32_t> px = std::vector<std::uint32_t>(std::size_t(kW) * kH, 0u);
  std::uint32_t& at(int x, int y) { return px[std::size_t(y) * kW + std::size_t(x)]; }

  // SDL_gfx _putPixelAlpha, 32 bpp, DEFAULT_ALPHA_PIXEL_ROUTINE (unsigned wrap-around kept).
  void put_alpha(int x, int y, std::uint32_t color, std::uint32_t alpha) {
    if (x < 0 || x > kW - 1 || y < 0 || y > kH - 1) return;
    std::uint32_t& p = at(x, y);
    if (alpha == 255) {
      p = color;
      return;
    }
    const std::uint32_t dc = p;
    auto chan = [&](std::uint32_t mask, unsigned shift) {
      return ((dc & mask) + (((((color & mask) - (dc & mask)) >> shift) * alpha >> 8) << shift)) & mask;
    };
    p = chan(0xff0000u, 16) | chan(0xff00u, 8) | chan(0xffu, 0);
  }
  // hlineColor / vlineColor with an opaque colour: inclusive, clipped.
  void hline(int x1, int x2, int y, std::uint32_t color) {
    if (x1 > x2) std::swap(x1, x2);
    if (x2 < 0 || x1 > kW - 1 || y < 0 || y > kH - 1) return;
    x1 = std::max(x1, 0);
    x2 = std::min(x2, kW - 1);
    std::fill_n(&at(x1, y), x2 - x1 + 1, color);
  }
  void vline(int x, int y1, int y2, std::uint32_t color) {
    if (y1 > y2) std::swap(y1, y2);
    if (x < 0 || x > kW - 1 || y2 < 0 || y1 > kH - 1) return;
    y1 = std::max(y1, 0);
    y2 = std::min(y2, kH - 1);
    for (int y = y1; y <= y2; ++y) at(x, y) = color;
  }
};

// SDL_gfx _clipEncode / _clipLine (Cohen-Sutherland with a float slope, Sint16 coordinates).
constexpr int kClipLeft = 1, kClipRight = 2, kClipBottom = 4, kClipTop = 8;
int clip_encode(int x, int y) {
  int code = 0;
  if (x < 0) code |= kClipLeft;
  else if (x > kW - 1) code |= kClipRight;
  if (y < 0) code |= kClipTop;
  else if (y > kH - 1) code |= kClipBottom;
  return code;
}
bool clip_line(std::int16_t& x1, std::int16_t& y1, std::int16_t& x2, std::int16_t& y2) {
  const int left = 0, right = kW - 1, top = 0, bottom = kH - 1;
  while (true) {
    int code1 = clip_encode(x1, y1);
    int code2 = clip_encode(x2, y2);
    if (!(code1 | code2)) return true;
    if (code1 & code2) return false;
    if (!code1) {
      std::swap(x1, x2);
      std::swap(y1, y2);
      std::swap(code1, code2);
    }
    float m;
    if (x2 != x1)
      m = static_cast<float>(y2 - y1) / static_cast<float>(x2 - x1);
    else
      m = 1.0f;
    if (code1 & kClipLeft) {
      y1 = static_cast<std::int16_t>(y1 + static_cast<std::int16_t>(static_cast<float>(left - x1) * m));
      x1 = static_cast<std::int16_t>(left);
    } else if (code1 & kClipRight) {
      y1 = static_cast<std::int16_t>(y1 + static_cast<std::int16_t>(static_cast<float>(right - x1) * m));
      x1 = static_cast<std::int16_t>(right);
    } else if (code1 & kClipBottom) {
      if (x2 != x1) x1 = static_cast<std::int16_t>(x1 + static_cast<std::int16_t>(static_cast<float>(bottom - y1) / m));
      y1 = static_cast<std::int16_t>(bottom);
    } else if (code1 & kClipTop) {
      if (x2 != x1) x1 = static_cast<std::int16_t>(x1 + static_cast<std::int16_t>(static_cast<float>(top - y1) / m));
      y1 = static_cast<std::int16_t>(top);
    }
  }
}

// SDL_gfx _aalineColor(..., draw_endpoint = 0) with an opaque colour.
void aaline(Canvas& cv, std::int16_t x1, std::int16_t y1, std::int16_t x2, std::int16_t y2, std::uint32_t color) {
  if (!clip_line(x1, y1, x2, y2)) return;
  std::int32_t xx0 = x1, yy0 = y1, xx1 = x2, yy1 = y2;
  if (yy0 > yy1) {
    std::swap(yy0, yy1);
    std::swap(xx0, xx1);
  }
  int dx = xx1 - xx0;
  int dy = yy1 - yy0;
  if (dx == 0) {
    if (dy > 0) cv.vline(x1, yy0, yy0 + dy, color);
    else cv.put_alpha(x1, y1, color, 255);
    return;
  }
  if (dy == 0) {
    cv.hline(xx0, xx0 + dx, y1, color);
    return;
  }
  int xdir = 1;
  if (dx < 0) {
    xdir = -1;
    dx = -dx;
  }
  std::uint32_t erracc = 0;
  const unsigned intshift = 32 - 8;
  cv.put_alpha(x1, y1, color, 255);
  auto weighted = [&](int x, int y, std::uint32_t weight) { cv.put_alpha(x, y, color, (255u * weight) >> 8); };
  if (dy > dx) {
    const std::uint32_t erradj = static_cast<std::uint32_t>((dx << 16) / dy) << 16;
    int x0pxdir = xx0 + xdir;
    while (--dy) {
      const std::uint32_t erracctmp = erracc;
      erracc += erradj;
      if (erracc <= erracctmp) {
        xx0 = x0pxdir;
        x0pxdir += xdir;
      }
      yy0++;
      const std::uint32_t wgt = (erracc >> intshift) & 255;
      weighted(xx0, yy0, 255 - wgt);
      weighted(x0pxdir, yy0, wgt);
    }
  } else {
    const std::uint32_t erradj = static_cast<std::uint32_t>((dy << 16) / dx) << 16;
    int y0p1 = yy0 + 1;
    while (--dx) {
      const std::uint32_t erracctmp = erracc;
      erracc += erradj;
      if (erracc <= erracctmp) {
        yy0 = y0p1;
        y0p1++;
      }
      xx0 += xdir;
      const std::uint32_t wgt = (erracc >> intshift) & 255;
      weighted(xx0, yy0, 255 - wgt);
      weighted(xx0, y0p1, wgt);
    }
  }
}

// SDL_gfx filledPolygonColorMT with an opaque colour.
void gfx_filled_polygon(Canvas& cv, const std::int16_t* vx, const std::int16_t* vy, int n, std::uint32_t color) {
  int miny = vy[0], maxy = vy[0];
  for (int i = 1; i < n; i++) {
    if (vy[i] < miny) miny = vy[i];
    else if (vy[i] > maxy) maxy = vy[i];
  }
  int ints_buf[16] = {};
  // SDL_gfx scans every row from miny to maxy; the rows off the surface draw nothing (hline clips
  // them), so only the surface's rows are scanned: the same pixels (the playfield polygon spans
  // ~11,000 rows at full zoom, the surface 800).
  for (int y = std::max(miny, 0); y <= std::min(maxy, kH - 1); y++) {
    int ints = 0;
    for (int i = 0; i < n; i++) {
      const int ind1 = i ? i - 1 : n - 1, ind2 = i ? i : 0;
      int y1 = vy[ind1], y2 = vy[ind2], x1, x2;
      if (y1 < y2) {
        x1 = vx[ind1];
        x2 = vx[ind2];
      } else if (y1 > y2) {
        y2 = vy[ind1];
        y1 = vy[ind2];
        x2 = vx[ind1];
        x1 = vx[ind2];
      } else {
        continue;
      }
      if (((y >= y1) && (y < y2)) || ((y == maxy) && (y > y1) && (y <= y2)))
        // In 64 bits (SDL_gfx's int products never overflow at these coordinates: |y - y1| and
        // |x2 - x1| stay below 32768).
        ints_buf[ints++] = static_cast<int>(
            (std::int64_t(65536) * (y - y1)) / (y2 - y1) * (x2 - x1) + std::int64_t(65536) * x1);
    }
    sort_small(ints_buf, ints);
    for (int i = 0; i + 1 < ints; i += 2) {
      int xa = ints_buf[i] + 1;
      xa = (xa >> 16) + ((xa & 32768) >> 15);
      int xb = ints_buf[i + 1] - 1;
      xb = (xb >> 16) + ((xb & 32768) >> 15);
      cv.hline(static_cast<std::int16_t>(xa), static_cast<std::int16_t>(xb), y, color);
    }
  }
}

// CarRacing._draw_colored_polygon: rotate, zoom, translate; skip if no vertex is near the
// screen (clip); gfxdraw.aapolygon then gfxdraw.filled_polygon (coordinates to Sint16 by
// truncation).
void draw_colored_polygon(Canvas& cv, const Pt* poly, int n, std::uint32_t color, double zoom, Pt tr,
                          double angle, bool clip) {
  Pt p[8];
  bool near = !clip;
  for (int k = 0; k < n; ++k) {
    const Pt r = rotate_rad(poly[k], angle);
    p[k] = {r[0] * zoom + tr[0], r[1] * zoom + tr[1]};
    if ((-kMaxShapeDim <= p[k][0] && p[k][0] <= kW + kMaxShapeDim) &&
        (-kMaxShapeDim <= p[k][1] && p[k][1] <= kH + kMaxShapeDim))
      near = true;
  }
  if (!near) return;
  std::int16_t vx[8], vy[8];
  for (int k = 0; k < n; ++k) {
    vx[k] = static_cast<std::int16_t>(static_cast<long>(p[k][0]));
    vy[k] = static_cast<std::int16_t>(static_cast<long>(p[k][1]));
  }
  for (int k = 1; k < n; ++k) aaline(cv, vx[k - 1], vy[k - 1], vx[k], vy[k], color);
  aaline(cv, vx[n - 1], vy[n - 1], vx[0], vy[0], color);
  gfx_filled_polygon(cv, vx, vy, n, color);
}

// pygame.draw.polygon(surface, color, points) with width 0: draw.c draw_fillpoly as pygame
// 2.1.3-2.5.2 have it, in int arithmetic (points to int by truncation; each edge's intersection
// x1 + (y - y1) * (x2 - x1) / (y2 - y1) with C's integer division). pygame 2.6 computes the
// intersection in double and truncates the sum, which moves some edges of the car by a pixel;
// Gymnasium's recorded frames match the int version exactly.
void draw_fillpoly(Canvas& cv, const Pt* pts, int n, std::uint32_t color) {
  int px[8] = {}, py[8] = {};
  for (int k = 0; k < n; ++k) {
    px[k] = static_cast<int>(pts[k][0]);
    py[k] = static_cast<int>(pts[k][1]);
  }
  // drawhorzlineclipbounding: inclusive, clipped.
  auto hline = [&](int x1, int y, int x2) {
    if (y < 0 || y >= kH) return;
    if (x2 < x1) std::swap(x1, x2);
    x1 = std::max(x1, 0);
    x2 = std::min(x2, kW - 1);
    if (x2 < 0 || x1 >= kW) return;
    for (int x = x1; x <= x2; ++x) cv.at(x, y) = color;
  };
  int miny = py[0], maxy = py[0];
  for (int i = 1; i < n; i++) {
    miny = std::min(miny, py[i]);
    maxy = std::max(maxy, py[i]);
  }
  if (miny == maxy) {  // one pixel high
    int minx = px[0], maxx = px[0];
    for (int i = 1; i < n; i++) {
      minx = std::min(minx, px[i]);
      maxx = std::max(maxx, px[i]);
    }
    hline(minx, miny, maxx);
    return;
  }
  int xs[8] = {};
  for (int y = miny; y <= maxy; y++) {
    int count = 0;
    for (int i = 0; i < n; i++) {
      const int ip = i ? i - 1 : n - 1;
      int y1 = py[ip], y2 = py[i], x1, x2;
      if (y1 < y2) {
        x1 = px[ip];
        x2 = px[i];
      } else if (y1 > y2) {
        y2 = py[ip];
        y1 = py[i];
        x2 = px[ip];
        x1 = px[i];
      } else {
        continue;  // horizontal edges: below
      }
      if (((y >= y1) && (y < y2)) || ((y == maxy) && (y2 == maxy)))
        xs[count++] = (y - y1) * (x2 - x1) / (y2 - y1) + x1;
    }
    sort_small(xs, count);
    for (int i = 0; i + 1 < count; i += 2) hline(xs[i], y, xs[i + 1]);
  }
  // Horizontal edges strictly between the top and the bottom.
  for (int i = 0; i < n; i++) {
    const int ip = i ? i - 1 : n - 1;
    const int y = py[i];
    if ((miny < y) && (py[ip] == y) && (y < maxy)) hline(px[i], y, px[ip]);
  }
}

// pygame.transform.smoothscale(1000x800 -> 96x96) as pygame runs it on x86-64: scalesmooth with
// the SSE filters (scale_mmx64: filter_shrink_X_SSE into a 96x800 buffer, then
// filter_shrink_Y_SSE), whose 14-bit fixed point (pmulhuw, packuswb) differs from the generic C
// filters' 16-bit one in the last unit; per byte of the 32-bit pixels.
std::uint8_t pack_us(std::uint32_t w16) {  // packuswb of one word
  const auto v = static_cast<std::int16_t>(static_cast<std::uint16_t>(w16));
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}
std::uint32_t mulhu(std::uint32_t a, std::uint32_t b) { return ((a & 0xffffu) * (b & 0xffffu)) >> 16; }

// The X pass's schedule is the same for every row: output column j sums the source pixels
// [full_begin[j], boundary[j]) whole, then splits pixel boundary[j] by the weights w[j] (into j)
// and f[j] (carried into j + 1). The sums run on two channels at a time (B and R in the 16-bit
// halves of p & 0x00ff00ff, G alone): SSE's 16-bit words never wrap here (at most 11 source
// pixels of 255 plus a carry below 256 per column), so this is the same arithmetic. The X byte
// (no alpha: always 0) is not carried.
struct ShrinkSchedule {
  std::array<int, kStateW> full_begin{}, boundary{};
  std::array<std::uint32_t, kStateW> w{}, f{};
  std::uint32_t xrecip = 0;
  ShrinkSchedule() {
    const std::uint32_t xspace = 0x4000 * kW / kStateW;
    xrecip = 0x40000000 / xspace;
    std::uint32_t xc = xspace;
    int j = 0, begin = 0;
    for (int x = 0; x < kW; x++) {
      if (xc > 0x4000) {
        xc -= 0x4000;
      } else {
        if (j >= kStateW) throw std::logic_error("car_racing_render: smoothscale schedule overflow");
        full_begin[j] = begin;
        boundary[j] = x;
        w[j] = xc & 0xffffu;
        f[j] = (0x4000u - w[j]) & 0xffffu;
        ++j;
        begin = x + 1;
        xc += xspace;
        xc -= 0x4000;
      }
    }
    if (j != kStateW) throw std::logic_error("car_racing_render: smoothscale schedule underflow");
  }
};

void smoothscale(const Canvas& cv, std::span<std::uint8_t, 96 * 96 * 3> out) {
  constexpr int dw = kStateW, dh = kStateH;
  static const ShrinkSchedule sch;
  thread_local std::vector<std::uint8_t> temp(std::size_t(dw) * kH * 4);
  for (int y = 0; y < kH; y++) {
    const std::uint32_t* row = &cv.px[std::size_t(y) * kW];
    std::uint8_t* dst = &temp[std::size_t(y) * dw * 4];
    std::uint32_t cb = 0, cg = 0, cr = 0;  // the carried parts of the last boundary pixel
    for (int j = 0; j < dw; ++j) {
      std::uint32_t br = 0, g = 0;
      for (int x = sch.full_begin[j]; x < sch.boundary[j]; ++x) {
        const std::uint32_t p = row[x];
        br += p & 0x00ff00ffu;
        g += (p >> 8) & 0xffu;
      }
      const std::uint32_t p = row[sch.boundary[j]];
      const std::uint32_t sb = (p & 255) << 2, sg = ((p >> 8) & 255) << 2, sr = ((p >> 16) & 255) << 2;
      const std::uint32_t w = sch.w[j], f = sch.f[j];
      dst[0] = pack_us(mulhu(cb + (br & 0xffffu) + mulhu(sb, w), sch.xrecip));
      dst[1] = pack_us(mulhu(cg + g + mulhu(sg, w), sch.xrecip));
      dst[2] = pack_us(mulhu(cr + (br >> 16) + mulhu(sr, w), sch.xrecip));
      dst[3] = 0;
      dst += 4;
      cb = mulhu(sb, f);
      cg = mulhu(sg, f);
      cr = mulhu(sr, f);
    }
  }
  thread_local std::vector<std::uint8_t> dst(std::size_t(dw) * dh * 4);
  {
    const std::uint32_t yspace = 0x4000 * kH / dh;
    const std::uint32_t yrecip = 0x40000000 / yspace;
    std::uint32_t yc = yspace;
    std::array<std::uint32_t, std::size_t(dw) * 4> line{};
    std::uint8_t* d = dst.data();
    for (int y = 0; y < kH; y++) {
      const std::uint8_t* src = &temp[std::size_t(y) * dw * 4];
      if (yc > 0x4000) {
        for (int i = 0; i < dw * 4; ++i) line[i] = (line[i] + src[i]) & 0xffffu;
        yc -= 0x4000;
      } else {
        const std::uint32_t w = yc & 0xffffu, f = (0x4000u - w) & 0xffffu;
        for (int i = 0; i < dw * 4; ++i) {
          const std::uint32_t s4 = (std::uint32_t(src[i]) << 2) & 0xffffu;
          const std::uint32_t b = mulhu(s4, f), a = mulhu(s4, w);
          *d++ = pack_us(mulhu((line[i] + a) & 0xffffu, yrecip));
          line[i] = b;
        }
        yc += yspace;
        yc -= 0x4000;
      }
    }
  }
  // pixels3d transposed to (H, W, 3): bytes are B, G, R, X in memory.
  for (int y = 0; y < dh; ++y)
    for (int x = 0; x < dw; ++x) {
      const std::uint8_t* p = &dst[(std::size_t(y) * dw + std::size_t(x)) * 4];
      std::uint8_t* o = &out[(std::size_t(y) * dw + std::size_t(x)) * 3];
      o[0] = p[2];
      o[1] = p[1];
      o[2] = p[0];
    }
}

Pt b2mul(const b2Transform& xf, double vx, double vy) {
  const b2Vec2 v = b2Mul(xf, b2Vec2(static_cast<float>(vx), static_cast<float>(vy)));
  return {v.x, v.y};
}

}  // namespace

namespace {

// The scene of car_racing.py _render("state_pixels"), in drawing order, handed to a sink:
//   sink.road(poly, n, color, zoom, tr, angle, clip)   gfxdraw aapolygon + filled_polygon of a
//                                                      world polygon (rotated, zoomed, moved)
//   sink.fill(pts, n, color)                           pygame.draw.polygon of canvas points
//   sink.flip()                                        pygame.transform.flip(surf, False, True)
// The exact sink draws Gymnasium's pixels on the 1000x800 canvas; the coverage sink
// (render: fast) accumulates the same polygons' areas straight into the 96x96 frame.
template <class Sink>
void car_racing_scene(const CarRacingPhysics& phys, Sink& sink) {

  const b2Body& hull = phys.hull();
  const double angle = -double(hull.GetAngle());
  const double t = phys.time();
  const double zoom = 0.1 * kScale * std::max(1 - t, 0.0) + kZoom * kScale * std::min(t, 1.0);
  const double scroll_x = -double(hull.GetPosition().x) * zoom;
  const double scroll_y = -double(hull.GetPosition().y) * zoom;
  Pt tr = rotate_rad({scroll_x, scroll_y}, angle);
  tr = {kW / 2.0 + tr[0], kH / 4.0 + tr[1]};

  auto col = [](const std::array<double, 3>& c) {
    return rgb(static_cast<int>(c[0]), static_cast<int>(c[1]), static_cast<int>(c[2]));
  };

  // _render_road: background, grass patches, road tiles with their kerbs.
  const double b = kPlayfield;
  const Pt field[4] = {{b, b}, {b, -b}, {-b, -b}, {-b, b}};
  sink.road(field, 4, col(phys.bg_color()), zoom, tr, angle, false);
  const std::uint32_t grass = col(phys.grass_color());
  for (int x = -20; x < 20; x += 2)
    for (int y = -20; y < 20; y += 2) {
      const Pt g[4] = {{kGrassDim * x + kGrassDim, kGrassDim * y + 0},
                       {kGrassDim * x + 0, kGrassDim * y + 0},
                       {kGrassDim * x + 0, kGrassDim * y + kGrassDim},
                       {kGrassDim * x + kGrassDim, kGrassDim * y + kGrassDim}};
      sink.road(g, 4, grass, zoom, tr, angle, true);
    }
  sink.begin_layer();  // the road: tiles and kerbs share edges
  const CarRacingTrack& track = phys.track();
  const auto& rc = phys.road_color();
  const int n = static_cast<int>(track.tiles.size());
  for (int i = 0; i < n; ++i) {
    const double c = phys.road_recolored()[i] ? 0.0 : 0.01 * (i % 3) * 255;
    const std::uint32_t tile_color = rgb(static_cast<int>(rc[0] + c), static_cast<int>(rc[1] + c), static_cast<int>(rc[2] + c));
    const auto& q = track.tiles[i];
    const Pt tile[4] = {q[0], q[1], q[2], q[3]};
    sink.road(tile, 4, tile_color, zoom, tr, angle, true);
    if (track.border[i]) {
      const auto& p1 = track.track[i];
      const auto& p2 = track.track[(i - 1 + n) % n];
      const double side = track.border_side[i];
      const double beta1 = p1[1], x1 = p1[2], y1 = p1[3];
      const double beta2 = p2[1], x2 = p2[2], y2 = p2[3];
      const Pt kerb[4] = {
          {x1 + side * kTrackWidth * std::cos(beta1), y1 + side * kTrackWidth * std::sin(beta1)},
          {x1 + side * (kTrackWidth + kBorder) * std::cos(beta1), y1 + side * (kTrackWidth + kBorder) * std::sin(beta1)},
          {x2 + side * (kTrackWidth + kBorder) * std::cos(beta2), y2 + side * (kTrackWidth + kBorder) * std::sin(beta2)},
          {x2 + side * kTrackWidth * std::cos(beta2), y2 + side * kTrackWidth * std::sin(beta2)}};
      sink.road(kerb, 4, i % 2 == 0 ? rgb(255, 255, 255) : rgb(255, 0, 0), zoom, tr, angle, true);
    }
  }
  sink.end_layer();

  // Car.draw(..., draw_particles=False): wheels then hull, each fixture as pygame.draw.polygon.
  auto to_screen = [&](Pt v) {
    const Pt r = rotate_rad(v, angle);
    return Pt{r[0] * zoom + tr[0], r[1] * zoom + tr[1]};
  };
  for (int k = 0; k < 5; ++k) {
    const b2Body& body = k < 4 ? phys.wheel_body(k) : hull;
    const b2Transform& xf = body.GetTransform();
    const std::uint32_t color = k < 4 ? rgb(0, 0, 0) : rgb(static_cast<int>(0.8 * 255), 0, 0);
    if (k == 4) sink.begin_layer();  // the hull's fixtures overlap and share edges
    for (const b2Fixture* f = body.GetFixtureList(); f; f = f->GetNext()) {
      const auto* shape = static_cast<const b2PolygonShape*>(f->GetShape());
      Pt path[8];
      for (int j = 0; j < shape->m_count; ++j)
        path[j] = to_screen(b2mul(xf, shape->m_vertices[j].x, shape->m_vertices[j].y));
      sink.fill(path, shape->m_count, color);
      if (k == 4) continue;
      const double phase = phys.wheels()[k].phase;
      const double a1 = phase, a2 = phase + 1.2;
      const double s1 = std::sin(a1), s2 = std::sin(a2);
      double c1 = std::cos(a1), c2 = std::cos(a2);
      if (s1 > 0 && s2 > 0) continue;
      auto sign = [](double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); };
      if (s1 > 0) c1 = sign(c1);
      if (s2 > 0) c2 = sign(c2);
      const Pt white[4] = {to_screen(b2mul(xf, -kWheelW * kSize, +kWheelR * c1 * kSize)),
                           to_screen(b2mul(xf, +kWheelW * kSize, +kWheelR * c1 * kSize)),
                           to_screen(b2mul(xf, +kWheelW * kSize, +kWheelR * c2 * kSize)),
                           to_screen(b2mul(xf, -kWheelW * kSize, +kWheelR * c2 * kSize))};
      sink.fill(white, 4, rgb(77, 77, 77));
    }
  }
  sink.end_layer();

  sink.flip();  // pygame.transform.flip(surf, False, True)

  // _render_indicators(WINDOW_W, WINDOW_H).
  {
    const double W = kW, H = kH, s = W / 40.0, h = H / 40.0;
    const Pt bar[4] = {{W, H}, {W, H - 5 * h}, {0, H - 5 * h}, {0, H}};
    sink.fill(bar, 4, rgb(0, 0, 0));
    sink.begin_layer();  // the bars: side by side
    auto vertical = [&](double place, double val, std::uint32_t color, double value) {
      if (!(std::abs(value) > 1e-4)) return;
      const Pt p[4] = {{place * s, H - (h + h * val)}, {(place + 1) * s, H - (h + h * val)},
                       {(place + 1) * s, H - h}, {(place + 0) * s, H - h}};
      sink.fill(p, 4, color);
    };
    auto horizontal = [&](double place, double val, std::uint32_t color, double value) {
      if (!(std::abs(value) > 1e-4)) return;
      const Pt p[4] = {{(place + 0) * s, H - 4 * h}, {(place + val) * s, H - 4 * h},
                       {(place + val) * s, H - 2 * h}, {(place + 0) * s, H - 2 * h}};
      sink.fill(p, 4, color);
    };
    const b2Vec2 v = hull.GetLinearVelocity();
    const double true_speed = std::sqrt(double(v.x) * double(v.x) + double(v.y) * double(v.y));
    vertical(5, 0.02 * true_speed, rgb(255, 255, 255), true_speed);
    const auto& w = phys.wheels();
    vertical(7, 0.01 * w[0].omega, rgb(0, 0, 255), w[0].omega);
    vertical(8, 0.01 * w[1].omega, rgb(0, 0, 255), w[1].omega);
    vertical(9, 0.01 * w[2].omega, rgb(51, 0, 255), w[2].omega);
    vertical(10, 0.01 * w[3].omega, rgb(51, 0, 255), w[3].omega);
    const double steer = phys.wheel_joint_angle(0);
    horizontal(20, -10.0 * steer, rgb(0, 255, 0), steer);
    const double spin = hull.GetAngularVelocity();
    horizontal(30, -0.8 * spin, rgb(255, 0, 0), spin);
    sink.end_layer();
  }
  // The reward counter (car_racing_text.hpp), an opaque box blitted over the bar.
  sink.text(score_text(phys.reward_so_far()));
}


}  // namespace

namespace {

struct ExactSink {
  Canvas& cv;
  void road(const Pt* poly, int n, std::uint32_t color, double zoom, Pt tr, double angle, bool clip) {
    draw_colored_polygon(cv, poly, n, color, zoom, tr, angle, clip);
  }
  void fill(const Pt* pts, int n, std::uint32_t color) { draw_fillpoly(cv, pts, n, color); }
  // pygame paints each polygon over the last.
  void begin_layer() {}
  void end_layer() {}
  void text(const ScoreText& t) {  // Surface.blit, clipped
    for (int r = 0; r < t.h; ++r)
      for (int q = 0; q < t.w; ++q) {
        const int x = t.x0 + q, y = t.y0 + r;
        if (x < 0 || x >= kW || y < 0 || y >= kH) continue;
        cv.at(x, y) = 0x010101u * t.grey[static_cast<std::size_t>(r * t.w + q)];
      }
  }
  void flip() {
    for (int y = 0; y < kH / 2; ++y)
      std::swap_ranges(cv.px.begin() + std::ptrdiff_t(y) * kW, cv.px.begin() + std::ptrdiff_t(y + 1) * kW,
                       cv.px.begin() + std::ptrdiff_t(kH - 1 - y) * kW);
  }
};

// render: fast. Each polygon of the scene, in canvas coordinates (continuous; rows flipped as
// the canvas's flip would flip them), is scaled to the 96x96 frame (x * 96/1000, y * 96/800:
// smoothscale's box filter, which averages a 10.4 x 8.3 block of canvas pixels into one) and
// weighted by its exact area coverage of each frame pixel, and composited over what is below:
// c = c + a (colour - c), a in [0, 1]; the polygons of one layer (the scene's begin_layer() /
// end_layer(): the road, the hull, the indicator bars) add their coverage first, and the layer
// is composited as one: c = L + (1 - a) c, L its premultiplied colour. Coverage is
// accumulated per polygon from signed edge areas (each edge adds, for every
// row it crosses, the area between it and the row's right end, split over the cells it passes;
// a prefix sum along the row gives the covered fraction of each pixel: exact for any simple
// polygon), after clipping the polygon to the frame. What differs from Gymnasium's pixels:
// pygame's aliased and integer-vertex drawing on the canvas before the shrink, against exact
// areas here; so only pixels that an edge crosses differ, by the share of the edge pixels pygame
// rounds differently (tests/box2d/car_racing_test.cpp measures it on the recorded frames).
// What smoothscale's fixed-point shrink (above) makes of a uniform canvas of value v (one
// channel): X[j][v] after the horizontal pass at output column j, then Y[i][u] after the
// vertical pass at output row i; the same arithmetic as smoothscale() on constant rows and
// columns. The coverage sink maps its pixels through them, so that a pixel inside one polygon
// gets exactly Gymnasium's value (uniform 102 comes out as 100 or so).
struct UniformShrink {
  std::array<std::array<std::uint8_t, 256>, kStateW> X{};
  std::array<std::array<std::uint8_t, 256>, kStateH> Y{};
  UniformShrink() {
    const ShrinkSchedule sch;
    for (std::uint32_t v = 0; v < 256; ++v) {
      std::uint32_t carry = 0;
      for (int j = 0; j < kStateW; ++j) {
        const std::uint32_t n = static_cast<std::uint32_t>(sch.boundary[j] - sch.full_begin[j]);
        const std::uint32_t sb = v << 2;
        X[j][v] = pack_us(mulhu(carry + v * n + mulhu(sb, sch.w[j]), sch.xrecip));
        carry = mulhu(sb, sch.f[j]);
      }
      const std::uint32_t yspace = 0x4000 * kH / kStateH, yrecip = 0x40000000 / yspace;
      std::uint32_t yc = yspace, line = 0;
      int i = 0;
      for (int y = 0; y < kH; ++y) {
        if (yc > 0x4000) {
          line = (line + v) & 0xffffu;
          yc -= 0x4000;
        } else {
          const std::uint32_t w = yc & 0xffffu, f = (0x4000u - w) & 0xffffu;
          const std::uint32_t s4 = (v << 2) & 0xffffu;
          if (i < kStateH) Y[i][v] = pack_us(mulhu((line + mulhu(s4, w)) & 0xffffu, yrecip));
          ++i;
          line = mulhu(s4, f);
          yc += yspace;
          yc -= 0x4000;
        }
      }
    }
  }
};

class CoverageSink {
 public:
  static constexpr int W = kStateW, H = kStateH;
  // Every frame starts from zero (the accumulation cells too, so that no rounding residue of
  // one frame, or of another env rendered on this thread, reaches the next).
  void clear() {
    std::fill(rgb_.begin(), rgb_.end(), 0.0f);
    std::fill(acc_.begin(), acc_.end(), 0.0f);
    std::fill(layer_.begin(), layer_.end(), 0.0f);
    lr0_ = lc0_ = std::numeric_limits<int>::max();
    lr1_ = lc1_ = std::numeric_limits<int>::min();
    flipped_ = false;
    in_layer_ = false;
  }
  void road(const Pt* poly, int n, std::uint32_t color, double zoom, Pt tr, double angle, bool clip) {
    if (angle != angle_) {  // one angle a frame: its sine and cosine once
      angle_ = angle;
      sin_ = std::sin(angle);
      cos_ = std::cos(angle);
    }
    Pt p[8];
    bool near = !clip;
    for (int k = 0; k < n; ++k) {
      const Pt r = {cos_ * poly[k][0] - sin_ * poly[k][1], sin_ * poly[k][0] + cos_ * poly[k][1]};
      p[k] = {r[0] * zoom + tr[0], r[1] * zoom + tr[1]};
      if ((-kMaxShapeDim <= p[k][0] && p[k][0] <= kW + kMaxShapeDim) &&
          (-kMaxShapeDim <= p[k][1] && p[k][1] <= kH + kMaxShapeDim))
        near = true;
    }
    if (near) fill(p, n, color);
  }
  void fill(const Pt* pts, int n, std::uint32_t color) {
    // To frame coordinates, then clipped to the frame.
    std::array<Pt, 16> a{}, b{};
    int m = n;
    for (int k = 0; k < n; ++k) {
      const double y = flipped_ ? pts[k][1] : kH - pts[k][1];
      a[static_cast<std::size_t>(k)] = {pts[k][0] * (double(W) / kW), y * (double(H) / kH)};
    }
    m = clip_edge(a.data(), m, b.data(), 0, 0.0, true);
    m = clip_edge(b.data(), m, a.data(), 0, double(W), false);
    m = clip_edge(a.data(), m, b.data(), 1, 0.0, true);
    m = clip_edge(b.data(), m, a.data(), 1, double(H), false);
    if (m < 3) return;
    double y_lo = H, y_hi = 0, x_lo = W, x_hi = 0;
    for (int k = 0; k < m; ++k) {
      y_lo = std::min(y_lo, a[static_cast<std::size_t>(k)][1]);
      y_hi = std::max(y_hi, a[static_cast<std::size_t>(k)][1]);
      x_lo = std::min(x_lo, a[static_cast<std::size_t>(k)][0]);
      x_hi = std::max(x_hi, a[static_cast<std::size_t>(k)][0]);
    }
    const int r0 = std::max(0, static_cast<int>(std::floor(y_lo)));
    const int r1 = std::min(H, static_cast<int>(std::ceil(y_hi)));
    // Cells outside [c0, c1] hold nothing: an edge writes at most one cell past its column (one
    // more on each side for an interpolated x that rounds past the vertices' range).
    const int c0 = std::max(0, static_cast<int>(std::floor(x_lo)) - 1);
    const int c1 = std::min(W + 1, static_cast<int>(std::ceil(x_hi)) + 2);
    for (int k = 0; k < m; ++k) line(a[static_cast<std::size_t>(k)], a[static_cast<std::size_t>((k + 1) % m)]);
    const float cr = float((color >> 16) & 255), cg = float((color >> 8) & 255), cb = float(color & 255);
    for (int y = r0; y < r1; ++y) {
      float acc = 0;
      float* cell = &acc_[std::size_t(y) * (W + 2)];
      for (int x = c0; x < std::min(c1, W); ++x) {
        acc += cell[x];
        cell[x] = 0;
        const float cov = std::min(std::fabs(acc), 1.0f);
        if (cov <= 0.0f) continue;
        if (in_layer_) {
          float* l = &layer_[(std::size_t(y) * W + std::size_t(x)) * 4];
          l[0] += cov * cr;
          l[1] += cov * cg;
          l[2] += cov * cb;
          l[3] += cov;
          continue;
        }
        float* px = &rgb_[(std::size_t(y) * W + std::size_t(x)) * 3];
        if (cov >= 1.0f) {
          px[0] = cr;
          px[1] = cg;
          px[2] = cb;
        } else {
          px[0] += cov * (cr - px[0]);
          px[1] += cov * (cg - px[1]);
          px[2] += cov * (cb - px[2]);
        }
      }
      for (int x = std::max(c0, W); x <= c1; ++x) cell[x] = 0;
      if (c1 < W) cell[c1] = 0;
    }
    if (in_layer_) {
      lr0_ = std::min(lr0_, r0);
      lr1_ = std::max(lr1_, r1);
      lc0_ = std::min(lc0_, c0);
      lc1_ = std::max(lc1_, std::min(c1, W));
    }
  }
  // The counter's opaque box: each canvas pixel's area is split over the (at most 2 x 2) frame
  // pixels it falls in, as a layer of its own (the box's frame-pixel weights are kept for the
  // last string shown: it changes a few times an episode).
  void text(const ScoreText& t) {
    if (t.text != text_shown_) {
      text_shown_ = t.text;
      build_text_layer(t);
    }
    for (const TextPixel& p : text_pixels_) {
      float* px = &rgb_[p.index * 3];
      for (int k = 0; k < 3; ++k) px[k] = p.value + (1.0f - p.alpha) * px[k];
    }
  }
  // A layer: polygons that pygame paints one over another and that share edges (the road's
  // tiles and kerbs, the hull's fixtures, the indicator bars) but do not overlap or, where they
  // do, share a colour within a few units. Their coverages add (premultiplied), so two polygons
  // that share an edge cover the pixels along it completely, as pygame's do; end_layer()
  // composites the sum over the frame. Compositing them one by one would let what lies below
  // show through at every shared edge: c = c + a (colour - c) twice with a = 1/2 leaves a
  // quarter of the background. Outside a layer each polygon is composited at once.
  void begin_layer() { in_layer_ = true; }
  void end_layer() {
    in_layer_ = false;
    for (int y = lr0_; y < lr1_; ++y)
      for (int x = lc0_; x < lc1_; ++x) {
        float* l = &layer_[(std::size_t(y) * W + std::size_t(x)) * 4];
        const float a = l[3];
        if (a <= 0.0f) continue;
        float* px = &rgb_[(std::size_t(y) * W + std::size_t(x)) * 3];
        if (a >= 1.0f) {  // covered: the layer's (mean) colour
          const float inv = 1.0f / a;
          for (int k = 0; k < 3; ++k) px[k] = l[k] * inv;
        } else {
          for (int k = 0; k < 3; ++k) px[k] = l[k] + (1.0f - a) * px[k];
        }
        l[0] = l[1] = l[2] = l[3] = 0.0f;
      }
    lr0_ = lc0_ = std::numeric_limits<int>::max();
    lr1_ = lc1_ = std::numeric_limits<int>::min();
  }
  void flip() { flipped_ = true; }
  void write(std::span<std::uint8_t, 96 * 96 * 3> out) const {
    static const UniformShrink u;
    for (int y = 0; y < H; ++y) {
      const std::uint8_t* ty = u.Y[static_cast<std::size_t>(y)].data();
      const float* src = &rgb_[std::size_t(y) * W * 3];
      std::uint8_t* dst = &out[std::size_t(y) * W * 3];
      for (int x = 0; x < W; ++x) {
        const std::uint8_t* tx = u.X[static_cast<std::size_t>(x)].data();
        for (int k = 0; k < 3; ++k) {
          // Values are in [0, 255] (convex blends of colours): round half up.
          const int v = std::min(255, static_cast<int>(src[x * 3 + k] + 0.5f));
          dst[x * 3 + k] = ty[tx[v]];
        }
      }
    }
  }

 private:
  // Sutherland-Hodgman against one frame edge: keep axis value >= v (lower) or <= v (upper).
  static int clip_edge(const Pt* in, int n, Pt* out, int axis, double v, bool lower) {
    int m = 0;
    for (int k = 0; k < n; ++k) {
      const Pt& p = in[k];
      const Pt& q = in[(k + 1) % n];
      const bool pin = lower ? p[axis] >= v : p[axis] <= v;
      const bool qin = lower ? q[axis] >= v : q[axis] <= v;
      if (pin) out[m++] = p;
      if (pin != qin) {
        const double t = (v - p[axis]) / (q[axis] - p[axis]);
        Pt c = {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])};
        c[axis] = v;
        out[m++] = c;
      }
      if (m >= 14) break;
    }
    return m;
  }
  // What an edge adds to the cells of each row it crosses. For row y, the edge's part with
  // vertical extent dy (signed by direction: d = +-dy) runs from x = lo to hi; its contribution
  // to pixel j is c_j = d / (hi - lo) * integral over [lo, hi] of clamp(j + 1 - x, 0, 1) dx, the
  // share of the pixel's [top, bottom] span to the right of the edge: 0 left of it, d right of
  // it. The cells hold the differences c_j - c_{j-1}, so that a prefix sum along the row gives
  // c_j, and the sum over a polygon's edges its signed coverage of each pixel.
  void line(Pt p0, Pt p1) {
    if (p0[1] == p1[1]) return;
    double dir = 1.0;
    if (p0[1] > p1[1]) {
      std::swap(p0, p1);
      dir = -1.0;
    }
    const double dxdy = (p1[0] - p0[0]) / (p1[1] - p0[1]);
    const int ya = std::max(0, static_cast<int>(std::floor(p0[1])));
    const int yb = std::min(H, static_cast<int>(std::ceil(p1[1])));
    auto q = [](double z) { return z > 0 ? 0.5 * z * z : 0.0; };
    for (int y = ya; y < yb; ++y) {
      const double top = std::max<double>(y, p0[1]), bot = std::min<double>(y + 1, p1[1]);
      const double dy = bot - top;
      if (dy <= 0) continue;
      const double xs = p0[0] + (top - p0[1]) * dxdy, xe = p0[0] + (bot - p0[1]) * dxdy;
      const double d = dy * dir;
      float* cell = &acc_[std::size_t(y) * (W + 2)];
      const double lo = std::clamp(std::min(xs, xe), 0.0, double(W));
      const double hi = std::clamp(std::max(xs, xe), 0.0, double(W));
      const int i0 = static_cast<int>(std::floor(lo));
      const int i1 = static_cast<int>(std::ceil(hi));
      if (i1 <= i0 + 1) {  // within one column: c = d (1 - (mean x - i0)) there, d right of it
        const double xm = 0.5 * (lo + hi) - i0;
        cell[i0] += static_cast<float>(d * (1.0 - xm));
        cell[i0 + 1] += static_cast<float>(d * xm);
        continue;
      }
      const double inv = 1.0 / (hi - lo);
      double prev = 0;
      for (int j = i0; j <= i1 && j <= W + 1; ++j) {
        const double t = j + 1.0;
        const double c = j >= i1 ? d : d * inv * ((q(t - lo) - q(t - hi)) - (q(t - 1 - lo) - q(t - 1 - hi)));
        cell[j] += static_cast<float>(c - prev);
        prev = c;
      }
    }
  }

  struct TextPixel {
    std::size_t index;   // y * W + x
    float value, alpha;  // premultiplied grey, coverage
  };
  // Where canvas pixel c (scale: frame pixels per canvas pixel, < 1) falls in the frame's n
  // pixels: the first and last frame pixel it overlaps and the share of it in each.
  struct Split {
    int lo, hi;
    double w_lo, w_hi;
  };
  static Split split(int c, double scale, int n) {
    const double a = c * scale, b = (c + 1) * scale;
    const int lo = static_cast<int>(a), hi = std::min(n - 1, static_cast<int>(b));
    return hi > lo ? Split{lo, hi, hi - a, b - hi} : Split{lo, hi, b - a, 0.0};
  }
  void build_text_layer(const ScoreText& t) {
    constexpr double sx = double(W) / kW, sy = double(H) / kH;
    std::vector<float> value(std::size_t(W) * H, 0.0f), alpha(std::size_t(W) * H, 0.0f);
    for (int r = 0; r < t.h; ++r) {
      const int y = t.y0 + r;
      if (y < 0 || y >= kH) continue;
      const Split sy_ = split(y, sy, H);
      const int fy = sy_.lo, fy2 = sy_.hi;
      const double wy0 = sy_.w_lo, wy1 = sy_.w_hi;
      for (int q = 0; q < t.w; ++q) {
        const int x = t.x0 + q;
        if (x < 0 || x >= kW) continue;
        const Split sx_ = split(x, sx, W);
        const int fx = sx_.lo, fx2 = sx_.hi;
        const double wx0 = sx_.w_lo, wx1 = sx_.w_hi;
        const double v = t.grey[static_cast<std::size_t>(r * t.w + q)];
        const std::pair<std::size_t, double> parts[4] = {
            {std::size_t(fy) * W + std::size_t(fx), wx0 * wy0}, {std::size_t(fy) * W + std::size_t(fx2), wx1 * wy0},
            {std::size_t(fy2) * W + std::size_t(fx), wx0 * wy1}, {std::size_t(fy2) * W + std::size_t(fx2), wx1 * wy1}};
        for (const auto& [i, a] : parts) {
          if (a <= 0) continue;
          value[i] += static_cast<float>(a * v);
          alpha[i] += static_cast<float>(a);
        }
      }
    }
    text_pixels_.clear();
    for (std::size_t i = 0; i < alpha.size(); ++i)
      if (alpha[i] > 0) text_pixels_.push_back({i, value[i], std::min(alpha[i], 1.0f)});
  }

  std::string text_shown_;
  std::vector<TextPixel> text_pixels_;
  bool in_layer_ = false;
  double angle_ = std::numeric_limits<double>::quiet_NaN(), sin_ = 0, cos_ = 1;
  std::vector<float> rgb_ = std::vector<float>(std::size_t(W) * H * 3, 0.0f);
  std::vector<float> acc_ = std::vector<float>(std::size_t(W + 2) * H, 0.0f);
  std::vector<float> layer_ = std::vector<float>(std::size_t(W) * H * 4, 0.0f);  // premultiplied rgb, coverage
  int lr0_ = std::numeric_limits<int>::max(), lr1_ = std::numeric_limits<int>::min();
  int lc0_ = std::numeric_limits<int>::max(), lc1_ = std::numeric_limits<int>::min();
  bool flipped_ = false;
};

}  // namespace

void render_car_racing_state(const CarRacingPhysics& phys, std::span<std::uint8_t, 96 * 96 * 3> out) {
  thread_local Canvas cv;
  std::fill(cv.px.begin(), cv.px.end(), 0u);
  ExactSink sink{cv};
  car_racing_scene(phys, sink);
  smoothscale(cv, out);
}

void render_car_racing_state_fast(const CarRacingPhysics& phys, std::span<std::uint8_t, 96 * 96 * 3> out) {
  thread_local CoverageSink sink;
  sink.clear();
  car_racing_scene(phys, sink);
  sink.write(out);
}

}  // namespace erts::envs::box2d
