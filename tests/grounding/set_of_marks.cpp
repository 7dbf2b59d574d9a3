// grounding/set_of_marks.hpp: numbered marks drawn on an image.

#include <bimanual/grounding/set_of_marks.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

Mask block(ImageSize s, int x0, int y0, int x1, int y1) {
  Mask m(s);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) m.set(x, y);
  return m;
}

/// True when the label `text` is drawn at `origin` with the given colours (every dot checked).
bool label_drawn(const RgbImage& im, PixelIndex origin, const std::string& text, int scale, Rgb bg, Rgb ink) {
  RgbImage expected(im.size(), Rgb{1, 2, 3});
  draw_label(expected, origin, text, scale, bg, ink);
  const ImageSize s = label_size(text, scale);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (expected.at(origin.x + x, origin.y + y) != im.at(origin.x + x, origin.y + y)) return false;
  return true;
}

} // namespace

TEST_CASE("each mark's number is drawn in a box centred on its anchor") {
  const RgbImage base({160, 120}, Rgb{100, 100, 100});
  std::vector<Mark> marks{{1, {40, 30}, block({160, 120}, 20, 10, 60, 50)}, {12, {120, 80}, block({160, 120}, 100, 60, 140, 100)}};
  const RgbImage out = draw_marks(base, marks);
  const int scale = glyph_scale_for(base.size(), MarkStyle{});
  CHECK(scale == 1);
  const MarkStyle st;
  CHECK(label_drawn(out, label_origin(base.size(), {40, 30}, "1", scale), "1", scale, st.label_background, st.label_text));
  CHECK(label_drawn(out, label_origin(base.size(), {120, 80}, "12", scale), "12", scale, st.label_background, st.label_text));
  // The label box covers the anchor.
  const PixelIndex o = label_origin(base.size(), {120, 80}, "12", scale);
  const ImageSize ls = label_size("12", scale);
  CHECK(o.x <= 120);
  CHECK(o.x + ls.width > 120);
  CHECK(o.y <= 80);
  CHECK(o.y + ls.height > 80);
}

TEST_CASE("regions are outlined in their colour and tinted inside") {
  const RgbImage base({160, 120}, Rgb{100, 100, 100});
  std::vector<Mark> marks{{1, {5, 5}, block({160, 120}, 60, 40, 100, 80)}};
  const RgbImage out = draw_marks(base, marks);
  CHECK(out.at(60, 60) == mark_colour(0)); // border
  CHECK(out.at(100, 50) == mark_colour(0));
  const Rgb inside = out.at(90, 70);
  CHECK(inside != base.at(90, 70));
  CHECK(inside != mark_colour(0));
  CHECK(out.at(30, 100) == base.at(30, 100)); // untouched outside
  CHECK(mark_colour(1) != mark_colour(0));
  CHECK(mark_colour(10) == mark_colour(0));
}

TEST_CASE("labels near an edge are kept inside the image, and large images get larger digits") {
  const RgbImage base({320, 240}, Rgb{0, 90, 0});
  const RgbImage out = draw_marks(base, {{7, {0, 239}, Mask()}});
  const int scale = glyph_scale_for(base.size(), MarkStyle{});
  CHECK(scale == 1);
  const PixelIndex o = label_origin(base.size(), {0, 239}, "7", scale);
  CHECK(o.x == 0);
  CHECK(o.y == 240 - label_size("7", scale).height);
  CHECK(label_drawn(out, o, "7", scale, Rgb{0, 0, 0}, Rgb{255, 255, 255}));
  CHECK(glyph_scale_for({640, 480}, MarkStyle{}) == 3);
}

TEST_CASE("a mark whose mask does not match the image is refused") {
  const RgbImage base({160, 120});
  CHECK_THROWS_WITH_AS((void)draw_marks(base, {{3, {1, 1}, Mask({80, 60})}}),
                       "Set-of-Marks: the mask of mark 3: expected an image of 160x120, got 80x60", error);
  CHECK_THROWS_AS((void)draw_marks(base, {{-1, {1, 1}, Mask()}}), error);
}
