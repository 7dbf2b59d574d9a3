// Tests of include/bimanual/io/json.hpp.
#include <bimanual/io/json.hpp>

#include "io/io_support.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <string>

using namespace bimanual;
using io_test::check_error;
using io_test::expect_parse_error;
using nlohmann::json;

namespace {

const std::string answer = "<model answer>";

/// A node at the root of `j`, labelled as a model answer.
io::detail::node root(const json& j) { return io::detail::node(j, "$", answer); }

} // namespace

TEST_CASE("the name lists follow the primitive declaration order") {
  CHECK(io::primitive_names() == "idle, grasp, release, put, press, push, pull, lift, rotate, pour");
  CHECK(io::affordance_names() == "grasp, release, put, press, push, pull, lift, rotate, pour");
}

TEST_CASE("a tuple from a model answer is read with its defaults") {
  const json j = json::parse(R"({"right": {"action": "press", "point": 44, "reason": "start"},
                                 "left": {"action": "release"}})");
  const BimanualTuple t = io::tuple_from_json(root(j));
  CHECK(t.right.action == Primitive::press);
  CHECK(t.right.point == std::optional<point_id>(44));
  CHECK(t.right.reason == "start");
  CHECK(t.left.action == Primitive::release);
  CHECK_FALSE(t.left.point.has_value());
  CHECK(t.left.reason.empty());
}

TEST_CASE("a bad tuple in a model answer names the answer and the path") {
  const json j = json::parse(R"([{"right": {"action": "idle"}, "left": {"action": "wave", "point": 3}}])");
  const parse_error e = expect_parse_error([&] { (void)io::tuples_from_json(root(j)); });
  check_error(e, answer, "$[0].left.action", "one of " + io::primitive_names());
}

TEST_CASE("tuples written and read back are identical") {
  BimanualTuple t;
  t.right = {Primitive::grasp, 31, "free hand"};
  t.left = {Primitive::idle, std::nullopt, ""};
  const json j = io::tuple_to_json(t);
  CHECK(j["left"]["point"].is_null());
  const BimanualTuple back = io::tuple_from_json(root(j));
  io_test::check_equal(t.right, back.right);
  io_test::check_equal(t.left, back.left);
}

TEST_CASE("affordances are written in declaration order and read back") {
  const PrimitiveSet s{Primitive::pour, Primitive::grasp, Primitive::lift};
  const json j = io::affordances_to_json(s);
  CHECK(j == json({"grasp", "lift", "pour"}));
  CHECK(io::affordances_from_json(root(j)) == s);
  CHECK(io::affordances_from_json(root(json::array())).empty());
}

TEST_CASE("an ordered document keeps the keys in the order written") {
  const Pose p{Vec3(1.0, 2.0, 3.0), 45.0};
  CHECK(io::pose_to_json<nlohmann::ordered_json>(p).dump() == R"({"position":[1.0,2.0,3.0],"heading_deg":45.0})");
  CHECK(io::pose_to_json(p).dump() == R"({"heading_deg":45.0,"position":[1.0,2.0,3.0]})");
}

TEST_CASE("a pose without a heading takes the given default") {
  const json j = json::parse(R"({"position": [1, 0, 2]})");
  CHECK(io::pose_from_json(root(j)).heading_deg == 0.0);
  CHECK(io::pose_from_json(root(j), 30.0).heading_deg == 30.0);
  CHECK(io::pose_from_json(root(j)).position == Vec3(1.0, 0.0, 2.0));
}

TEST_CASE("violation reports round-trip through JSON") {
  const Violation v{3, Who::left, ViolationCode::zone_violation, "left hand on right-zone point 41"};
  const json j = io::violation_to_json(v);
  CHECK(j == json::parse(R"({"tuple": 3, "hand": "left", "code": "zone_violation",
                             "message": "left hand on right-zone point 41"})"));
  const Violation back = io::violation_from_json(root(j));
  CHECK(back.tuple == 3);
  CHECK(back.hand == Who::left);
  CHECK(back.code == ViolationCode::zone_violation);
  CHECK(back.message == v.message);

  json bad = j;
  bad["code"] = "teleport";
  check_error(expect_parse_error([&] { (void)io::violation_from_json(root(bad)); }), answer, "$.code",
              "a violation code from FORMATS.md");
  bad = j;
  bad["hand"] = "middle";
  check_error(expect_parse_error([&] { (void)io::violation_from_json(root(bad)); }), answer, "$.hand",
              "one of right, left, both");
  bad = j;
  bad["tuple"] = -1;
  check_error(expect_parse_error([&] { (void)io::violation_from_json(root(bad)); }), answer, "$.tuple",
              "a tuple index of at least 0");
}

TEST_CASE("the hand state is written with point and object per hand") {
  HandState h;
  h.left = Grip{31, "lunch_box_1"};
  const json j = io::hand_state_to_json(h);
  CHECK(j["right"].is_null());
  CHECK(j["left"] == json::parse(R"({"point": 31, "object": "lunch_box_1"})"));
}

TEST_CASE("an unsigned id too large for 64 signed bits is rejected") {
  const json j = json::parse(R"({"action": "grasp", "point": 18446744073709551615})");
  check_error(expect_parse_error([&] { (void)io::hand_action_from_json(root(j)); }), answer, "$.point",
              "an integer that fits in 64 bits");
}

TEST_CASE("parse_document builds the same document as nlohmann's parser") {
  const std::string text = R"({"a": [1, -2, 3.5, "x", null, true, {"b": [[], {}]}], "c": {"d": 18446744073709551615}})";
  CHECK(io::detail::parse_document(text, answer) == json::parse(text));
  CHECK(io::detail::parse_document("[]", answer) == json::array());
  CHECK(io::detail::parse_document(" 7 ", answer) == json(7));
}

TEST_CASE("a number too large for a double is rejected at its own path") {
  struct Case {
    std::string text;
    std::string path;
  };
  const std::vector<Case> cases{
      {"1e999", "$"},
      {R"({"p": [1, 2, 1e999]})", "$.p[2]"},
      {R"({"a": [{"x": 1}, {"y": [0, {"z": -1e400}]}]})", "$.a[1].y[1].z"},
      {R"([[1, 2], [3, [4, 5e500]]])", "$[1][1][1]"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    const parse_error e = expect_parse_error([&] { (void)io::detail::parse_document(c.text, answer); });
    check_error(e, answer, c.path, "a finite number");
    CHECK(e.got().find("out of range") != std::string::npos);
  }
}

TEST_CASE("a key repeated in one object is rejected at the repeated key") {
  const parse_error e = expect_parse_error(
      [&] { (void)io::detail::parse_document(R"({"p": [{"id": 1, "id": 2}]})", answer); });
  check_error(e, answer, "$.p[0].id", "each key at most once in an object");
  // The same key in different objects is fine.
  CHECK_NOTHROW((void)io::detail::parse_document(R"([{"id": 1}, {"id": 2}])", answer));
}

TEST_CASE("invalid JSON is rejected at the root with line and column") {
  const parse_error e = expect_parse_error([&] { (void)io::detail::parse_document("{\n  \"a\": tru\n}", answer); });
  check_error(e, answer, "$", "valid JSON");
  INFO(e.got());
  CHECK(e.got().find("line 2, column") != std::string::npos);
  CHECK_THROWS_AS((void)io::detail::parse_document("{} {}", answer), parse_error);  // trailing content
}
