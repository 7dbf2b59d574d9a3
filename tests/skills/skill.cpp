#include <bimanual/skills/skill.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

static_assert(parse_coordination("bimanual_same_object") == Coordination::bimanual_same_object);
static_assert(!parse_coordination("bimanual").has_value());
static_assert(is_point_template("<held item>"));
static_assert(!is_point_template("held item"));

TEST_CASE("coordination names round-trip and unknown names are rejected") {
  for (Coordination c :
       {Coordination::unimanual, Coordination::bimanual_same_object, Coordination::bimanual_separate_objects})
    CHECK(parse_coordination(to_string(c)) == c);
  CHECK(to_string(Coordination::bimanual_separate_objects) == "bimanual_separate_objects");
  CHECK_FALSE(parse_coordination("Unimanual").has_value());
  CHECK_FALSE(parse_coordination("").has_value());
}

TEST_CASE("hand requirement names round-trip and unknown names are rejected") {
  for (HandRequirement r : {HandRequirement::free, HandRequirement::holding, HandRequirement::any})
    CHECK(parse_hand_requirement(to_string(r)) == r);
  CHECK_FALSE(parse_hand_requirement("busy").has_value());
  HandPreconditions h{HandRequirement::holding, HandRequirement::free};
  CHECK(h.of(Hand::right) == HandRequirement::holding);
  CHECK(h.of(Hand::left) == HandRequirement::free);
}

TEST_CASE("a point template is text in angle brackets") {
  CHECK(is_point_template("<door handle>"));
  CHECK(is_point_template("<a>"));
  CHECK_FALSE(is_point_template("<>"));
  CHECK_FALSE(is_point_template("<   >"));
  CHECK_FALSE(is_point_template("<door> handle>"));
  CHECK_FALSE(is_point_template("<door handle"));
  CHECK_FALSE(is_point_template(""));
}

TEST_CASE("retrieval texts are the name followed by the aliases") {
  SkillPrototype s;
  s.name = "open a lid";
  s.aliases = {"lift a cover", "flip a lid up"};
  const auto texts = retrieval_texts(s);
  REQUIRE(texts.size() == 3);
  CHECK(texts[0] == "open a lid");
  CHECK(texts[2] == "flip a lid up");
}

TEST_CASE("a descriptor template is read into its fields") {
  const auto r = parse_descriptor_template("Object = Door, Part = Handle, Visible = Closed, Hinged, Opens Horizontally, "
                                           "Affordance = Pull, Push, Zone = left");
  REQUIRE(r.value.has_value());
  CHECK(r.error.empty());
  CHECK(r.value->object == "Door");
  CHECK(r.value->part == "Handle");
  REQUIRE(r.value->visible.size() == 3);
  CHECK(r.value->visible[1] == "Hinged");
  CHECK(r.value->affordances == PrimitiveSet{Primitive::pull, Primitive::push});
  CHECK(r.value->zone == "left");
}

TEST_CASE("descriptor keys are case-insensitive and only Object is required") {
  const auto r = parse_descriptor_template("object = Small Item");
  REQUIRE(r.value.has_value());
  CHECK(r.value->object == "Small Item");
  CHECK(r.value->part.empty());
  CHECK(r.value->affordances.empty());
}

TEST_CASE("malformed descriptor templates say what was expected") {
  auto error_of = [](const char* text) {
    const auto r = parse_descriptor_template(text);
    CHECK_FALSE(r.value.has_value());
    return r.error;
  };
  CHECK(error_of("Visible = Closed, Affordance = Pull").find("Object") != std::string::npos);
  CHECK(error_of("Object = Door, Colour = Red").find("Colour") != std::string::npos);
  CHECK(error_of("Object = Door, Object = Lid").find("at most once") != std::string::npos);
  CHECK(error_of("Object = Cup, Affordance = Grab").find("Grab") != std::string::npos);
  CHECK(error_of("Object = Cup, Zone = top").find("zone") != std::string::npos);
  CHECK(error_of("Object = , Part = Lid").find("value") != std::string::npos);
  CHECK(error_of("Door").find("Object = ...") != std::string::npos);
  CHECK(error_of("Object = Door,").find("empty") != std::string::npos);
  CHECK_FALSE(error_of("").empty());
}
