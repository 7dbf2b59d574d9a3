// The skill prototypes shipped in skills/: they load, cover the paper's six tasks and common
// household and retail manipulation, and every sequence respects hand occupancy.
#include <bimanual/skills/library.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

using namespace bimanual;

namespace {

// A hand during a simple replay of a sequence template.
struct SimHand {
  enum class State { free, holding, unknown } state = State::free;
  std::string held; // the template of what it holds; "" while not yet named by the sequence
};

bool lets_go(const TemplateAction& a) { return a.action == Primitive::release || a.action == Primitive::put; }

// Replays `s.sequence` from its hand preconditions and lists every step that breaks hand
// occupancy: a grasp with a busy hand, or of what the other hand keeps; put, pour or release with
// an empty hand; pressing, pushing, pulling, lifting or rotating with a hand busy with something
// else; using a hand whose precondition is "any"; an idle hand naming a point it does not hold.
std::vector<std::string> occupancy_problems(const SkillPrototype& s) {
  std::vector<std::string> problems;
  SimHand hands[2];
  for (Hand h : {Hand::right, Hand::left}) {
    SimHand& sim = hands[static_cast<int>(h)];
    switch (s.hands.of(h)) {
      case HandRequirement::free: sim.state = SimHand::State::free; break;
      case HandRequirement::holding: sim.state = SimHand::State::holding; break;
      case HandRequirement::any: sim.state = SimHand::State::unknown; break;
    }
  }
  for (std::size_t i = 0; i < s.sequence.size(); ++i) {
    const TemplateTuple& t = s.sequence[i];
    auto problem = [&](Hand h, const std::string& what) {
      problems.push_back("tuple " + std::to_string(i) + ", " + std::string(to_string(h)) + " hand: " + what);
    };
    // A hand holding an item not yet named takes the name of the first point that refers to it.
    for (Hand h : {Hand::right, Hand::left}) {
      SimHand& sim = hands[static_cast<int>(h)];
      const TemplateAction& a = t.of(h);
      if (sim.state == SimHand::State::holding && sim.held.empty() && a.point &&
          (a.action == Primitive::idle || a.action == Primitive::release))
        sim.held = *a.point;
    }
    SimHand after[2] = {hands[0], hands[1]};
    for (Hand h : {Hand::right, Hand::left}) {
      const SimHand& sim = hands[static_cast<int>(h)];
      const SimHand& other_sim = hands[static_cast<int>(other(h))];
      const TemplateAction& a = t.of(h);
      const TemplateAction& o = t.of(other(h));
      SimHand& next = after[static_cast<int>(h)];
      if (sim.state == SimHand::State::unknown) {
        if (a.action != Primitive::idle || a.point) problem(h, "acts although its precondition is \"any\"");
        continue;
      }
      const bool holding = sim.state == SimHand::State::holding;
      switch (a.action) {
        case Primitive::idle:
          if (a.point && (!holding || *a.point != sim.held)) problem(h, "idles on " + *a.point + " without holding it");
          break;
        case Primitive::grasp:
          if (holding) problem(h, "grasps while holding " + sim.held);
          if (other_sim.state == SimHand::State::holding && a.point && *a.point == other_sim.held && !lets_go(o))
            problem(h, "grasps " + *a.point + ", which the other hand keeps");
          next.state = SimHand::State::holding;
          next.held = a.point.value_or("");
          break;
        case Primitive::release:
        case Primitive::put:
          if (!holding) problem(h, std::string(to_string(a.action)) + " with an empty hand");
          next.state = SimHand::State::free;
          next.held.clear();
          break;
        case Primitive::pour:
          if (!holding) problem(h, "pour with an empty hand");
          break;
        default:  // press, push, pull, lift, rotate
          if (holding && a.point != sim.held)
            problem(h, std::string(to_string(a.action)) + " on " + a.point.value_or("nothing") + " while holding " +
                           sim.held);
          break;
      }
    }
    hands[0] = after[0];
    hands[1] = after[1];
  }
  return problems;
}

bool uses(const SkillPrototype& s, Hand h) {
  for (const auto& t : s.sequence)
    if (t.of(h).action != Primitive::idle || t.of(h).point) return true;
  return false;
}

std::string slug(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) out += c;
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

SkillPrototype skill(Coordination c, HandPreconditions h, std::vector<TemplateTuple> seq) {
  SkillPrototype s;
  s.name = "test";
  s.coordination = c;
  s.hands = h;
  s.sequence = std::move(seq);
  return s;
}

TemplateAction act(Primitive p, const char* point = nullptr) {
  TemplateAction a;
  a.action = p;
  if (point) a.point = point;
  return a;
}

constexpr auto free_ = HandRequirement::free;
constexpr auto holding_ = HandRequirement::holding;
constexpr auto any_ = HandRequirement::any;

} // namespace

TEST_CASE("the occupancy check accepts a hand-over and rejects each kind of misuse") {
  using P = Primitive;
  const auto sep = Coordination::bimanual_separate_objects;
  CHECK(occupancy_problems(skill(sep, {holding_, free_}, {{act(P::release, "<x>"), act(P::grasp, "<x>")}})).empty());
  CHECK(occupancy_problems(skill(sep, {holding_, free_}, {{act(P::idle, "<x>"), act(P::grasp, "<x>")}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {holding_, free_}, {{act(P::grasp, "<y>"), act(P::idle)}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {free_, free_}, {{act(P::put, "<table>"), act(P::idle)}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {free_, free_}, {{act(P::pour, "<cup>"), act(P::idle)}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {free_, any_}, {{act(P::idle), act(P::press, "<button>")}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {holding_, free_}, {{act(P::idle, "<x>"), act(P::idle)}, {act(P::pull, "<door>"), act(P::idle)}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {free_, free_}, {{act(P::idle, "<x>"), act(P::idle)}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {free_, free_}, {{act(P::grasp, "<x>"), act(P::idle)}, {act(P::grasp, "<y>"), act(P::idle)}})).size() == 1);
  CHECK(occupancy_problems(skill(sep, {free_, free_}, {{act(P::grasp, "<x>"), act(P::idle)}, {act(P::lift, "<x>"), act(P::idle)}})).empty());
}

TEST_CASE("the shipped skill folder loads with at least 30 skills") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  MESSAGE("shipped skills: " << lib.size());
  CHECK(lib.size() >= 30);
  CHECK(lib.size() <= 45);
}

TEST_CASE("the shipped skills cover the paper's six tasks and common manipulation") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  for (const char* name : {
           // names the paper gives
           "grab an item with one hand", "grab two items with two hands", "open a lid",
           "pour from container A to container B",
           // throw away a trash
           "lift a lid and drop an item in",
           // water a flower
           "fill a container from a faucet by rotating its knob", "pour from a held container onto a target",
           // buy two bottles of coke
           "open a hinged door", "open a door and take out an item",
           // heat a lunch box
           "open a hinged door while holding an item", "put an item inside and close the door", "press a button",
           // pour a tea
           "pour into a container held by the other hand",
           // make a coffee
           "place a cup under a spout and press a button",
           // doors opening horizontally and vertically, drawers, lids, knobs
           "open a vertically hinged door by lifting it", "open a fold-down door by pulling it down", "close a door",
           "open a double door with two hands", "open a drawer", "close a drawer", "close a lid",
           "unscrew a lid while holding the container", "screw a lid on while holding the container", "turn a knob",
           // two hands, hand-over, inserting, placing
           "carry an object with two hands", "set down an object carried with two hands",
           "hand over an item from one hand to the other", "insert an item while supporting the receiver",
           "put an item into a container", "put an item onto a surface", "release an item", "push a cart with two hands"}) {
    CAPTURE(name);
    CHECK(lib.contains(name));
  }
}

TEST_CASE("the shipped copy of the FORMATS.md example skill is exactly that example") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  const SkillPrototype* s = lib.find("open a hinged door while holding an item");
  REQUIRE(s != nullptr);
  CHECK(s->coordination == Coordination::bimanual_separate_objects);
  REQUIRE(s->sequence.size() == 1);
  CHECK(s->sequence[0].right.action == Primitive::idle);
  CHECK(s->sequence[0].right.point == "<held item>");
  CHECK(s->sequence[0].left.action == Primitive::pull);
  CHECK(s->sequence[0].left.point == "<door handle>");
  CHECK(s->point_templates == std::vector<std::string>{"Object = Door, Visible = Closed, Affordance = Pull"});
  CHECK(s->hands == HandPreconditions{HandRequirement::holding, HandRequirement::free});
}

TEST_CASE("every shipped sequence respects hand occupancy") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  for (const SkillPrototype& s : lib) {
    CAPTURE(s.name);
    const auto problems = occupancy_problems(s);
    for (const auto& p : problems) MESSAGE(p);
    CHECK(problems.empty());
  }
}

TEST_CASE("every shipped skill's coordination matches the hands its sequence uses") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  for (const SkillPrototype& s : lib) {
    CAPTURE(s.name);
    if (s.coordination == Coordination::unimanual) {
      CHECK(uses(s, Hand::right));
      CHECK_FALSE(uses(s, Hand::left));
      CHECK(s.hands.left == HandRequirement::any);
    } else {
      CHECK(uses(s, Hand::right));
      CHECK(uses(s, Hand::left));
      CHECK(s.hands.right != HandRequirement::any);
      CHECK(s.hands.left != HandRequirement::any);
    }
  }
}

TEST_CASE("every shipped skill is documented and sits in a file named after it") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  for (const SkillPrototype& s : lib) {
    CAPTURE(s.name);
    CHECK_FALSE(s.description.empty());
    CHECK_FALSE(s.aliases.empty());
    CHECK_FALSE(s.tags.empty());
    CHECK(std::filesystem::path(s.source).filename().string() == slug(s.name) + ".json");
    for (const auto& t : s.sequence)
      for (Hand h : {Hand::right, Hand::left})
        if (t.of(h).action != Primitive::idle || t.of(h).point) CHECK_FALSE(t.of(h).reason.empty());
  }
}
