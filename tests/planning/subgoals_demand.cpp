// Hand-demand analysis of subgoal text (include/bimanual/planning/subgoals.hpp).
#include <bimanual/planning/subgoals.hpp>

#include <doctest/doctest.h>

#include "support/require.hpp"

#include <string>
#include <string_view>

using namespace bimanual;

namespace {

/// The first action of `text`, which the test expects to exist.
ObjectAction first_action(std::string_view text) {
  const HandDemand d = analyze_hand_demand(text);
  CHECK_FALSE(d.actions.empty());
  return d.actions.empty() ? ObjectAction{} : d.actions.front();
}

} // namespace

TEST_CASE("phrases of two hands demand two hands at once") {
  for (std::string_view text : {"lift the tray with both hands", "hold the box with two hands",
                                "carry the box with two hands", "grab two bottles", "pick up both cups",
                                "take a bottle in each hand", "lift the crate two-handed",
                                "fold the towel bimanually", "grab the cup and the saucer",
                                "take a pair of gloves", "press the button while pouring water",
                                "hold the cup with one hand and press the button with the other hand",
                                "grab the cup with the right hand and the lid with the left hand"}) {
    CAPTURE(text);
    CHECK(analyze_hand_demand(text).hands == 2);
  }
}

TEST_CASE("a single manipulation demands one hand") {
  for (std::string_view text : {"grasp the cup", "press the machine button", "open the microwave door",
                                "put the lunch box inside", "grab two bottles with one hand",
                                "grab the lunch box and put it on the tray", "pour the tea into the cup"}) {
    CAPTURE(text);
    CHECK(analyze_hand_demand(text).hands == 1);
  }
}

TEST_CASE("a subgoal without manipulation demands no hand") {
  const HandDemand d = analyze_hand_demand("walk to the counter and wait");
  CHECK(d.hands == 0);
  CHECK(d.actions.empty());
  CHECK(d.change() == HoldChange::none);
}

TEST_CASE("grasping verbs leave a hand holding the object") {
  for (std::string_view text : {"grasp the cup", "grab the cup", "pick up the cup", "pick the cup up", "take the cup",
                                "carry the cup", "grabbing the cup", "took the cup", "Lift the cup"}) {
    CAPTURE(text);
    const HandDemand d = analyze_hand_demand(text);
    CHECK(d.change() == HoldChange::holds);
    BIMANUAL_TEST_REQUIRE(d.primary_object() != nullptr);
    CHECK(d.primary_object()->name == "cup");
    CHECK(d.actions.front().effect == HandEffect::takes);
  }
}

TEST_CASE("placing verbs free the hand") {
  for (std::string_view text : {"put the cup on the tray", "place the cup on the tray", "drop the cup",
                                "release the cup", "hand over the cup to the cashier", "placed the cup on the tray",
                                "set the cup down", "insert the cup into the holder", "throw the cup away"}) {
    CAPTURE(text);
    const HandDemand d = analyze_hand_demand(text);
    CHECK(d.change() == HoldChange::frees);
    CHECK(d.actions.front().effect == HandEffect::frees);
    CHECK(d.actions.front().object.name == "cup");
  }
}

TEST_CASE("acting verbs neither take nor free") {
  for (std::string_view text : {"press the machine button", "open the microwave door", "close the fridge",
                                "pour the tea into the cup", "turn the knob", "push the drawer"}) {
    CAPTURE(text);
    const HandDemand d = analyze_hand_demand(text);
    CHECK(d.change() == HoldChange::none);
    CHECK(d.actions.front().effect == HandEffect::uses);
  }
}

TEST_CASE("grasping then placing in one subgoal leaves nothing held") {
  const HandDemand d = analyze_hand_demand("grab the cup and put it on the tray");
  BIMANUAL_TEST_REQUIRE(d.actions.size() == 2);
  CHECK(d.actions[0].effect == HandEffect::takes);
  CHECK(d.actions[1].effect == HandEffect::frees);
  CHECK(d.actions[1].object.name == "it");
  CHECK(d.change() == HoldChange::none);
}

TEST_CASE("object names are normalized: lower case, articles dropped") {
  CHECK(first_action("Grab THE Lunch Box").object.name == "lunch box");
  CHECK(first_action("pick up a bottle of coke").object.name == "bottle of coke");
  CHECK(first_action("lift the lid of the trash bin").object.name == "lid of trash bin");
  CHECK(first_action("grab two bottles").object.name == "bottles");
  CHECK(first_action("grab two bottles").object.count == 2);
  CHECK(normalize_object_name("  The Coffee  Machine ") == "coffee machine");
}

TEST_CASE("an indefinite article marks a new instance, a definite one a known object") {
  CHECK_FALSE(first_action("grab a bottle of coke").object.specific);
  CHECK_FALSE(first_action("grab another bottle of coke").object.specific);
  CHECK(first_action("grab the bottle of coke").object.specific);
  CHECK(first_action("grab bottles").object.specific);
}

TEST_CASE("while holding phrases name the held object in every common form") {
  struct example {
    std::string_view text;
    std::string_view held;
    std::string_view action_object;
  };
  for (const example& e : {example{"open the microwave door while holding the lunch box", "lunch box", "microwave door"},
                           example{"while still holding the cup, open the door", "cup", "door"},
                           example{"holding the cup, press the button", "cup", "button"},
                           example{"open the door, holding the cup", "cup", "door"},
                           example{"with the kettle in the right hand, open the lid of the teapot", "kettle",
                                   "lid of teapot"},
                           example{"open the door while the left hand holds the cup", "cup", "door"},
                           example{"keep holding the cup and close the door", "cup", "door"},
                           example{"while keeping the cup in hand, close the door", "cup", "door"}}) {
    CAPTURE(e.text);
    const HandDemand d = analyze_hand_demand(e.text);
    BIMANUAL_TEST_REQUIRE(d.holding.has_value());
    CHECK(d.holding->name == e.held);
    BIMANUAL_TEST_REQUIRE(d.actions.size() == 1);
    CHECK(d.actions[0].object.name == e.action_object);
    CHECK(d.hands == 1);  // the held object's hand is not the action's
  }
}

TEST_CASE("holding as a verb is a grasp, not a continuity phrase") {
  const HandDemand d = analyze_hand_demand("hold the cup");
  CHECK_FALSE(d.holding.has_value());
  CHECK(d.change() == HoldChange::holds);
}

TEST_CASE("an abstract skill's held item is a placeholder") {
  const HandDemand d = analyze_hand_demand("open a hinged door while holding an item");
  BIMANUAL_TEST_REQUIRE(d.holding.has_value());
  CHECK(d.holding->name == "item");
  CHECK(is_placeholder_name(d.holding->name));
  CHECK_FALSE(is_placeholder_name("lunch box"));
}

TEST_CASE("the continuity phrase can be cut out of the goal text") {
  using detail::text::without_holding_phrase;
  CHECK(without_holding_phrase("open the microwave door while holding the lunch box") == "open the microwave door");
  CHECK(without_holding_phrase("holding the cup, press the button") == "press the button");
  CHECK(without_holding_phrase("open the door, while holding the cup, then close it") == "open the door, then close it");
  CHECK(without_holding_phrase("press the button") == "press the button");
}

TEST_CASE("a named hand is recorded, a receiving hand is not the acting one") {
  CHECK(analyze_hand_demand("grab the box with the right hand").hand == Hand::right);
  CHECK(analyze_hand_demand("using the left hand, press the button").hand == Hand::left);
  CHECK_FALSE(analyze_hand_demand("grab the box").hand.has_value());
  const HandDemand pass = analyze_hand_demand("pass the cup to the left hand");
  CHECK_FALSE(pass.hand.has_value());
  BIMANUAL_TEST_REQUIRE(pass.actions.size() == 1);
  CHECK(pass.actions[0].effect == HandEffect::transfers);
  CHECK(pass.actions[0].to_hand == Hand::left);
  CHECK(pass.change() == HoldChange::none);
}

TEST_CASE("opening verbs and lids make an inside reachable") {
  CHECK(first_action("open the microwave door").opens);
  CHECK(first_action("unlock the cabinet").opens);
  CHECK(first_action("lift the lid of the trash bin").opens);
  CHECK(first_action("lift the lid of the trash bin").effect == HandEffect::uses);
  CHECK_FALSE(first_action("lift the box").opens);
  CHECK(first_action("lift the box").effect == HandEffect::takes);
  CHECK_FALSE(first_action("press the button").opens);
}

TEST_CASE("containers reached into or out of are recorded, a bare inside with an empty name") {
  const ObjectAction bare = first_action("put the lunch box inside");
  BIMANUAL_TEST_REQUIRE(bare.interior.has_value());
  CHECK(bare.interior->name.empty());
  const ObjectAction named = first_action("put the lunch box inside the microwave");
  BIMANUAL_TEST_REQUIRE(named.interior.has_value());
  CHECK(named.interior->name == "microwave");
  const ObjectAction out = first_action("take the lunch box out of the microwave");
  BIMANUAL_TEST_REQUIRE(out.interior.has_value());
  CHECK(out.interior->name == "microwave");
  CHECK_FALSE(first_action("put the cup in the right hand").interior.has_value());
  CHECK_FALSE(first_action("put the cup on the tray").interior.has_value());
}

TEST_CASE("a tool the action works with is recorded, a hand is not a tool") {
  const ObjectAction water = first_action("water the flower with the watering can");
  BIMANUAL_TEST_REQUIRE(water.tool.has_value());
  CHECK(water.tool->name == "watering can");
  CHECK_FALSE(first_action("press the button with the right hand").tool.has_value());
}

TEST_CASE("goal and skill combine: the goal's actions, the larger hand count, the skill's holding") {
  const HandDemand two = analyze_hand_demand("grab two bottles", "grab an item with one hand");
  CHECK(two.hands == 2);
  CHECK(two.actions.front().object.name == "bottles");
  const HandDemand held = analyze_hand_demand("open the microwave door", "open a hinged door while holding an item");
  BIMANUAL_TEST_REQUIRE(held.holding.has_value());
  CHECK(held.holding->name == "item");
  CHECK(held.actions.front().object.name == "microwave door");
  const HandDemand skill_only = analyze_hand_demand("", "press a button");
  BIMANUAL_TEST_REQUIRE(skill_only.actions.size() == 1);
  CHECK(skill_only.actions[0].object.name == "button");
}

TEST_CASE("object names match by head noun and contained words") {
  CHECK(same_object_name("box", "lunch box"));
  CHECK(same_object_name("lunch box", "box"));
  CHECK(same_object_name("coke bottle", "bottle of coke"));
  CHECK(same_object_name("bottles", "bottle"));
  CHECK_FALSE(same_object_name("red cup", "blue cup"));
  CHECK_FALSE(same_object_name("microwave door", "microwave"));
  CHECK_FALSE(same_object_name("it", "cup"));
  CHECK_FALSE(same_object_name("", ""));
}
