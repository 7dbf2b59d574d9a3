// Retrieval quality of the built-in offline embedder over the shipped skill library: free-form
// skills phrased the way a planner model writes them, each with the canonical skill it should find.
// Top-10 is the refiner's candidate list (BSP); top-1 is what a caller gets without a model.
#include <bimanual/skills.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <sstream>
#include <string>
#include <vector>

using namespace bimanual;

namespace {

struct Case {
  const char* free_form; // what the goal planner might write as an abstract skill
  const char* expected;  // the canonical skill it should be refined to
};

// Written independently of the skill files' names and aliases; the test below checks that none
// of them is a name or an alias.
const std::vector<Case>& cases() {
  static const std::vector<Case> c{
      {"use both hands to pick up the two cans", "grab two items with two hands"},
      {"grab the two coke bottles at once, one in each hand", "grab two items with two hands"},
      {"take hold of the mug handle", "grab an item with one hand"},
      {"pick up the lunch box with the right hand", "grab an item with one hand"},
      {"seize the snack bag from the shelf", "grab an item with one hand"},
      {"pick up the cup while already holding the plate", "grab an item while holding another item"},
      {"lift the lid of the trash bin", "open a lid"},
      {"raise the cover of the storage box", "open a lid"},
      {"close the lid of the pot", "close a lid"},
      {"open the bin lid and throw the wrapper in", "lift a lid and drop an item in"},
      {"tip the kettle into the cup", "pour from container A to container B"},
      {"pour tea from the teapot into the cup held in the other hand", "pour into a container held by the other hand"},
      {"water the flower with the watering can", "pour from a held container onto a target"},
      {"fill the watering can under the wall tap by turning its handle",
       "fill a container from a faucet by rotating its knob"},
      {"swing the fridge door open by its handle", "open a hinged door"},
      {"pull open the cabinet door", "open a hinged door"},
      {"open the microwave door while still holding the lunch box", "open a hinged door while holding an item"},
      {"raise the top-hinged cabinet door", "open a vertically hinged door by lifting it"},
      {"pull down the dishwasher door", "open a fold-down door by pulling it down"},
      {"turn the doorknob and pull the door open", "open a door by turning its knob and pulling"},
      {"open both doors of the wardrobe at the same time", "open a double door with two hands"},
      {"shut the fridge door", "close a door"},
      {"push the cupboard door closed", "close a door"},
      {"slide the glass door of the display case aside", "slide a door open"},
      {"slide out the kitchen drawer", "open a drawer"},
      {"push the drawer back in", "close a drawer"},
      {"press the start button on the microwave", "press a button"},
      {"hit the power switch", "press a button"},
      {"push the elevator call button while carrying a bag", "press a button while holding an item"},
      {"press the kettle switch while holding the cup", "press a button while holding an item"},
      {"turn the stove dial", "turn a knob"},
      {"twist the volume knob", "turn a knob"},
      {"tug the dispenser lever toward you", "pull a lever"},
      {"put the cup beneath the coffee machine nozzle and push the brew button",
       "place a cup under a spout and press a button"},
      {"set the mug on the table", "put an item onto a surface"},
      {"place the bottle on the counter", "put an item onto a surface"},
      {"drop the apple into the basket", "put an item into a container"},
      {"set both bottles down on the counter", "put two items down with two hands"},
      {"put the lunch box inside the microwave and shut it", "put an item inside and close the door"},
      {"open the fridge and take out a drink", "open a door and take out an item"},
      {"let go of the bag", "release an item"},
      {"unscrew the cap of the jar while gripping the jar", "unscrew a lid while holding the container"},
      {"twist the bottle cap off", "unscrew a lid while holding the container"},
      {"screw the cap back onto the bottle", "screw a lid on while holding the container"},
      {"carry the big box using both arms", "carry an object with two hands"},
      {"lift the heavy crate with two hands", "carry an object with two hands"},
      {"put the box down that you are carrying with both hands", "set down an object carried with two hands"},
      {"pass the cup from the right hand to the left hand", "hand over an item from one hand to the other"},
      {"switch the bottle to the other hand", "hand over an item from one hand to the other"},
      {"plug the charger into the socket while steadying the power strip", "insert an item while supporting the receiver"},
      {"push the shopping trolley with both hands", "push a cart with two hands"},
      {"nudge the chair out of the way", "push an object with one hand"},
      // Written after the lexicon was settled and run once unchanged (docs/skills.md gives that
      // first-run accuracy); kept here so later changes are measured on them too.
      {"grasp the soda can on the shelf", "grab an item with one hand"},
      {"collect a bottle of water in each hand", "grab two items with two hands"},
      {"while the right hand holds the tray, pick up the spoon with the left", "grab an item while holding another item"},
      {"carry the laundry basket with both hands", "carry an object with two hands"},
      {"lower the crate held in both hands onto the floor", "set down an object carried with two hands"},
      {"give the phone from the left hand to the right hand", "hand over an item from one hand to the other"},
      {"put the plate on the shelf", "put an item onto a surface"},
      {"place the groceries in the shopping bag", "put an item into a container"},
      {"deposit the wrapper in the garbage can after raising its lid", "lift a lid and drop an item in"},
      {"flip open the lid of the cooler", "open a lid"},
      {"press the lid of the box shut", "close a lid"},
      {"loosen the jar lid while holding the jar steady", "unscrew a lid while holding the container"},
      {"tighten the cap on the water bottle", "screw a lid on while holding the container"},
      {"open the refrigerator door", "open a hinged door"},
      {"with the box in one hand, pull the cabinet door open with the other", "open a hinged door while holding an item"},
      {"lift up the hatch of the chest freezer", "open a vertically hinged door by lifting it"},
      {"open the oven by pulling its door down", "open a fold-down door by pulling it down"},
      {"rotate the door knob, then pull", "open a door by turning its knob and pulling"},
      {"pull open both fridge doors together", "open a double door with two hands"},
      {"close the microwave door", "close a door"},
      {"slide the closet door sideways", "slide a door open"},
      {"pull the desk drawer open", "open a drawer"},
      {"shut the drawer", "close a drawer"},
      {"push the microwave start button", "press a button"},
      {"holding the mug, press the dispenser button with the free hand", "press a button while holding an item"},
      {"rotate the thermostat dial", "turn a knob"},
      {"turn the wall faucet knob to fill the kettle", "fill a container from a faucet by rotating its knob"},
      {"water the potted plant", "pour from a held container onto a target"},
      {"pour milk from the carton into the glass", "pour from container A to container B"},
      {"position the mug under the coffee spout and press start", "place a cup under a spout and press a button"},
      {"place the lunch box in the microwave and close its door", "put an item inside and close the door"},
      {"open the cooler and grab a drink from inside", "open a door and take out an item"},
      {"insert the plug into the outlet while holding the extension cord", "insert an item while supporting the receiver"},
      {"roll the trolley forward holding its handle with both hands", "push a cart with two hands"},
      {"let the bottle go", "release an item"},
      {"pull the lever of the slot machine", "pull a lever"},
      {"shove the box along the floor", "push an object with one hand"},
  };
  return c;
}

std::string normalized(std::string s) {
  std::string out;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c)) out += static_cast<char>(std::tolower(c));
    else if (!out.empty() && out.back() != ' ') out += ' ';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

} // namespace

TEST_CASE("the paraphrases are not the skill names or aliases themselves") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  for (const Case& c : cases()) {
    CAPTURE(c.free_form);
    for (const SkillPrototype& s : lib)
      for (const std::string& text : retrieval_texts(s)) CHECK(normalized(text) != normalized(c.free_form));
  }
}

TEST_CASE("the offline embedder maps paraphrased free-form skills to the right canonical skill") {
  const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  const SkillIndex index(lib);
  REQUIRE(cases().size() >= 40);

  std::size_t top1 = 0, top10 = 0;
  std::ostringstream misses;
  for (const Case& c : cases()) {
    REQUIRE_MESSAGE(lib.contains(c.expected), "no shipped skill named \"" << c.expected << "\"");
    const auto hits = index.top_k(std::string_view(c.free_form), 10);
    REQUIRE(hits.size() == 10);
    const auto it = std::find_if(hits.begin(), hits.end(), [&](const SkillMatch& m) { return m.name == c.expected; });
    if (it == hits.begin()) ++top1;
    if (it != hits.end()) ++top10;
    if (it != hits.begin()) {
      misses << "  \"" << c.free_form << "\": expected \"" << c.expected << "\" ";
      if (it == hits.end()) misses << "(not in top 10)";
      else misses << "(rank " << (it - hits.begin()) + 1 << ")";
      misses << ", top 1 \"" << hits.front().name << "\" " << hits.front().score << "\n";
    }
  }
  const double n = static_cast<double>(cases().size());
  const double acc1 = static_cast<double>(top1) / n, acc10 = static_cast<double>(top10) / n;
  MESSAGE("retrieval over " << lib.size() << " skills, " << cases().size() << " paraphrases: top-1 " << top1 << "/"
                            << cases().size() << " (" << acc1 * 100.0 << "%), top-10 " << top10 << "/"
                            << cases().size() << " (" << acc10 * 100.0 << "%)");
  if (top1 != cases().size()) MESSAGE("not ranked first:\n" << misses.str());
  CHECK(acc1 >= 0.80);
  CHECK(acc10 >= 0.97);
}
