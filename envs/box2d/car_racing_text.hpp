// CarRacing's reward counter: car_racing.py's
//   font = pygame.font.Font(pygame.font.get_default_font(), 42)   # FreeSansBold, 42 px
//   text = font.render(f"{self.reward:04.0f}", True, (255, 255, 255), (0, 0, 0))
//   text_rect.center = (60, WINDOW_H - WINDOW_H * 2.5 / 40.0); self.surf.blit(text, text_rect)
// rendered with FreeType as SDL_ttf renders a "shaded" string: each glyph hinted
// (FT_LOAD_DEFAULT) and rasterised with 256 grey levels (FT_RENDER_MODE_NORMAL), placed at the
// pen position plus its bearing, the pen advancing by the hinted advance; the grey level is the
// pixel's value (white on black, an opaque box).
//
// The font is GNU FreeFont's FreeSansBold.ttf from Debian's fonts-freefont-ttf (release
// 20120503); pygame bundles an older FreeSansBold whose hinted digits differ from it by a pixel
// here and there, so the counter is close to Gymnasium's but not exact
// (tests/box2d/car_racing_test.cpp measures the difference on the recorded frames).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace erts::envs::box2d {

// The counter's box on the 1000x800 canvas (screen rows, top down): its grey levels, row-major.
struct ScoreText {
  std::string text;  // what it shows
  int x0 = 0, y0 = 0, w = 0, h = 0;
  std::vector<std::uint8_t> grey;
};

// f"{reward:04.0f}": rounded half to even, zero-padded to 4 characters with the sign ("-000").
std::string score_string(double reward);

// The counter showing `reward` (cached on this thread for the last string). Throws
// std::runtime_error naming the font file if it cannot be read.
const ScoreText& score_text(double reward);

}  // namespace erts::envs::box2d
