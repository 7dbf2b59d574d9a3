// grounding/image_io.hpp: colour and depth image files.

#include <bimanual/grounding/image_io.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

using namespace bimanual;

TEST_CASE("a binary PPM decodes, comments and all") {
  std::string ppm = "P6\n# made by a test\n2 1\n255\n";
  ppm += std::string("\x01\x02\x03\xff\x80\x00", 6);
  const RgbImage im = decode_rgb_image(ppm, "a.ppm");
  CHECK(im.size() == ImageSize{2, 1});
  CHECK(im.at(1, 0) == Rgb{255, 128, 0});
  CHECK_THROWS_WITH_AS((void)decode_rgb_image("P6\n2 1\n255\n\x01", "b.ppm"), "b.ppm: the image data holds 1 bytes, expected 6", error);
  CHECK_THROWS_WITH_AS((void)decode_rgb_image("hello", "c.txt"), "c.txt: not a PNG or binary PPM (P6) image", error);
}

TEST_CASE("16-bit depth PNGs and PGMs are scaled to metres") {
  DepthSettings mm;
  mm.scale = 0.001;
  const std::string png = encode_png_gray16({3, 2}, {0, 1000, 1500, 2000, 65535, 7});
  const DepthImage d = decode_depth_image(png, "d.png", mm);
  CHECK(d.at(0, 0) == 0.0f); // no depth stays no depth
  CHECK(d.at(1, 0) == doctest::Approx(1.0));
  CHECK(d.at(2, 0) == doctest::Approx(1.5));
  CHECK(d.at(1, 1) == doctest::Approx(65.535));
  std::string pgm = "P5\n2 1\n65535\n";
  pgm += std::string("\x03\xe8\x07\xd0", 4);
  const DepthImage p = decode_depth_image(pgm, "d.pgm", mm);
  CHECK(p.at(0, 0) == doctest::Approx(1.0));
  CHECK(p.at(1, 0) == doctest::Approx(2.0));
  CHECK_THROWS_AS((void)decode_depth_image(encode_png(RgbImage({2, 2})), "rgb.png", mm), error);
}

TEST_CASE("PFM depth round-trips with rows bottom first on disk") {
  DepthImage d({3, 2});
  d.set(0, 0, 1.25f);
  d.set(2, 1, 7.5f);
  d.set(1, 1, std::numeric_limits<float>::infinity());
  const std::string pfm = encode_pfm(d);
  CHECK(pfm.rfind("Pf\n3 2\n-1.0\n", 0) == 0);
  const DepthImage back = decode_depth_image(pfm, "d.pfm", DepthSettings{});
  CHECK(back.at(0, 0) == 1.25f);
  CHECK(back.at(2, 1) == 7.5f);
  CHECK(std::isinf(back.at(1, 1)));
  CHECK(back.at(1, 0) == 0.0f);
}

TEST_CASE("image files are written and read back") {
  RgbImage im({4, 4}, Rgb{10, 20, 30});
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/bimanual_grounding_image_io.png";
  save_png(path, im);
  CHECK(load_rgb_image(path).data() == im.data());
  std::remove(path.c_str());
  CHECK_THROWS_AS((void)load_rgb_image(path), file_error);
}
