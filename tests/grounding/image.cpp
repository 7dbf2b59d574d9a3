// grounding/image.hpp: RGB and depth images and their sizes.

#include <bimanual/grounding/image.hpp>

#include <doctest/doctest.h>

using namespace bimanual;

TEST_CASE("an RGB image stores pixels row by row") {
  RgbImage im({4, 3}, Rgb{1, 2, 3});
  CHECK(im.at(3, 2) == Rgb{1, 2, 3});
  im.set(1, 2, {9, 8, 7});
  CHECK(im.at(1, 2) == Rgb{9, 8, 7});
  CHECK(im.data()[3 * (2 * 4 + 1)] == 9);
  im.set_clipped(-1, 0, {0, 0, 0});
  im.set_clipped(4, 0, {0, 0, 0});
  CHECK(im.at(0, 0) == Rgb{1, 2, 3});
}

TEST_CASE("image data of the wrong size is refused with the sizes") {
  CHECK_THROWS_WITH_AS(RgbImage({4, 3}, std::vector<std::uint8_t>(35)), "RGB image: the data holds 35 values, expected 4x3 x 3 = 36", error);
  CHECK_THROWS_WITH_AS(DepthImage({4, 3}, std::vector<float>(13)), "depth image: the data holds 13 values, expected 4x3 x 1 = 12", error);
  CHECK_THROWS_AS(RgbImage({0, 3}), error);
  CHECK_THROWS_AS(DepthImage({-2, 3}), error);
}

TEST_CASE("require_image_size names both sizes") {
  CHECK_NOTHROW(require_image_size({3, 2}, {3, 2}, "x"));
  CHECK_THROWS_WITH_AS(require_image_size({320, 240}, {160, 120}, "view \"a\": the RGB image"),
                       "view \"a\": the RGB image: expected an image of 320x240, got 160x120", error);
}
