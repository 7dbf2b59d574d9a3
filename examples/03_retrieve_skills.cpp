// Example 3: load the canonical skill library and retrieve the refiner's top-10 candidates and IPBP's
// top-2 prototypes for a free-form skill, with the offline embedder.
//   example_03_retrieve_skills ["free-form skill text"]
#include <bimanual/skills.hpp>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  using namespace bimanual;
  const std::string query = argc > 1 ? argv[1] : "use both hands to pick up the two cans";
  const SkillLibrary library = load_skill_library(BIMANUAL_SKILLS_DIR);
  const SkillIndex index(library, HashingEmbedder{});
  std::printf("query: %s\n", query.c_str());
  for (const SkillMatch& m : index.top_k(query, 10)) std::printf("  %.3f  %s\n", m.score, m.name.c_str());
  return 0;
}
