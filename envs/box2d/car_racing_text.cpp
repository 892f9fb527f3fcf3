#include "envs/box2d/car_racing_text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <array>
#include <cstdio>
#include <mutex>
#include <stdexcept>

#ifndef ERTS_CAR_RACING_FONT
#define ERTS_CAR_RACING_FONT "/usr/share/fonts/truetype/freefont/FreeSansBold.ttf"
#endif

namespace erts::envs::box2d {

namespace {

constexpr int kFontPx = 42;

struct Glyph {
  int left = 0, top = 0, w = 0, h = 0, advance = 0;
  std::vector<std::uint8_t> grey;
};

// The glyphs the counter can show ('-', '0'-'9'), rendered once.
struct Font {
  std::array<Glyph, 128> glyphs;
  int ascent = 0, height = 0;

  Font() {
    FT_Library lib = nullptr;
    FT_Face face = nullptr;
    if (FT_Init_FreeType(&lib) != 0) throw std::runtime_error("CarRacing-v3: FreeType failed to start");
    if (FT_New_Face(lib, ERTS_CAR_RACING_FONT, 0, &face) != 0) {
      FT_Done_FreeType(lib);
      throw std::runtime_error(std::string("CarRacing-v3: cannot read the reward counter's font ") +
                               ERTS_CAR_RACING_FONT + " (Debian package fonts-freefont-ttf; scripts/install-deps)");
    }
    FT_Set_Char_Size(face, 0, kFontPx * 64, 0, 0);  // TTF_OpenFont(file, 42): 72 dpi, 42 px em
    // SDL_ttf: ascent = FT_CEIL(ascender * scale), descent = FT_CEIL(descender * scale), and a
    // line's box is ascent - descent + 1 rows high.
    const FT_Fixed ys = face->size->metrics.y_scale;
    auto ceil26 = [](FT_Long v) { return static_cast<int>((v + 63) >> 6); };
    ascent = ceil26(FT_MulFix(face->ascender, ys));
    const int descent = ceil26(FT_MulFix(face->descender, ys));
    height = ascent - descent + 1;
    for (const char c : std::string("-0123456789")) {
      if (FT_Load_Char(face, static_cast<FT_ULong>(c), FT_LOAD_DEFAULT) != 0 ||
          FT_Render_Glyph(face->glyph, FT_RENDER_MODE_NORMAL) != 0)
        throw std::runtime_error(std::string("CarRacing-v3: the font has no glyph '") + c + "'");
      const FT_GlyphSlot s = face->glyph;
      Glyph& g = glyphs[static_cast<std::size_t>(c)];
      g.left = s->bitmap_left;
      g.top = s->bitmap_top;
      g.w = static_cast<int>(s->bitmap.width);
      g.h = static_cast<int>(s->bitmap.rows);
      g.advance = static_cast<int>((s->metrics.horiAdvance + 63) >> 6);
      g.grey.resize(static_cast<std::size_t>(g.w) * static_cast<std::size_t>(g.h));
      for (int r = 0; r < g.h; ++r)
        for (int q = 0; q < g.w; ++q)
          g.grey[static_cast<std::size_t>(r * g.w + q)] = s->bitmap.buffer[r * s->bitmap.pitch + q];
    }
    FT_Done_Face(face);
    FT_Done_FreeType(lib);
  }
};

const Font& font() {
  static const Font f;  // thread-safe initialisation; read-only after
  return f;
}

}  // namespace

std::string score_string(double reward) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04.0f", reward);  // glibc: exact, ties to even, "-000"
  return buf;
}

const ScoreText& score_text(double reward) {
  thread_local ScoreText t;
  std::string s = score_string(reward);
  if (s == t.text && !t.grey.empty()) return t;
  const Font& f = font();
  // The box: from the first glyph's left edge (or the pen's start) to the last glyph's right
  // edge (or the pen's end), a line high.
  int minx = 0, maxx = 0, pen = 0;
  for (const char c : s) {
    const Glyph& g = f.glyphs[static_cast<std::size_t>(static_cast<unsigned char>(c) & 127)];
    minx = std::min(minx, pen + g.left);
    maxx = std::max(maxx, std::max(pen + g.left + g.w, pen + g.advance));
    pen += g.advance;
  }
  t.text = std::move(s);
  t.w = maxx - minx;
  t.h = f.height;
  t.grey.assign(static_cast<std::size_t>(t.w) * static_cast<std::size_t>(t.h), 0);
  pen = -minx;
  for (const char c : t.text) {
    const Glyph& g = f.glyphs[static_cast<std::size_t>(static_cast<unsigned char>(c) & 127)];
    for (int r = 0; r < g.h; ++r) {
      const int y = f.ascent - g.top + r;
      if (y < 0 || y >= t.h) continue;
      for (int q = 0; q < g.w; ++q) {
        const int x = pen + g.left + q;
        if (x < 0 || x >= t.w) continue;
        std::uint8_t& p = t.grey[static_cast<std::size_t>(y * t.w + x)];
        p = std::max(p, g.grey[static_cast<std::size_t>(r * g.w + q)]);
      }
    }
    pen += g.advance;
  }
  // pygame's Rect.center = (60, 750): x = 60 - w / 2, y = 750 - h / 2 (integer division).
  t.x0 = 60 - t.w / 2;
  t.y0 = 750 - t.h / 2;
  return t;
}

}  // namespace erts::envs::box2d
