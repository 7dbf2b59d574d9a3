#pragma once
/// @file
/// Set-of-Marks: each region tinted and outlined in its own colour, its number drawn in a dark box
/// at the region's interior point, so a vision model can refer to regions by number.

#include <bimanual/error.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/grounding/masks.hpp>
#include <bimanual/grounding/png.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace bimanual {

/// One numbered region to draw.
struct Mark {
  int id = 0;         ///< the number shown (at least 0)
  PixelIndex anchor;  ///< where the number is drawn (the region's interior point)
  Mask mask;          ///< the region (may be empty: then only the number is drawn)
};

/// How marks look.
struct MarkStyle {
  double fill_alpha = 0.3; ///< how strongly a region is tinted with its colour (0 to 1)
  bool outline = true;     ///< draw each region's border in its colour
  int glyph_scale = 0;     ///< pixels per font dot; 0 picks max(1, image height / 160)
  Rgb label_background{0, 0, 0};      ///< the box behind a number
  Rgb label_text{255, 255, 255};      ///< the number's colour
};

/// The colour of mark `index` (a fixed palette of ten, repeating).
[[nodiscard]] inline Rgb mark_colour(std::size_t index) noexcept {
  static constexpr std::array<Rgb, 10> palette{{{230, 25, 75},  {60, 180, 75},  {255, 225, 25}, {0, 130, 200}, {245, 130, 48},
                                                {145, 30, 180}, {70, 240, 240}, {240, 50, 230}, {210, 245, 60}, {0, 128, 128}}};
  return palette[index % palette.size()];
}

namespace grounding_detail {

/// 5 x 7 dot glyphs of the digits 0-9, one byte per row, bit 4 the leftmost dot.
inline constexpr std::array<std::array<std::uint8_t, 7>, 10> digit_glyphs{{
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, // 0
    {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}, // 1
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, // 2
    {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}, // 3
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, // 4
    {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}, // 5
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, // 6
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}, // 7
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, // 8
    {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}, // 9
}};

} // namespace grounding_detail

/// The size in pixels of `digits` drawn at `scale` (5 x 7 dots a digit, one dot between digits,
/// a margin of one dot all round).
[[nodiscard]] constexpr ImageSize label_size(const std::string& digits, int scale) noexcept {
  const int n = static_cast<int>(digits.size());
  return {(n * 6 + 1) * scale, 9 * scale};
}

/// The top-left corner of the label box of `text` centred on `anchor`, moved to lie inside `image`.
[[nodiscard]] inline PixelIndex label_origin(ImageSize image, PixelIndex anchor, const std::string& text, int scale) noexcept {
  const ImageSize s = label_size(text, scale);
  const int x = std::clamp(anchor.x - s.width / 2, 0, std::max(0, image.width - s.width));
  const int y = std::clamp(anchor.y - s.height / 2, 0, std::max(0, image.height - s.height));
  return {x, y};
}

/// Draws the decimal `text` (digits only) with its box at `origin`, clipped to the image.
inline void draw_label(RgbImage& image, PixelIndex origin, const std::string& text, int scale, Rgb background, Rgb ink) {
  const ImageSize s = label_size(text, scale);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) image.set_clipped(origin.x + x, origin.y + y, background);
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (c < '0' || c > '9') throw error("Set-of-Marks: a label may hold digits only, got \"" + text + "\"");
    const auto& glyph = grounding_detail::digit_glyphs[static_cast<std::size_t>(c - '0')];
    const int gx = origin.x + (1 + static_cast<int>(k) * 6) * scale, gy = origin.y + scale;
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col)
        if (glyph[static_cast<std::size_t>(row)] & (0x10 >> col))
          for (int dy = 0; dy < scale; ++dy)
            for (int dx = 0; dx < scale; ++dx) image.set_clipped(gx + col * scale + dx, gy + row * scale + dy, ink);
  }
}

/// The pixels per font dot `style` gives for an image of `size`.
[[nodiscard]] constexpr int glyph_scale_for(ImageSize size, const MarkStyle& style) noexcept {
  return style.glyph_scale > 0 ? style.glyph_scale : std::max(1, size.height / 160);
}

/// A copy of `image` with `marks` drawn: regions tinted and outlined first (in order), then every
/// number, so numbers stay readable where regions overlap. A mark whose mask has another size than
/// the image, or a negative id, is a bimanual::error.
[[nodiscard]] inline RgbImage draw_marks(const RgbImage& image, const std::vector<Mark>& marks, const MarkStyle& style = {}) {
  RgbImage out = image;
  const double a = std::clamp(style.fill_alpha, 0.0, 1.0);
  const auto blend = [a](std::uint8_t base, std::uint8_t tint) {
    return static_cast<std::uint8_t>(std::lround((1.0 - a) * base + a * tint));
  };
  for (std::size_t i = 0; i < marks.size(); ++i) {
    const Mark& m = marks[i];
    if (m.id < 0) throw error("Set-of-Marks: mark " + std::to_string(i) + " has a negative id");
    if (m.mask.size().pixels() == 0) continue;
    require_image_size(image.size(), m.mask.size(), "Set-of-Marks: the mask of mark " + std::to_string(m.id));
    const Rgb c = mark_colour(i);
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x) {
        if (!m.mask.at(x, y)) continue;
        if (style.outline && m.mask.on_border(x, y)) {
          out.set(x, y, c);
        } else {
          const Rgb p = out.at(x, y);
          out.set(x, y, {blend(p.r, c.r), blend(p.g, c.g), blend(p.b, c.b)});
        }
      }
  }
  const int scale = glyph_scale_for(image.size(), style);
  for (const Mark& m : marks) {
    const std::string text = std::to_string(m.id);
    draw_label(out, label_origin(image.size(), m.anchor, text, scale), text, scale, style.label_background, style.label_text);
  }
  return out;
}

} // namespace bimanual
