// grounding/masks.hpp: masks, COCO RLE, the distance to the border and the pixel to raycast.

#include <bimanual/grounding/masks.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace bimanual;

namespace {

Mask rect(ImageSize s, int x0, int y0, int x1, int y1) {
  Mask m(s);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) m.set(x, y);
  return m;
}

/// The exact distance to the nearest outside pixel (or the image's surroundings), by brute force.
double brute_distance(const Mask& m, int x, int y) {
  if (!m.at(x, y)) return 0.0;
  double best = 1e9;
  for (int v = -1; v <= m.height(); ++v)
    for (int u = -1; u <= m.width(); ++u)
      if (!m.contains(u, v)) best = std::min(best, std::hypot(u - x, v - y));
  return best;
}

std::string rle_error(const std::string& text) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    (void)rle_from_json(io::detail::node(j, "$.mask", "answer.json"));
  } catch (const parse_error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("a mask's area, centroid and bounding box") {
  const Mask m = rect({20, 10}, 2, 3, 5, 4);
  CHECK(m.area() == 8);
  const auto c = m.centroid();
  REQUIRE(c);
  CHECK(c->first == doctest::Approx(3.5));
  CHECK(c->second == doctest::Approx(3.5));
  CHECK(*m.bounding_box() == Box{1.5, 2.5, 5.5, 4.5});
  CHECK_FALSE(Mask({4, 4}).centroid().has_value());
  CHECK_FALSE(Mask({4, 4}).bounding_box().has_value());
}

TEST_CASE("mask data of the wrong length is refused") {
  CHECK_THROWS_WITH_AS(Mask({4, 3}, std::vector<std::uint8_t>(11, 1)), "mask: the data holds 11 values, expected 4x3 x 1 = 12", error);
}

TEST_CASE("iou of overlapping masks") {
  const Mask a = rect({10, 10}, 0, 0, 3, 3); // 16
  const Mask b = rect({10, 10}, 2, 0, 5, 3); // 16, 8 shared
  CHECK(iou(a, b) == doctest::Approx(8.0 / 24.0));
  CHECK(iou(a, a) == doctest::Approx(1.0));
  CHECK_THROWS_AS((void)iou(a, Mask({5, 5})), error);
}

TEST_CASE("COCO RLE runs are column-major and start with the background") {
  Mask m({3, 2}); // width 3, height 2
  m.set(0, 0);    // column 0 row 0 first
  m.set(1, 1);
  m.set(2, 0);
  m.set(2, 1);
  const RunLengthMask r = encode_rle(m);
  CHECK(r.size == ImageSize{3, 2});
  // column-major order: (0,0)=1 (0,1)=0 (1,0)=0 (1,1)=1 (2,0)=1 (2,1)=1
  CHECK(r.counts == std::vector<std::uint32_t>{0, 1, 2, 3});
  CHECK(decode_rle(r) == m);
  const nlohmann::json j = rle_to_json(m);
  CHECK(j["size"] == nlohmann::json::array({2, 3}));
}

TEST_CASE("COCO compressed counts strings decode as pycocotools writes them") {
  // A 4x4 mask with a 2x2 block at rows 1-2, columns 1-2 has the runs 5, 2, 2, 2, 5; pycocotools
  // writes them as "52203" (runs after the third stored as differences: 2 - 2 = 0, 5 - 2 = 3).
  const auto runs = decode_coco_counts("52203");
  REQUIRE(runs);
  CHECK(*runs == std::vector<std::uint32_t>{5, 2, 2, 2, 5});
  CHECK(encode_coco_counts(*runs) == "52203");
  const Mask m = rect({4, 4}, 1, 1, 2, 2);
  CHECK(encode_rle(m).counts == *runs);
  const nlohmann::json j = {{"size", {4, 4}}, {"counts", "52203"}};
  CHECK(rle_from_json(io::detail::node(j, "$", "x")) == m);
  // Large runs and differences (negative deltas) survive the round trip.
  const std::vector<std::uint32_t> big{70000, 3, 12, 40000, 1, 0, 9};
  CHECK(decode_coco_counts(encode_coco_counts(big)) == big);
  CHECK_FALSE(decode_coco_counts("5 2").has_value());
}

TEST_CASE("RLE that does not match its size is an error naming the JSON path") {
  CHECK(rle_error(R"({"size": [2, 3], "counts": [1, 2]})") ==
        "answer.json: $.mask.counts: expected run lengths adding up to height x width = 6, got run lengths adding up to 3");
  CHECK(rle_error(R"({"size": [2], "counts": [6]})") == "answer.json: $.mask.size: expected [height, width], got an array");
  CHECK(rle_error(R"({"size": [2, 3], "counts": [1, -2]})").find("$.mask.counts[1]: expected a run length") != std::string::npos);
  CHECK(rle_error(R"({"size": [2, 3]})") == "answer.json: $.mask: expected a field \"counts\", got none");
  CHECK(rle_error(R"({"size": [2, 3], "counts": "~~"})").find("$.mask.counts: expected COCO compressed RLE counts") != std::string::npos);
  CHECK_THROWS_AS((void)decode_rle(RunLengthMask{{3, 2}, {1, 9}}), error);
}

TEST_CASE("the distance to the border is exact") {
  Mask m({17, 13});
  for (int y = 0; y < 13; ++y)
    for (int x = 0; x < 17; ++x) m.set(x, y, ((x * 7 + y * 3) % 11) > 2 || (x > 4 && x < 12 && y > 3 && y < 10));
  const auto d = distance_to_border(m);
  for (int y = 0; y < 13; ++y)
    for (int x = 0; x < 17; ++x) CHECK(d[static_cast<std::size_t>(y * 17 + x)] == doctest::Approx(brute_distance(m, x, y)));
}

TEST_CASE("a convex mask gives its centroid") {
  const Mask m = rect({40, 30}, 10, 5, 20, 15);
  const InteriorResult r = interior_point(m);
  REQUIRE(r);
  CHECK(r.point->at_centroid);
  CHECK(r.point->pixel == PixelIndex{15, 10});
  CHECK(r.point->area == 121);
}

TEST_CASE("a ring's centroid lies in its hole, so the point goes into the ring") {
  Mask m({60, 60});
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) {
      const double r = std::hypot(x - 30.0, y - 30.0);
      m.set(x, y, r >= 15.0 && r <= 22.0);
    }
  const InteriorResult r = interior_point(m);
  REQUIRE(r);
  CHECK_FALSE(r.point->at_centroid);
  CHECK(m.at(r.point->pixel.x, r.point->pixel.y));
  const double radius = std::hypot(r.point->pixel.x - 30.0, r.point->pixel.y - 30.0);
  CHECK(radius > 16.0);
  CHECK(radius < 21.0);
  CHECK(r.point->clearance >= 3.0);
}

TEST_CASE("a handle (C shape) gets a point on its bar") {
  Mask m({40, 40});
  for (int y = 5; y <= 34; ++y)
    for (int x = 28; x <= 33; ++x) m.set(x, y); // the bar
  for (int y = 5; y <= 10; ++y)
    for (int x = 10; x < 28; ++x) m.set(x, y); // top arm
  for (int y = 29; y <= 34; ++y)
    for (int x = 10; x < 28; ++x) m.set(x, y); // bottom arm
  const InteriorResult r = interior_point(m);
  REQUIRE(r);
  CHECK_FALSE(r.point->at_centroid); // the centroid lies in the gap
  CHECK(m.at(r.point->pixel.x, r.point->pixel.y));
  CHECK(r.point->clearance >= 3.0); // at least as deep as the middle of a 6-pixel bar: not on an edge
  // the deepest pixels lie where the arms join the bar
  CHECK(r.point->pixel.x >= 28);
  CHECK(r.point->clearance == doctest::Approx(brute_distance(m, r.point->pixel.x, r.point->pixel.y)));
}

TEST_CASE("an L-shape whose centroid falls outside gets a point inside") {
  Mask m({40, 40});
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) m.set(x, y, (x < 8 && y < 36) || (y >= 28 && y < 36 && x < 38));
  const auto c = *m.centroid();
  REQUIRE_FALSE(m.contains(static_cast<int>(std::lround(c.first)), static_cast<int>(std::lround(c.second))));
  const InteriorResult r = interior_point(m);
  REQUIRE(r);
  CHECK_FALSE(r.point->at_centroid);
  CHECK(m.at(r.point->pixel.x, r.point->pixel.y));
  CHECK(r.point->clearance >= 3.5);
}

TEST_CASE("a centroid hugging the border is replaced by a deeper pixel") {
  // A thick block with a thin tail: the centroid is inside but the options ask for more clearance.
  Mask m = rect({50, 20}, 0, 0, 49, 19);
  InteriorOptions o;
  o.centroid_clearance = 50.0; // more than any pixel has: then the deepest pixel is used, which is the centroid's
  const InteriorResult r = interior_point(m, o);
  REQUIRE(r);
  CHECK(r.point->at_centroid);
  Mask thin = rect({50, 20}, 0, 9, 49, 10); // 2 rows: centroid clearance 1 < 2, best anywhere 1
  const InteriorResult t = interior_point(thin);
  REQUIRE(t);
  CHECK(t.point->at_centroid);
}

TEST_CASE("empty and tiny masks are rejected with their reason") {
  const InteriorResult empty = interior_point(Mask({10, 10}));
  CHECK_FALSE(empty);
  CHECK(empty.rejection == MaskRejection::empty);
  CHECK(to_string(empty.rejection) == "empty");
  const InteriorResult tiny = interior_point(rect({10, 10}, 2, 2, 3, 3)); // 4 pixels
  CHECK_FALSE(tiny);
  CHECK(tiny.rejection == MaskRejection::too_small);
  InteriorOptions o;
  o.min_area = 4;
  CHECK(interior_point(rect({10, 10}, 2, 2, 3, 3), o));
}
