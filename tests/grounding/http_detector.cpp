// grounding/http_detector.hpp against a real HTTP server on loopback, and one end-to-end VPG run in
// which both the detector and the model are reached over HTTP. Needs the compiled targets
// bimanual::grounding_http and bimanual::openai (the build defines BIMANUAL_HAS_GROUNDING_HTTP when it
// links them).

#if defined(BIMANUAL_HAS_GROUNDING_HTTP)

#include <bimanual/grounding/http_detector.hpp>
#include <bimanual/model/openai.hpp>

#include "grounding/kitchen.hpp"
#include "support/loopback_server.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <string>

using namespace bimanual;
using namespace bimanual::test;
using namespace std::chrono_literals;

namespace {

HttpDetectorOptions options_for(const loopback_server& s) {
  HttpDetectorOptions o;
  o.url = "http://127.0.0.1:" + std::to_string(s.port()) + "/detect";
  o.retry.base = 1ms;
  o.retry.cap = 5ms;
  o.jitter_seed = 7;
  o.connect_timeout = 2000ms;
  o.total_timeout = 5000ms;
  return o;
}

ScriptedResponse json_answer(const nlohmann::json& j, int status = 200) {
  ScriptedResponse r;
  r.status = status;
  r.body = j.dump();
  return r;
}

Mask block() {
  Mask m({8, 6});
  for (int y = 1; y < 4; ++y)
    for (int x = 2; x < 6; ++x) m.set(x, y);
  return m;
}

/// The image and prompts of a detector request body.
std::pair<RgbImage, std::vector<std::string>> read_request(const RecordedRequest& r) {
  const nlohmann::json j = r.json();
  const std::string url = j.at("image");
  return {decode_png(*base64_decode(url.substr(url.find(',') + 1)), "request").to_rgb(), j.at("prompts").get<std::vector<std::string>>()};
}

} // namespace

TEST_CASE("the HTTP detector posts the protocol's request and reads the detections") {
  loopback_server server;
  server.script("/detect", json_answer(detections_to_json({{"handle", 0.8, Box{1.5, 0.5, 5.5, 3.5}, block()}})));
  http_detector d(options_for(server));
  const RgbImage image({8, 6}, Rgb{5, 6, 7});
  const auto ds = d.detect(image, {"handle", "knob"});
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].label == "handle");
  CHECK(ds[0].mask == block());
  CHECK(d.last_attempts() == 1);
  const auto reqs = server.requests();
  REQUIRE(reqs.size() == 1);
  CHECK(reqs[0].method == "POST");
  CHECK(reqs[0].header("Content-Type") == "application/json");
  CHECK_FALSE(reqs[0].header("Authorization").has_value());
  const nlohmann::json body = reqs[0].json();
  CHECK(body["format"] == "bimanual-detect/1");
  CHECK(body["box_threshold"] == doctest::Approx(0.25));
  const auto [sent, prompts] = read_request(reqs[0]);
  CHECK(sent.data() == image.data());
  CHECK(prompts == std::vector<std::string>{"handle", "knob"});
}

TEST_CASE("the HTTP detector retries a busy service and sends the configured token") {
  loopback_server server;
  ScriptedResponse busy = json_answer({{"detail", "model loading"}}, 503);
  busy.headers.push_back({"Retry-After", "0"});
  server.script("/detect", busy);
  server.script("/detect", json_answer({{"detections", nlohmann::json::array()}}));
  ::setenv("BIMANUAL_TEST_DETECTOR_TOKEN", "s3cret-token", 1);
  HttpDetectorOptions o = options_for(server);
  o.api_key_env = "BIMANUAL_TEST_DETECTOR_TOKEN";
  http_detector d(o);
  ::unsetenv("BIMANUAL_TEST_DETECTOR_TOKEN");
  CHECK(d.detect(RgbImage({8, 6}), {"mug"}).empty());
  CHECK(d.last_attempts() == 2);
  REQUIRE(server.requests().size() == 2);
  CHECK(server.requests()[1].header("Authorization") == "Bearer s3cret-token");
}

TEST_CASE("the HTTP detector reports a refused request with its status and message, without retrying") {
  loopback_server server;
  server.script("/detect", json_answer({{"error", {{"message", "unknown prompt field"}}}}, 400));
  http_detector d(options_for(server));
  try {
    (void)d.detect(RgbImage({8, 6}), {"mug"});
    FAIL("no error");
  } catch (const detector_error& e) {
    CHECK(e.status() == 400);
    CHECK(e.server_message() == "unknown prompt field");
    CHECK(std::string(e.what()).find("HTTP 400 (unknown prompt field)") != std::string::npos);
  }
  CHECK(server.requests().size() == 1);
}

TEST_CASE("a detector answer that breaks the protocol is a parse error naming the URL and the path") {
  loopback_server server;
  server.script("/detect", json_answer({{"detections", {{{"label", "mug"}, {"score", 0.9}, {"mask", {{"size", {3, 3}}, {"counts", {9}}}}}}}}));
  const HttpDetectorOptions o = options_for(server);
  http_detector d(o);
  try {
    (void)d.detect(RgbImage({8, 6}), {"mug"});
    FAIL("no error");
  } catch (const parse_error& e) {
    CHECK(e.file() == "detector " + o.url);
    CHECK(e.json_path() == "$.detections[0].mask.size");
  }
}

TEST_CASE("an unreachable detector fails after its attempts") {
  HttpDetectorOptions o;
  {
    loopback_server gone;
    o = options_for(gone);
  } // the port is closed now
  o.retry.max_attempts = 2;
  http_detector d(o);
  CHECK_THROWS_AS((void)d.detect(RgbImage({8, 6}), {"mug"}), detector_error);
  CHECK(d.last_attempts() == 2);
  HttpDetectorOptions ftp;
  ftp.url = "ftp://x";
  CHECK_THROWS_AS(http_detector{ftp}, error);
}

TEST_CASE("VPG end to end over HTTP: a detector service and an OpenAI-compatible model on loopback") {
  const Kitchen& k = kitchen();
  truth_detector truth(k.scene);
  k.configure(truth);
  loopback_server server;
  server.respond_with("/detect", [&](const RecordedRequest& r) {
    const auto [image, prompts] = read_request(r);
    return json_answer(detections_to_json(truth.detect(image, prompts)));
  });
  server.respond_with("/v1/chat/completions", [&](const RecordedRequest& r) {
    // Rebuild what the perfect model needs from the wire format: the schema's name and the user text.
    const nlohmann::json j = r.json();
    ChatRequest q;
    q.schema = ResponseSchema{j["response_format"]["json_schema"]["name"], nlohmann::json::object(), true};
    q.messages.push_back(Message::system(""));
    Message user;
    for (const auto& part : j["messages"][1]["content"])
      if (part["type"] == "text") user.content.push_back(ContentPart::of_text(part["text"]));
    q.messages.push_back(user);
    return ok_text(k.answer(q));
  });
  OpenAIClientOptions mo;
  mo.base_url = server.base_url();
  mo.api_key_env = "";
  mo.model = "loopback-vlm";
  openai_client model(mo);
  http_detector detector(options_for(server));
  view_set views = k.local_views();
  depth_raycaster rc;
  const VpgResult r = ground_scene(Kitchen::info(), k.overview_view(), views, model, detector, rc);
  CHECK(r.scene.object_points.size() == 3);
  CHECK(r.scene.interaction_points.size() == 7);
  CHECK(r.model_calls == 4);
  CHECK(r.usage.total_tokens == 4 * 15);
  const Scene back = io::parse_scene(io::scene_to_json(r.scene).dump(), "end-to-end");
  CHECK(back.interaction_points.size() == 7);
  bool button = false;
  for (const auto& p : back.interaction_points)
    if (p.descriptor.part == "button") {
      button = true;
      CHECK((p.position - k.anchors.at({"microwave", "button"})).norm() < 0.02);
    }
  CHECK(button);
}

#endif
