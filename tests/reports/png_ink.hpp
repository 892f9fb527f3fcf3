// What a test can see of a rendered plot without a person looking at it:
// - ink_on_edges: ink (a pixel that is not the white background) on the canvas's outermost
//   pixels. A title, a tick label or a legend that runs off the canvas is cut at its edge and
//   leaves ink there, which gnuplot's own frame and margins never do.
// - legend_clear_of_x_label: with the boxed legend below the plot, a white row between the x
//   label and the legend's box (the box drawn over the label's lower edge leaves none).
#pragma once
#include <png.h>

#include <filesystem>
#include <string>
#include <vector>

namespace erts::reports::testing {

// A decoded PNG, RGB; `error` says why it could not be read.
struct Rgb {
  int w = 0, h = 0;
  std::vector<unsigned char> px;
  std::string error;
  const unsigned char* at(int x, int y) const {
    return px.data() + 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                            static_cast<std::size_t>(x));
  }
  // Not the white background (anti-aliased text included).
  bool inked(int x, int y) const {
    const unsigned char* p = at(x, y);
    return p[0] < 250 || p[1] < 250 || p[2] < 250;
  }
  // Black or nearly (gnuplot's frame and the key's box; not the grey grid or the colours).
  bool dark(int x, int y) const {
    const unsigned char* p = at(x, y);
    return p[0] < 100 && p[1] < 100 && p[2] < 100;
  }
};

inline Rgb read_rgb(const std::filesystem::path& png) {
  Rgb r;
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, png.c_str())) {
    r.error = "cannot read " + png.string();
    return r;
  }
  img.format = PNG_FORMAT_RGB;
  r.px.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, r.px.data(), 0, nullptr)) {
    r.error = "cannot decode " + png.string();
    return r;
  }
  r.w = static_cast<int>(img.width);
  r.h = static_cast<int>(img.height);
  return r;
}

// "" if the border of `width` pixels is all white; else which edge has ink (or why the PNG
// could not be read).
inline std::string ink_on_edges(const std::filesystem::path& png, int border = 2) {
  const Rgb im = read_rgb(png);
  if (!im.error.empty()) return im.error;
  for (int b = 0; b < border; ++b)
    for (int x = 0; x < im.w; ++x) {
      if (im.inked(x, b)) return "ink on the top edge at x=" + std::to_string(x);
      if (im.inked(x, im.h - 1 - b)) return "ink on the bottom edge at x=" + std::to_string(x);
    }
  for (int b = 0; b < border; ++b)
    for (int y = 0; y < im.h; ++y) {
      if (im.inked(b, y)) return "ink on the left edge at y=" + std::to_string(y);
      if (im.inked(im.w - 1 - b, y)) return "ink on the right edge at y=" + std::to_string(y);
    }
  return "";
}

// For a plot whose boxed legend is below it: "" if a white row separates the x label from
// the legend's top edge, else where they touch. The long black horizontal lines of the
// picture are, from the bottom up, the legend box's bottom and top edges and the plot frame's
// bottom; between the frame and the legend there must be two bands of ink (the tick labels,
// the x label), the lower one ending above the legend's top edge.
inline std::string legend_clear_of_x_label(const std::filesystem::path& png) {
  const Rgb im = read_rgb(png);
  if (!im.error.empty()) return im.error;
  auto long_black = [&](int y) {
    int n = 0;
    for (int x = 0; x < im.w; ++x) n += im.dark(x, y) ? 1 : 0;
    return n > im.w * 6 / 10;
  };
  // The first row of each drawn line (rows within 3 pixels are one line), top to bottom.
  std::vector<int> starts;
  for (int y = 0, last = -10; y < im.h; ++y)
    if (long_black(y)) {
      if (y > last + 3) starts.push_back(y);
      last = y;
    }
  if (starts.size() < 3) return "no legend box below a frame (" + std::to_string(starts.size()) +
                                " long black lines)";
  const int key_top = starts[starts.size() - 2];
  const int frame_bottom = starts[starts.size() - 3];
  // The frame's bottom line and its tick marks: skip the rows that are still part of it.
  int y = frame_bottom;
  while (y < key_top && long_black(y)) ++y;
  int bands = 0, last_ink = -1;
  bool in_band = false;
  for (; y < key_top; ++y) {
    bool ink = false;
    for (int x = 0; x < im.w && !ink; ++x) ink = im.inked(x, y);
    if (ink) last_ink = y;
    if (ink && !in_band) ++bands;
    in_band = ink;
  }
  if (bands < 2)
    return "one band of ink between the frame (y=" + std::to_string(frame_bottom) +
           ") and the legend (y=" + std::to_string(key_top) + "): the x label is inside the legend";
  if (last_ink >= key_top - 1)
    return "the x label touches the legend's top edge at y=" + std::to_string(key_top);
  return "";
}

}  // namespace erts::reports::testing
