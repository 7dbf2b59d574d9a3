#include <bimanual/world/conditions.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

const std::string file = "scene.json";
const std::string path = "$.world.actions[3].requires[0]";

struct symbols_fixture {
  WorldSymbols sy;
  object_index microwave, lunch_box, cup;
  symbols_fixture() {
    microwave = sy.add_object("microwave");
    lunch_box = sy.add_object("lunch_box");
    cup = sy.add_object("cup");
    sy.add_object("lunch box");
  }
  Condition cond(const std::string& text, ConditionScope scope = {}) {
    return parse_condition(text, sy, scope, file, path);
  }
  Assignment assign(const std::string& text, ConditionScope scope = {}) {
    return parse_assignment(text, sy, scope, file, path);
  }
  /// The parse_error message for `text` as a condition.
  std::string cond_error(const std::string& text, ConditionScope scope = {}) {
    try {
      (void)cond(text, scope);
    } catch (const parse_error& e) {
      CHECK(e.file() == file);
      CHECK(e.json_path() == path);
      return e.what();
    }
    FAIL("no error for " << text);
    return {};
  }
  std::string assign_error(const std::string& text, ConditionScope scope = {}) {
    try {
      (void)assign(text, scope);
    } catch (const parse_error& e) {
      CHECK(e.json_path() == path);
      return e.what();
    }
    FAIL("no error for " << text);
    return {};
  }
};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

} // namespace

TEST_CASE_FIXTURE(symbols_fixture, "conditions: a key comparison compiles to object index, key and value ids") {
  const Condition c = cond("microwave.door == open");
  CHECK(c.kind == Condition::Kind::equals);
  CHECK_FALSE(c.negated);
  CHECK(c.subject == ObjectRef{ObjectRef::Kind::named, microwave});
  CHECK(sy.key_name(c.key) == "door");
  CHECK_FALSE(c.value.is_key);
  CHECK(sy.value_name(c.value.value) == "open");
  CHECK(c.text == "microwave.door == open");

  const Condition n = cond("  cup.contains   !=   none ");
  CHECK(n.kind == Condition::Kind::not_equals);
  CHECK(n.value.value == none_value);
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: a value may be another object's key, a number or quoted text") {
  const Condition c = cond("cup.contains == lunch_box.contains");
  REQUIRE(c.value.is_key);
  CHECK(c.value.object.index == lunch_box);
  CHECK(sy.key_name(c.value.key) == "contains");
  CHECK(sy.value_name(cond("cup.level == 0.25").value.value) == "0.25");
  CHECK(sy.value_name(cond("cup.level == -3").value.value) == "-3");
  CHECK(sy.value_name(cond("cup.label == 'extra hot'").value.value) == "extra hot");
  CHECK(cond("'lunch box'.temperature == hot").subject.index == *sy.find_object("lunch box"));
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: relations, holding and containers") {
  const Condition in = cond("lunch_box in microwave");
  CHECK(in.kind == Condition::Kind::in);
  CHECK(in.subject.index == lunch_box);
  CHECK(in.target.index == microwave);
  CHECK(cond("cup on microwave").kind == Condition::Kind::on);
  CHECK(cond("cup held").kind == Condition::Kind::held);
  const Condition hb = cond("cup held_by left");
  CHECK(hb.kind == Condition::Kind::held_by);
  CHECK(hb.hand == Hand::left);
  CHECK(cond("any in microwave").kind == Condition::Kind::any_in);
  CHECK(cond("any on microwave").kind == Condition::Kind::any_on);
  const Condition e = cond("empty microwave");
  CHECK(e.kind == Condition::Kind::empty);
  CHECK(e.subject.index == microwave);
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: not negates, twice restores") {
  CHECK(cond("not cup held").negated);
  CHECK(cond("not any in microwave").kind == Condition::Kind::any_in);
  CHECK_FALSE(cond("not not cup held").negated);
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: self is resolved where it names an object, held stays symbolic") {
  const Condition c = cond("self.door == open", ConditionScope{microwave, true, "an action"});
  CHECK(c.subject == ObjectRef{ObjectRef::Kind::named, microwave});
  const Condition h = cond("held.contains != none", ConditionScope{microwave, true, "an action"});
  CHECK(h.subject.kind == ObjectRef::Kind::held);
  CHECK(contains(cond_error("self.door == open", ConditionScope{no_object, false, "a goal"}), "\"self\" in a goal"));
  CHECK(contains(cond_error("held.contains == tea", ConditionScope{no_object, false, "a goal"}), "\"held\" in a goal"));
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: a single = is rejected with the path, the text and a hint") {
  const std::string m = cond_error("microwave.door = open");
  CHECK(contains(m, "scene.json: $.world.actions[3].requires[0]: expected a condition such as \"microwave.door == open\""));
  CHECK(contains(m, "got \"microwave.door = open\""));
  CHECK(contains(m, "column 16"));
  CHECK(contains(m, "assigns"));
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: unknown objects, stray text and bad characters are errors") {
  const std::string unknown = cond_error("micowave.door == open");
  CHECK(contains(unknown, "expected an object named in world.objects or by an interaction point"));
  CHECK(contains(unknown, "\"micowave\" in \"micowave.door == open\""));
  CHECK(contains(cond_error("microwave.door == open please"), "\"please\" where the end of the text should be"));
  CHECK(contains(cond_error("microwave.door == "), "the end of the text where a value"));
  CHECK(contains(cond_error("microwave.door > 3"), "the character '>'"));
  CHECK(contains(cond_error(""), "an empty text"));
  CHECK(contains(cond_error("cup held_by middle"), "right or left"));
  CHECK(contains(cond_error("cup near microwave"), "after the object"));
  CHECK(contains(cond_error("cup.label == 'open"), "unterminated quote"));
  CHECK(contains(cond_error("not"), "a condition after \"not\""));
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: assignments to one object and to each object in or on one") {
  const Assignment a = assign("microwave.power = on");
  CHECK(a.kind == Assignment::Kind::object);
  CHECK(a.target.index == microwave);
  CHECK(sy.key_name(a.key) == "power");
  CHECK(sy.value_name(a.value.value) == "on");
  const Assignment e = assign("each in microwave: temperature = hot");
  CHECK(e.kind == Assignment::Kind::each_in);
  CHECK(e.target.index == microwave);
  CHECK(sy.key_name(e.key) == "temperature");
  CHECK(assign("each on microwave: contains = cup.contains").value.is_key);
  CHECK(assign("held.contains = water").target.kind == ObjectRef::Kind::held);
}

TEST_CASE_FIXTURE(symbols_fixture, "conditions: malformed assignments name what was expected") {
  const std::string m = assign_error("microwave.door == open");
  CHECK(contains(m, "expected an effect such as \"microwave.door = open\""));
  CHECK(contains(m, "compares"));
  CHECK(contains(assign_error("each in microwave temperature = hot"), "\":\" after the container"));
  CHECK(contains(assign_error("microwave = open"), "\".KEY = VALUE\" after the object"));
  CHECK(contains(assign_error("each in oven: temperature = hot"), "\"oven\""));
}

TEST_CASE("conditions: symbols intern keys and values once, none is value 0") {
  WorldSymbols sy;
  CHECK(sy.value_name(none_value) == "none");
  CHECK(sy.intern_value("open") == sy.intern_value("open"));
  const key_id door = sy.intern_key("door");
  REQUIRE(sy.find_key("door"));
  CHECK(*sy.find_key("door") == door);
  CHECK(sy.intern_key("door") == door);
  CHECK_FALSE(sy.find_key("lid"));
  CHECK(sy.value_count() == 2);
}

TEST_CASE("conditions: bare words are letters, digits, underscores and hyphens") {
  CHECK(is_condition_word("lunch_box"));
  CHECK(is_condition_word("7-up"));
  CHECK_FALSE(is_condition_word("lunch box"));
  CHECK_FALSE(is_condition_word("door.state"));
  CHECK_FALSE(is_condition_word(""));
}
