#pragma once
// A rendered kitchen for the VPG tests: a table with a microwave (door, handle, button) and a mug (body,
// C-shaped handle), a cabinet with a knob, an overview camera and one close-up camera per object; the
// detector fixture's answers; and a "perfect" vision model that answers from the ground truth: it names the
// objects, and describes each mark by the part rendered under the mark's pixel. `ground_kitchen` runs VPG
// over the kitchen with them; `microwave_script` is how the reading fixture model plans on the scene it gives.

#include <bimanual/grounding/camera.hpp>
#include <bimanual/grounding/prompts.hpp>
#include <bimanual/grounding/raycaster.hpp>
#include <bimanual/grounding/vpg.hpp>

#include "support/reading_model.hpp"
#include "support/renderer.hpp"
#include "support/scripted_model.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <regex>
#include <string>
#include <utility>
#include <vector>

namespace bimanual::test {

/// What the perfect model says about a rendered part.
struct TruthDescriptor {
  std::string object;
  std::string part;
  std::vector<std::string> attributes;
  std::vector<std::string> affordances;
};

/// The kitchen: geometry, cameras, renderings, the detector fixture and the model's knowledge.
struct Kitchen {
  RenderScene scene;
  Camera overview_camera = Camera::look_at({240, 180}, 60.0, Vec3(0.4, 2.2, -0.6), Vec3(0.4, 0.6, 1.5));
  std::map<std::string, Camera> local_cameras;
  Rendering overview;
  std::map<std::string, Rendering> locals;
  std::map<std::pair<std::string, std::string>, TruthDescriptor> descriptors;
  std::map<std::pair<std::string, std::string>, Vec3> anchors; // front-face centres of convex parts
  std::vector<std::string> names{"microwave", "mug", "cabinet"};

  Kitchen() {
    using S = Shape;
    Object table{"table", {{"top", {S::box(Vec3(0.0, 0.375, 1.5), Vec3(0.6, 0.375, 0.4))}, {150, 110, 70}}}};
    Object microwave{"microwave",
                     {{"body", {S::box(Vec3(-0.3, 0.9, 1.6), Vec3(0.2, 0.15, 0.15))}, {220, 220, 225}},
                      {"handle", {S::box(Vec3(-0.15, 0.9, 1.435), Vec3(0.01, 0.08, 0.015))}, {40, 40, 40}},
                      {"button", {S::box(Vec3(-0.44, 0.95, 1.445), Vec3(0.02, 0.02, 0.005))}, {200, 30, 30}}}};
    Object mug{"mug",
               {{"body", {S::cylinder(Vec3(0.25, 0.81, 1.5), 0.05, 0.06)}, {240, 240, 250}},
                {"handle",
                 {S::box(Vec3(0.34, 0.81, 1.5), Vec3(0.01, 0.05, 0.01)), S::box(Vec3(0.31, 0.85, 1.5), Vec3(0.02, 0.01, 0.01)),
                  S::box(Vec3(0.31, 0.77, 1.5), Vec3(0.02, 0.01, 0.01))},
                 {30, 90, 200}}}};
    Object cabinet{"cabinet",
                   {{"body", {S::box(Vec3(1.2, 0.4, 1.5), Vec3(0.25, 0.4, 0.25))}, {120, 160, 120}},
                    {"knob", {S::cylinder(Vec3(1.2, 0.6, 1.235), 0.02, 0.015, Vec3::UnitZ())}, {230, 200, 40}}}};
    scene.objects = {table, microwave, mug, cabinet};

    local_cameras.emplace("microwave", Camera::look_at({200, 150}, 50.0, Vec3(-0.3, 0.95, 0.75), Vec3(-0.3, 0.9, 1.45)));
    local_cameras.emplace("mug", Camera::look_at({200, 150}, 50.0, Vec3(0.25, 0.85, 0.95), Vec3(0.25, 0.81, 1.5)));
    local_cameras.emplace("cabinet", Camera::look_at({200, 150}, 50.0, Vec3(1.2, 0.6, 0.3), Vec3(1.2, 0.45, 1.25)));

    overview = scene.render(overview_camera);
    for (const auto& [name, cam] : local_cameras) locals.emplace(name, scene.render(cam));

    descriptors[{"microwave", "body"}] = {"microwave", "door", {"hinged", "opens horizontally"}, {"pull", "push"}};
    descriptors[{"microwave", "handle"}] = {"microwave", "handle", {"hinged"}, {"grasp", "pull"}};
    descriptors[{"microwave", "button"}] = {"microwave", "button", {}, {"press"}};
    descriptors[{"mug", "body"}] = {"white mug", "body", {"empty"}, {"grasp", "lift", "pour"}};
    descriptors[{"mug", "handle"}] = {"white mug", "handle", {}, {"grasp", "lift"}};
    descriptors[{"cabinet", "body"}] = {"cabinet", "drawer", {"fixed"}, {"pull", "push"}};
    descriptors[{"cabinet", "knob"}] = {"cabinet", "knob", {"fixed"}, {"pull", "rotate"}};
    descriptors[{"table", "top"}] = {"table", "top", {"fixed"}, {"put"}};

    anchors[{"microwave", "handle"}] = Vec3(-0.15, 0.9, 1.42);
    anchors[{"microwave", "button"}] = Vec3(-0.44, 0.95, 1.44);
    anchors[{"cabinet", "knob"}] = Vec3(1.2, 0.6, 1.22);
  }

  /// The detector fixture's answers (object prompts on the overview, part prompts in close-ups).
  void configure(truth_detector& d) const {
    d.add(overview);
    for (const auto& [name, r] : locals) d.add(r);
    d.answer("microwave", {{"microwave", "", 0.93}});
    d.answer("mug", {{"mug", "", 0.88}, {"cabinet", "knob", 0.2}}); // the second one scores below the threshold
    d.answer("cabinet", {{"cabinet", "", 0.92}});
    d.answer("handle", {{"microwave", "handle", 0.88}, {"mug", "handle", 0.9}});
    d.answer("knob", {{"microwave", "button", 0.6}, {"cabinet", "knob", 0.8}});
    d.answer("graspable", {{"mug", "", 0.8}, {"cabinet", "body", 0.3}});
  }

  /// The rendering of the close-up of `close_up_of` (a rendered object name), or null.
  [[nodiscard]] const Rendering* rendering_of(const std::string& close_up_of) const {
    const auto it = locals.find(close_up_of);
    return it == locals.end() ? nullptr : &it->second;
  }

  /// The views: overview and close-ups, with depth.
  [[nodiscard]] View overview_view() const { return View("overview", overview.rgb, overview_camera, overview.depth); }
  [[nodiscard]] view_set local_views() const {
    view_set s;
    for (const auto& [name, cam] : local_cameras) {
      const Rendering& r = locals.at(name);
      s.add(View("close-up " + name, r.rgb, cam, r.depth));
    }
    return s;
  }

  /// The scene information VPG gets.
  [[nodiscard]] static SceneInfo info() {
    SceneInfo i;
    i.name = "rendered_kitchen";
    i.label = "Kitchen";
    i.commands = {"heat the mug in the microwave", "open the cabinet"};
    return i;
  }

  /// The object name (as rendered) whose close-up the Set-of-Marks prompt shows.
  [[nodiscard]] static std::string close_up_label(const std::string& text) {
    const std::smatch m = [&] {
      std::smatch s;
      static const std::regex re("This close-up shows the (.+)\\.\\n");
      std::regex_search(text, s, re);
      return s;
    }();
    return m.size() > 1 ? m[1].str() : std::string();
  }

  /// The perfect model's answer to `r`: object names, or descriptions of the marks by the rendered part
  /// under each mark's pixel; marks on nothing (or on the floor) are left out; siblings are the other marks
  /// on the same rendered object.
  [[nodiscard]] std::string answer(const ChatRequest& r) const {
    if (r.schema && r.schema->name == "object_names") return nlohmann::json{{"objects", names}}.dump();
    if (!r.schema || r.schema->name != "mark_descriptors") throw error("perfect model: an unexpected request");
    const std::string text = r.messages.at(1).text();
    const Rendering* render = rendering_of(close_up_label(text));
    if (!render) throw error("perfect model: a close-up it does not know");
    static const std::regex line("- (\\d+): \"[^\"]*\" at \\((\\d+), (\\d+)\\)");
    struct seen {
      int id, object, part;
    };
    std::vector<seen> marks;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it) {
      const auto [o, p] = render->at(std::stoi((*it)[2]), std::stoi((*it)[3]));
      marks.push_back({std::stoi((*it)[1]), o, p});
    }
    nlohmann::json out = nlohmann::json::array();
    for (const seen& m : marks) {
      if (m.object < 0) continue;
      const auto& obj = scene.objects[static_cast<std::size_t>(m.object)];
      const TruthDescriptor& d = descriptors.at({obj.name, obj.parts[static_cast<std::size_t>(m.part)].name});
      nlohmann::json sib = nlohmann::json::array();
      for (const seen& o : marks)
        if (o.id != m.id && o.object == m.object) sib.push_back(o.id);
      out.push_back({{"id", m.id}, {"object", d.object}, {"part", d.part}, {"attributes", d.attributes},
                     {"affordances", d.affordances}, {"siblings", sib}});
    }
    return nlohmann::json{{"marks", out}}.dump();
  }
};

/// The one kitchen, rendered once per test run.
inline const Kitchen& kitchen() {
  static const Kitchen k;
  return k;
}

/// VPG over the kitchen: the detector fixture configured by `Kitchen::configure`, the perfect model answering
/// after any answers already queued in `model`, and a depth raycaster with `depth`.
[[nodiscard]] inline VpgResult ground_kitchen(scripted_model& model, truth_detector& detector,
                                              const VpgOptions& options = {}, const DepthSettings& depth = {}) {
  const Kitchen& k = kitchen();
  k.configure(detector);
  model.otherwise([&k](const ChatRequest& r) { return k.answer(r); });
  view_set views = k.local_views();
  depth_raycaster rc(depth);
  return ground_scene(Kitchen::info(), k.overview_view(), views, model, detector, rc, options);
}

/// VPG over the kitchen with a fresh perfect model and detector fixture, default options and depth settings.
[[nodiscard]] inline VpgResult ground_kitchen() {
  scripted_model model;
  truth_detector detector{kitchen().scene};
  return ground_kitchen(model, detector);
}

/// "open the microwave and press its button" on the generated kitchen: pull the handle (left hand when the
/// zone allows), then press the button (left preferred: the zone decides).
[[nodiscard]] inline reading_script microwave_script() {
  reading_script s;
  s.subgoals.push_back({"microwave", "open the microwave door", "pull a handle to open a door",
                        {{"microwave", "handle", Primitive::pull, Hand::left}}});
  s.subgoals.push_back({"microwave", "press the microwave button", "press a button",
                        {{"microwave", "button", Primitive::press, Hand::left}}});
  return s;
}

} // namespace bimanual::test
