// Whether a rendered plot has ink (a pixel that is not the white background) on the canvas's
// outermost pixels: a title, a tick label or a legend that runs off the canvas is cut at its
// edge and leaves ink there, which gnuplot's own frame and margins never do.
#pragma once
#include <png.h>

#include <filesystem>
#include <string>
#include <vector>

namespace erts::reports::testing {

// "" if the border of `width` pixels is all white; else which edge has ink (or why the PNG
// could not be read).
inline std::string ink_on_edges(const std::filesystem::path& png, int border = 2) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, png.c_str())) return "cannot read " + png.string();
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> px(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, px.data(), 0, nullptr)) return "cannot decode " + png.string();
  const int w = static_cast<int>(img.width), h = static_cast<int>(img.height);
  auto inked = [&](int x, int y) {
    const unsigned char* p = px.data() + 3 * (static_cast<std::size_t>(y) * w + x);
    return p[0] < 250 || p[1] < 250 || p[2] < 250;
  };
  for (int b = 0; b < border; ++b)
    for (int x = 0; x < w; ++x) {
      if (inked(x, b)) return "ink on the top edge at x=" + std::to_string(x);
      if (inked(x, h - 1 - b)) return "ink on the bottom edge at x=" + std::to_string(x);
    }
  for (int b = 0; b < border; ++b)
    for (int y = 0; y < h; ++y) {
      if (inked(b, y)) return "ink on the left edge at y=" + std::to_string(y);
      if (inked(w - 1 - b, y)) return "ink on the right edge at y=" + std::to_string(y);
    }
  return "";
}

}  // namespace erts::reports::testing
