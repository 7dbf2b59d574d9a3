// grounding/detector.hpp and grounding/detector_protocol.hpp: the Detector concept and its JSON protocol.

#include <bimanual/grounding/detector.hpp>
#include <bimanual/grounding/detector_protocol.hpp>

#include "support/renderer.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

struct minimal_detector {
  std::vector<Detection> detect(const RgbImage&, const std::vector<std::string>&) { return {}; }
};
struct wrong_signature {
  std::vector<Detection> detect(const RgbImage&) { return {}; }
};
static_assert(Detector<minimal_detector>);
static_assert(Detector<test::truth_detector>);
static_assert(!Detector<wrong_signature>);
static_assert(!Detector<int>);
static_assert(require_detector<minimal_detector>());

std::string parse_error_of(const std::string& text, ImageSize size = {4, 3}) {
  try {
    (void)parse_detections(text, size, "http://127.0.0.1:9/detect");
  } catch (const parse_error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("a request carries the image as a PNG data URL and the prompts") {
  RgbImage im({4, 3}, Rgb{9, 8, 7});
  const nlohmann::json j = detect_request_to_json(im, {"mug", "handle"}, {0.3, 0.2});
  CHECK(j["format"] == "bimanual-detect/1");
  CHECK(j["width"] == 4);
  CHECK(j["height"] == 3);
  CHECK(j["prompts"] == nlohmann::json::array({"mug", "handle"}));
  CHECK(j["box_threshold"] == doctest::Approx(0.3));
  CHECK(j["text_threshold"] == doctest::Approx(0.2));
  const std::string url = j["image"];
  REQUIRE(url.rfind("data:image/png;base64,", 0) == 0);
  CHECK(decode_png(*base64_decode(url.substr(22)), "req").to_rgb().data() == im.data());
}

TEST_CASE("an answer round-trips through the protocol") {
  Mask m({4, 3});
  m.set(1, 1);
  m.set(2, 1);
  m.set(2, 2);
  const std::vector<Detection> ds{{"handle", 0.75, Box{0.5, 0.5, 2.5, 2.5}, m}};
  const std::vector<Detection> back = parse_detections(detections_to_json(ds).dump(), {4, 3}, "mem");
  REQUIRE(back.size() == 1);
  CHECK(back[0].label == "handle");
  CHECK(back[0].score == doctest::Approx(0.75));
  CHECK(back[0].box == ds[0].box);
  CHECK(back[0].mask == m);
}

TEST_CASE("an answer without a box gets the mask's bounding box") {
  const auto ds = parse_detections(R"({"detections": [{"label": "knob", "score": 0.5, "mask": {"size": [3, 4], "counts": [4, 2, 6]}}]})",
                                   {4, 3}, "mem");
  REQUIRE(ds.size() == 1);
  // counts column-major: column 0 (3 pixels) + 1 pixel of column 1 outside, then (1,1), (1,2) inside
  CHECK(ds[0].mask.at(1, 1));
  CHECK(ds[0].mask.at(1, 2));
  CHECK(ds[0].mask.area() == 2);
  CHECK(ds[0].box == Box{0.5, 0.5, 1.5, 2.5});
}

TEST_CASE("a mask that does not match the image is an error naming the detection's path") {
  CHECK(parse_error_of(R"({"detections": [{"label": "mug", "score": 0.9, "mask": {"size": [6, 8], "counts": [48]}}]})") ==
        "http://127.0.0.1:9/detect: $.detections[0].mask.size: expected the image's size [3, 4] ([height, width]), got [6, 8]");
}

TEST_CASE("bad detector answers are errors naming their JSON path") {
  CHECK(parse_error_of("{}") == "http://127.0.0.1:9/detect: $: expected a field \"detections\", got none");
  CHECK(parse_error_of(R"({"detections": [{"score": 0.9, "mask": {"size": [3, 4], "counts": [12]}}]})") ==
        "http://127.0.0.1:9/detect: $.detections[0]: expected a field \"label\", got none");
  CHECK(parse_error_of(R"({"detections": [{"label": "a", "score": 1.5, "mask": {"size": [3, 4], "counts": [12]}}]})") ==
        "http://127.0.0.1:9/detect: $.detections[0].score: expected a score from 0 to 1, got the number 1.5");
  CHECK(parse_error_of(R"({"detections": [{"label": "a", "score": 0.5, "box": [3, 0, 1, 1], "mask": {"size": [3, 4], "counts": [12]}}]})")
            .find("$.detections[0].box: expected [x0, y0, x1, y1] with x0 <= x1") != std::string::npos);
  CHECK(parse_error_of("not json").find("$: expected valid JSON") != std::string::npos);
}

TEST_CASE("check_detections refuses a mask of another size than the image") {
  std::vector<Detection> ds{{"mug", 0.9, {}, Mask({4, 3})}, {"lid", 0.8, {}, Mask({8, 6})}};
  CHECK_THROWS_WITH_AS(check_detections(ds, {4, 3}, "view \"overview\""),
                       "view \"overview\": detection 1 (\"lid\"): the mask is 8x6 but the image is 4x3", error);
  ds.pop_back();
  CHECK_NOTHROW(check_detections(ds, {4, 3}, "v"));
  ds[0].score = std::nan("");
  CHECK_THROWS_AS(check_detections(ds, {4, 3}, "v"), error);
}

TEST_CASE("a detector error keeps the status and the server's message") {
  const detector_error e("detector http://x: HTTP 503", 503, "model loading");
  CHECK(e.status() == 503);
  CHECK(e.server_message() == "model loading");
  CHECK(std::string(e.what()) == "detector http://x: HTTP 503");
}
