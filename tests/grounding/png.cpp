// grounding/png.hpp (and detail/deflate.hpp): PNG encoding and decoding, zlib streams, data URLs.

#include <bimanual/grounding/png.hpp>
#include <bimanual/io/detail/reader.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

std::string fixture(const std::string& name) {
  return io::detail::read_text_file(std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/grounding/png/" + name);
}

RgbImage pattern(ImageSize s) {
  RgbImage im(s);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      im.set(x, y, {static_cast<std::uint8_t>((x * 37 + y * 11) % 256), static_cast<std::uint8_t>((x * 5 + y * 60) % 256),
                    static_cast<std::uint8_t>((x * y) % 256)});
  return im;
}

std::string decode_error(const std::string& bytes) {
  try {
    (void)decode_png(bytes, "img.png");
  } catch (const error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("crc32 and adler32 give the reference check values") {
  CHECK(grounding_detail::crc32("123456789") == 0xCBF43926u);
  CHECK(grounding_detail::adler32("Wikipedia") == 0x11E60398u);
}

TEST_CASE("zlib streams round-trip, repeats and all") {
  std::string text;
  for (int i = 0; i < 5000; ++i) text += static_cast<char>((i * i) % 7 + (i % 300 == 0 ? 100 : 0));
  text += std::string(70000, 'a'); // matches longer than 258 and distances up to the window
  const std::string z = grounding_detail::zlib_compress(text);
  CHECK(z.size() < text.size() / 10);
  CHECK(grounding_detail::zlib_decompress(z, text.size(), "t") == text);
  CHECK(grounding_detail::zlib_decompress(grounding_detail::zlib_compress(""), 0, "t").empty());
  CHECK_THROWS_AS((void)grounding_detail::zlib_decompress(z, text.size() - 1, "t"), error); // larger than the limit
  std::string broken = z;
  broken[broken.size() - 1] = static_cast<char>(broken.back() ^ 1);
  CHECK_THROWS_WITH_AS((void)grounding_detail::zlib_decompress(broken, text.size(), "t"), "t: the zlib checksum does not match", error);
}

TEST_CASE("an encoded PNG decodes to the same pixels") {
  const RgbImage im = pattern({37, 21});
  const std::string png = encode_png(im);
  CHECK(png.substr(1, 3) == "PNG");
  const PngImage d = decode_png(png, "mem");
  CHECK(d.size == ImageSize{37, 21});
  CHECK(d.channels == 3);
  CHECK(d.bit_depth == 8);
  CHECK(d.to_rgb().data() == im.data());
}

TEST_CASE("PNG files written by zlib with every filter type decode") {
  const RgbImage expected = pattern({23, 17});
  CHECK(decode_png(fixture("rgb8.png"), "rgb8.png").to_rgb().data() == expected.data());
  const PngImage rgba = decode_png(fixture("rgba8.png"), "rgba8.png");
  CHECK(rgba.channels == 4);
  CHECK(rgba.sample(5, 6, 3) == 200);
  CHECK(rgba.to_rgb().data() == expected.data());
  const PngImage g = decode_png(fixture("gray16.png"), "gray16.png");
  CHECK(g.bit_depth == 16);
  CHECK(g.channels == 1);
  bool all = true;
  for (int y = 0; y < 17; ++y)
    for (int x = 0; x < 23; ++x) all = all && g.sample(x, y, 0) == (x * 1000 + y * 97) % 65536;
  CHECK(all);
  const PngImage p = decode_png(fixture("palette8.png"), "palette8.png");
  CHECK(p.channels == 3);
  CHECK(p.sample(1, 1, 0) == 120); // index (1 + 1) % 4 = 2: (120, 135, 40)
  CHECK(p.sample(1, 1, 1) == 135);
  CHECK(p.sample(1, 1, 2) == 40);
}

TEST_CASE("16-bit grey PNGs round-trip") {
  std::vector<std::uint16_t> v(6 * 4);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint16_t>(i * 2700);
  const PngImage d = decode_png(encode_png_gray16({6, 4}, v), "mem");
  CHECK(d.bit_depth == 16);
  CHECK(d.samples == v);
}

TEST_CASE("damaged PNGs are errors naming the file and the damage") {
  CHECK(decode_error("GIF89a") == "img.png: PNG: not a PNG file (bad signature)");
  std::string png = encode_png(pattern({8, 8}));
  std::string bad_crc = png;
  bad_crc[20] = static_cast<char>(bad_crc[20] ^ 0x40); // inside IHDR
  CHECK(decode_error(bad_crc) == "img.png: PNG: the checksum of chunk \"IHDR\" does not match");
  CHECK(decode_error(png.substr(0, png.size() - 30)).find("img.png: PNG:") == 0);
}

TEST_CASE("a PNG data URL carries the image in base64") {
  const RgbImage im = pattern({5, 4});
  const std::string url = png_data_url(im);
  REQUIRE(url.rfind("data:image/png;base64,", 0) == 0);
  const auto bytes = base64_decode(url.substr(22));
  REQUIRE(bytes);
  CHECK(decode_png(*bytes, "url").to_rgb().data() == im.data());
}
