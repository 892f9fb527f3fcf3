// CarRacing's "state_pixels" observation: a software port of what car_racing.py _render does
// with pygame (Gymnasium 3f0476a8c; pygame's sources followed: src_c/SDL_gfx/SDL_gfxPrimitives.c
// filledPolygonColorMT, aapolygonColor, _aalineColor, _putPixelAlpha (DEFAULT_ALPHA_PIXEL_ROUTINE),
// hline/vline; src_c/draw.c draw_fillpoly (pygame 2.5.2's integer version); src_c/math.c
// _vector2_rotate_helper; src_c/transform.c scalesmooth with src_c/scale_mmx64's SSE shrink
// filters, which pygame selects on x86-64).
//
// Pipeline, as Gymnasium's: a 1000x800 XRGB8888 canvas; the background, grass patches and road
// tiles (and kerbs) rotated and zoomed around the car, each drawn by gfxdraw.aapolygon then
// gfxdraw.filled_polygon; the wheels (with their white phase marks) and hull by
// pygame.draw.polygon; a vertical flip; the indicator bar (pygame.draw.polygon) and the reward counter; then
// pygame.transform.smoothscale to 96x96. The reward counter (pygame.font) is drawn with
// FreeType (car_racing_text.hpp). Gymnasium's 30 recorded frames (seeds 0-4, after reset and
// steps 0, 1, 10, 50, 99) are reproduced exactly, every pixel (tests/box2d/car_racing_test.cpp).
#pragma once
#include <cstdint>
#include <span>

namespace erts::envs::box2d {

class CarRacingPhysics;

// Writes the 96x96x3 observation (row-major HWC, uint8 values) of the physics' current state.
void render_car_racing_state(const CarRacingPhysics& physics, std::span<std::uint8_t, 96 * 96 * 3> out);

// render: fast. The same scene, each polygon composited into the 96x96 frame with its exact
// area coverage of each pixel (what smoothscale's box filter would give of an infinitely fine
// canvas), with no 1000x800 canvas. Equal to Gymnasium's frame inside uniform regions; pixels an
// edge crosses differ (measured in tests/box2d/car_racing_test.cpp).
void render_car_racing_state_fast(const CarRacingPhysics& physics, std::span<std::uint8_t, 96 * 96 * 3> out);

}  // namespace erts::envs::box2d
