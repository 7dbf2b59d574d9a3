// A small program that uses the public API the way a consumer project would.
#include <bimanual/bimanual.hpp>

#include <cstdio>

int main() {
  using namespace bimanual;
  Scene scene;
  scene.name = "consumer";
  scene.object_points.push_back({1, "table", Vec3(0, 0, 1), Pose{Vec3(0, 0, 0.4), 0.0}});
  InteractionPoint cup{10, Vec3(-0.3, 0.9, 1.0), {"cup", "handle", {"small item"}, {Primitive::grasp}, {}}};
  scene.interaction_points.push_back(cup);

  const Pose stance = stance_at(scene.object_points[0], scene.agent, scene.body);
  const auto sample = sample_points(scene, initial_hand_state(scene), stance);
  if (sample.size() != 1 || sample[0].zone != Zone::right) {
    std::fprintf(stderr, "unexpected sample\n");
    return 1;
  }
  std::printf("bimanual %s: %s", version_string, d_concat(scene, sample).c_str());
  return 0;
}
