// A small program that uses the public API the way a consumer project would: a scene built in code,
// P^(t) with zones, the planner rules, and the shipped skill library through the offline index.
#include <bimanual/bimanual.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  using namespace bimanual;
  Scene scene;
  scene.name = "consumer";
  scene.object_points.push_back({1, "table", Vec3(0, 0, 1), Pose{Vec3(0, 0, 0.4), 0.0}});
  InteractionPoint cup{10, Vec3(-0.3, 0.9, 1.0), {"cup", "handle", {"small item"}, {Primitive::grasp}, {}}};
  scene.interaction_points.push_back(cup);

  const Pose stance = stance_at(scene.object_points[0], scene.agent, scene.body);
  const HandState hands = initial_hand_state(scene);
  const auto sample = sample_points(scene, hands, stance);
  if (sample.size() != 1 || sample[0].zone != Zone::right) {
    std::fprintf(stderr, "unexpected sample\n");
    return 1;
  }
  BimanualTuple good{{Primitive::grasp, 10, "right hand is free"}, {Primitive::idle, std::nullopt, ""}};
  BimanualTuple bad{{Primitive::idle, std::nullopt, ""}, {Primitive::grasp, 10, "wrong side"}};
  const auto ok = check_tuple(scene, hands, sample, good);
  const auto flagged = check_tuple(scene, hands, sample, bad);
  if (!ok.empty() || flagged.empty() || flagged[0].code != ViolationCode::zone_violation) {
    std::fprintf(stderr, "the rules did not judge as expected\n");
    return 1;
  }
  if (argc > 1) {  // a skills folder: load it and retrieve
    const SkillLibrary library = load_skill_library(argv[1]);
    SkillIndex index(library, HashingEmbedder{});
    const auto top = index.top_k("pick up the mug with one hand", 3);
    std::printf("top skill: %s\n", top.empty() ? "none" : top[0].name.c_str());
  }
  std::printf("bimanual %s: %s", version_string, d_concat(scene, sample).c_str());
  return 0;
}
