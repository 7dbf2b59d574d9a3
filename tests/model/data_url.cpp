#include <bimanual/model/data_url.hpp>

#include <doctest/doctest.h>

#include <cstdio>
#include <fstream>
#include <string>

using namespace bimanual;

TEST_CASE("base64 follows RFC 4648 test vectors") {
  CHECK(base64_encode("") == "");
  CHECK(base64_encode("f") == "Zg==");
  CHECK(base64_encode("fo") == "Zm8=");
  CHECK(base64_encode("foo") == "Zm9v");
  CHECK(base64_encode("foob") == "Zm9vYg==");
  CHECK(base64_encode("fooba") == "Zm9vYmE=");
  CHECK(base64_encode("foobar") == "Zm9vYmFy");
}

TEST_CASE("base64 decoding inverts encoding for every byte value") {
  std::string all;
  for (int i = 0; i < 256; ++i) all += static_cast<char>(i);
  CHECK(base64_decode(base64_encode(all)) == all);
  CHECK(base64_decode("Zm9vYg") == std::string("foob"));
  CHECK_FALSE(base64_decode("Zm9v*").has_value());
  CHECK_FALSE(base64_decode("Z").has_value());
}

TEST_CASE("a data URL carries the mime type and the base64 bytes") {
  CHECK(data_url("image/png", "\x89PNG") == "data:image/png;base64,iVBORw==");
}

TEST_CASE("image mime types come from the extension") {
  CHECK(image_mime_type("a/b/scene.PNG") == "image/png");
  CHECK(image_mime_type("x.jpeg") == "image/jpeg");
  CHECK(image_mime_type("x.jpg") == "image/jpeg");
  CHECK(image_mime_type("x.webp") == "image/webp");
  CHECK_FALSE(image_mime_type("notes.txt").has_value());
  CHECK_FALSE(image_mime_type("noext").has_value());
}

TEST_CASE("an image file becomes a data URL and a missing one is a file error") {
  const std::string path = "bimanual_model_test_image.png";
  {
    std::ofstream out(path, std::ios::binary);
    out << "\x89PNG\r\n";
  }
  CHECK(image_data_url_from_file(path) == "data:image/png;base64," + base64_encode("\x89PNG\r\n"));
  std::remove(path.c_str());
  CHECK_THROWS_AS((void)image_data_url_from_file(path), file_error);
  CHECK_THROWS_AS((void)image_data_url_from_file("scene.txt"), file_error);
}
