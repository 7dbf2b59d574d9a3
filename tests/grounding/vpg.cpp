// grounding/vpg.hpp: Visual Point Grounding on rendered scenes, with a detector fixture that returns
// ground-truth masks and a scripted model that answers from the ground truth.

#include <bimanual/grounding/vpg.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/core/sampling.hpp>

#include "grounding/kitchen.hpp"

#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace bimanual;
using namespace bimanual::test;

namespace {

/// VPG over the kitchen with a fresh perfect model and detector fixture, run once.
const VpgResult& default_result() {
  static const VpgResult r = ground_kitchen();
  return r;
}

const ObjectPoint& object_point(const Scene& s, const std::string& label) {
  for (const auto& o : s.object_points)
    if (o.label == label) return o;
  FAIL("no object point " << label);
  throw 0;
}

std::vector<const InteractionPoint*> points_of(const Scene& s, const std::string& object) {
  std::vector<const InteractionPoint*> out;
  for (const auto& p : s.interaction_points)
    if (p.descriptor.object == object) out.push_back(&p);
  return out;
}

const InteractionPoint& point(const Scene& s, const std::string& object, const std::string& part) {
  for (const auto& p : s.interaction_points)
    if (p.descriptor.object == object && p.descriptor.part == part) return p;
  FAIL("no interaction point " << object << " / " << part);
  throw 0;
}

/// The true surface point behind the interior point of a ground-truth mask.
Vec3 truth_behind(const Rendering& r, const Camera& cam, const Mask& mask) {
  const InteriorResult ip = interior_point(mask);
  REQUIRE(ip);
  const auto hit = kitchen().scene.first_hit(cam.ray(Pixel(ip.point->pixel.x, ip.point->pixel.y)));
  REQUIRE(hit);
  (void)r;
  return hit->point;
}

std::vector<std::string> names(PrimitiveSet s) {
  std::vector<std::string> out;
  s.for_each([&](Primitive p) { out.emplace_back(to_string(p)); });
  return out;
}

} // namespace

namespace {
/// An engine's view source: renders a close-up on demand (here: never has one).
struct engine_views {
  std::optional<View> local_view(const ObjectPoint&) { return std::nullopt; }
};
struct views_without_point {
  std::optional<View> local_view() { return std::nullopt; }
};
} // namespace

static_assert(ViewSource<view_set>);
static_assert(ViewSource<engine_views>);
static_assert(require_view_source<engine_views>());
static_assert(!ViewSource<views_without_point>);
static_assert(!ViewSource<int>);

TEST_CASE("object points of a rendered kitchen lie within 2 cm of the truth, one per object") {
  const Kitchen& k = kitchen();
  const VpgResult& r = default_result();
  CHECK(r.object_labels == k.names);
  REQUIRE(r.scene.object_points.size() == 3);
  for (const std::string& name : k.names) {
    const ObjectPoint& o = object_point(r.scene, name);
    const int idx = k.scene.object_index(name);
    const Vec3 truth = truth_behind(k.overview, k.overview_camera, k.overview.object_mask(idx));
    CHECK_MESSAGE((o.position - truth).norm() < 0.02, name);
    CHECK_MESSAGE(k.scene.distance_to_object(o.position, idx) < 0.005, name); // on the object's surface
    CHECK_FALSE(o.stance.has_value());                                        // derived by the library
  }
  // Ids count up in order of score: microwave 0.93, cabinet 0.92, mug 0.88.
  CHECK(object_point(r.scene, "microwave").id == 1);
  CHECK(object_point(r.scene, "cabinet").id == 2);
  CHECK(object_point(r.scene, "mug").id == 3);
}

TEST_CASE("interaction points lie on their parts within 2 cm, with the model's descriptors") {
  const Kitchen& k = kitchen();
  const Scene& s = default_result().scene;
  // Convex parts: within 2 cm of the part's front-face centre.
  CHECK((point(s, "microwave", "handle").position - k.anchors.at({"microwave", "handle"})).norm() < 0.02);
  CHECK((point(s, "microwave", "button").position - k.anchors.at({"microwave", "button"})).norm() < 0.02);
  CHECK((point(s, "cabinet", "knob").position - k.anchors.at({"cabinet", "knob"})).norm() < 0.02);
  // Whole-object marks: behind the close-up mask's interior point, on the part the model named.
  struct whole {
    std::string object, part, rendered;
  };
  for (const whole& w : {whole{"microwave", "door", "microwave"}, whole{"white mug", "body", "mug"}, whole{"cabinet", "drawer", "cabinet"}}) {
    const std::string &object = w.object, &part = w.part, &rendered = w.rendered, &view = w.rendered;
    const int idx = k.scene.object_index(rendered);
    const Rendering& lr = k.locals.at(view);
    const Vec3 truth = truth_behind(lr, k.local_cameras.at(view), lr.object_mask(idx));
    CHECK_MESSAGE((point(s, object, part).position - truth).norm() < 0.02, object);
    CHECK(k.scene.distance_to_part(point(s, object, part).position, idx, 0) < 0.005);
  }
  // The mug's C-shaped handle: its mask's centroid lies in the hole; the point still lands on the handle.
  const int mug = k.scene.object_index("mug");
  CHECK(k.scene.distance_to_part(point(s, "white mug", "handle").position, mug, 1) < 0.005);
  CHECK(k.scene.distance_to_part(point(s, "white mug", "handle").position, mug, 0) > 0.02);

  // Descriptors are the model's words, not the detector's phrases ("knob" was detected; the model says button).
  const InteractionPoint& button = point(s, "microwave", "button");
  CHECK(names(button.descriptor.affordances) == std::vector<std::string>{"press"});
  const InteractionPoint& door = point(s, "microwave", "door");
  CHECK(door.descriptor.attributes == std::vector<std::string>{"hinged", "opens horizontally"});
  CHECK(names(door.descriptor.affordances) == std::vector<std::string>{"push", "pull"});
  CHECK(names(point(s, "white mug", "body").descriptor.affordances) == std::vector<std::string>{"grasp", "lift", "pour"});
  CHECK(point(s, "cabinet", "knob").descriptor.attributes == std::vector<std::string>{"fixed"});
  // Siblings share their object name: three microwave parts, two mug parts, two cabinet parts.
  CHECK(points_of(s, "microwave").size() == 3);
  CHECK(points_of(s, "white mug").size() == 2);
  CHECK(points_of(s, "cabinet").size() == 2);
  CHECK(s.interaction_points.size() == 7);
  // Ids: object point id x 100 + mark number.
  for (const auto& p : s.interaction_points) {
    const ObjectPoint* o = s.find_object_point(p.id / 100);
    REQUIRE(o);
    CHECK(p.id % 100 >= 1);
  }
  CHECK(point(s, "white mug", "handle").id == 301); // the handle scored highest in the mug's close-up
}

TEST_CASE("the generated scene file round-trips and each stance samples its object's points") {
  const VpgResult& r = default_result();
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/bimanual_vpg_scene.json";
  save_grounded_scene(path, r);
  const Scene back = io::load_scene(path);
  std::remove(path.c_str());
  const Scene parsed = io::parse_scene(io::scene_to_json(r.scene).dump(), "generated");
  for (const Scene* s : {&back, &parsed}) {
    CHECK(s->name == "rendered_kitchen");
    CHECK(s->label == "Kitchen");
    CHECK(s->commands == Kitchen::info().commands);
    REQUIRE(s->object_points.size() == r.scene.object_points.size());
    REQUIRE(s->interaction_points.size() == r.scene.interaction_points.size());
    for (std::size_t i = 0; i < s->interaction_points.size(); ++i) {
      const auto& a = s->interaction_points[i];
      const auto& b = r.scene.interaction_points[i];
      CHECK(a.id == b.id);
      CHECK((a.position - b.position).norm() < 1e-9);
      CHECK(a.descriptor.object == b.descriptor.object);
      CHECK(a.descriptor.part == b.descriptor.part);
      CHECK(a.descriptor.attributes == b.descriptor.attributes);
      CHECK(a.descriptor.affordances == b.descriptor.affordances);
    }
  }
  // From each object point's (derived) stance, the sampler sees that object's points, in the zones the
  // true part positions have.
  const Kitchen& k = kitchen();
  const HandState free_hands{};
  for (const auto& pair : {std::pair<std::string, std::string>{"microwave", "microwave"}, {"mug", "white mug"}, {"cabinet", "cabinet"}}) {
    const std::string &label = pair.first, &object = pair.second;
    const ObjectPoint& o = object_point(back, label);
    const Pose stance = stance_at(o, back.agent, back.body);
    const auto sample = sample_points(back, free_hands, stance);
    for (const InteractionPoint* p : points_of(back, object)) {
      const SampledPoint* sp = find_sampled(sample, p->id);
      REQUIRE_MESSAGE(sp, label << " does not sample point " << p->id);
      CHECK(sp->zone == zone_of(stance, p->position, back.body.mid_half_width));
    }
  }
  const Pose at_microwave = stance_at(object_point(back, "microwave"), back.agent, back.body);
  const auto sample = sample_points(back, free_hands, at_microwave);
  const SampledPoint* handle = find_sampled(sample, point(back, "microwave", "handle").id);
  REQUIRE(handle);
  CHECK(handle->zone == zone_of(at_microwave, k.anchors.at({"microwave", "handle"}), back.body.mid_half_width));
}

TEST_CASE("the adjacency graph links object points within the threshold") {
  const VpgResult& r = default_result();
  const Scene& s = r.scene;
  CHECK(r.graph.size() == 3);
  CHECK(r.graph.threshold() == doctest::Approx(1.5));
  for (const auto& a : s.object_points)
    for (const auto& b : s.object_points)
      if (a.id != b.id) CHECK(r.graph.adjacent(a.id, b.id) == ((a.position - b.position).norm() <= 1.5));
  CHECK(r.graph.adjacent(object_point(s, "microwave").id, object_point(s, "mug").id));
}

TEST_CASE("a detection below the score threshold is dropped and reported") {
  const VpgResult& r = default_result();
  bool knob_as_mug = false, cabinet_graspable = false;
  for (const VpgDiagnostic* d : r.issues(VpgIssue::below_score)) {
    knob_as_mug = knob_as_mug || (d->view == "overview" && d->label == "mug");
    cabinet_graspable = cabinet_graspable || (d->view == "close-up cabinet" && d->label == "graspable");
  }
  CHECK(knob_as_mug);
  CHECK(cabinet_graspable);
  // Lowering the threshold lets the 0.3 "graspable" cabinet body in: it duplicates the better "cabinet" mask.
  scripted_model model;
  truth_detector detector{kitchen().scene};
  VpgOptions o;
  o.min_score = 0.25;
  const VpgResult low = ground_kitchen(model, detector, o);
  bool dup = false;
  for (const VpgDiagnostic* d : low.issues(VpgIssue::duplicate_detection)) dup = dup || d->label == "graspable";
  CHECK(dup);
  // The cabinet knob at 0.2 is still below 0.25: still three object points.
  CHECK(low.scene.object_points.size() == 3);
}

TEST_CASE("a close-up detection duplicating a better one becomes one mark") {
  const VpgResult& r = default_result();
  bool mug = false;
  for (const VpgDiagnostic* d : r.issues(VpgIssue::duplicate_detection)) mug = mug || (d->view == "close-up mug" && d->label == "graspable");
  CHECK(mug);
  const LocalGrounding* local = nullptr;
  for (const auto& l : r.locals)
    if (l.view == "close-up mug") local = &l;
  REQUIRE(local);
  CHECK(local->parts.size() == 2);
}

TEST_CASE("the Set-of-Marks image the model sees carries each mark's number at its pixel") {
  scripted_model model;
  truth_detector detector{kitchen().scene};
  (void)ground_kitchen(model, detector);
  bool checked = false;
  for (const ChatRequest& req : model.requests()) {
    if (!req.schema || req.schema->name != "mark_descriptors") continue;
    const std::string& url = req.messages[1].content.back().image_url;
    REQUIRE(url.rfind("data:image/png;base64,", 0) == 0);
    const RgbImage seen = decode_png(*base64_decode(url.substr(22)), "sent image").to_rgb();
    static const std::regex line("- (\\d+): \"[^\"]*\" at \\((\\d+), (\\d+)\\)");
    const std::string text = req.messages[1].text();
    for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it) {
      const std::string id = (*it)[1];
      const PixelIndex anchor{std::stoi((*it)[2]), std::stoi((*it)[3])};
      const int scale = glyph_scale_for(seen.size(), MarkStyle{});
      RgbImage expected = seen;
      const PixelIndex o = label_origin(seen.size(), anchor, id, scale);
      draw_label(expected, o, id, scale, Rgb{0, 0, 0}, Rgb{255, 255, 255});
      CHECK(expected.data() == seen.data()); // the label is already there, dot for dot
      checked = true;
    }
  }
  CHECK(checked);
}

TEST_CASE("occlusion: a box hidden behind a pole still gets a point on the box") {
  RenderScene scene;
  scene.objects = {{"crate", {{"body", {Shape::box(Vec3(0, 0.3, 2.0), Vec3(0.3, 0.3, 0.2))}, {160, 120, 60}}}},
                   {"pole", {{"body", {Shape::cylinder(Vec3(0, 0.6, 1.2), 0.06, 0.6)}, {90, 90, 90}}}}};
  const Camera cam = Camera::look_at({160, 120}, 60.0, Vec3(0, 0.5, 0), Vec3(0, 0.3, 2.0));
  const Rendering r = scene.render(cam);
  const Mask crate = r.object_mask(0);
  // The crate's visible region is split by the pole: its centroid pixel shows the pole.
  const auto c = *crate.centroid();
  REQUIRE(r.at(static_cast<int>(std::lround(c.first)), static_cast<int>(std::lround(c.second))).first == 1);
  truth_detector det(scene);
  det.add(r);
  det.answer("crate", {{"crate", "", 0.9}});
  scripted_model model;
  VpgOptions o;
  o.object_labels = {"crate"};
  VpgResult result;
  depth_raycaster rc;
  const auto points = generate_object_points(SceneInfo{"s", "Yard", {}, {}, {}}, View("overview", r.rgb, cam, r.depth), model, det, rc, o, result);
  REQUIRE(points.size() == 1);
  CHECK(scene.distance_to_object(points[0].position, 0) < 0.005);
  CHECK(scene.distance_to_object(points[0].position, 1) > 0.05);
  CHECK(model.requests().empty()); // labels given: the model was not asked
}

TEST_CASE("a ray that hits nothing drops the detection with the reason") {
  const Kitchen& k = kitchen();
  truth_detector det(k.scene);
  // A false detection on a patch of sky at the top of the overview.
  Mask sky(k.overview.rgb.size());
  for (int y = 0; y < k.overview.rgb.height(); ++y)
    for (int x = 0; x < k.overview.rgb.width(); ++x)
      if (k.overview.at(x, y).first == -2) sky.set(x, y);
  REQUIRE(sky.area() > 100);
  det.extra(k.overview, "cabinet", {"cabinet", 0.99, *sky.bounding_box(), sky});
  scripted_model model;
  const VpgResult r = ground_kitchen(model, det);
  const auto missed = r.issues(VpgIssue::ray_missed);
  REQUIRE(missed.size() == 1);
  CHECK(missed[0]->label == "cabinet");
  CHECK(missed[0]->message.find("(nothing_hit)") != std::string::npos);
  CHECK(r.scene.object_points.size() == 3); // the real cabinet still made its point
}

TEST_CASE("depths outside the raycaster's range give no points") {
  scripted_model model;
  truth_detector detector{kitchen().scene};
  DepthSettings near;
  near.max = 1.0; // every object is farther than 1 m from the overview camera
  VpgResult r;
  const Kitchen& k = kitchen();
  k.configure(detector);
  model.otherwise([&k](const ChatRequest& q) { return k.answer(q); });
  depth_raycaster rc(near);
  const auto points = generate_object_points(Kitchen::info(), k.overview_view(), model, detector, rc, VpgOptions{}, r);
  CHECK(points.empty());
  const auto missed = r.issues(VpgIssue::ray_missed);
  CHECK(missed.size() == 3);
  for (const auto* d : missed) CHECK(d->message.find("(out_of_range)") != std::string::npos);
  CHECK(r.issues(VpgIssue::nothing_detected).size() == 1);
}

TEST_CASE("a mask that does not match the image is an error naming the view and the detection") {
  const Kitchen& k = kitchen();
  truth_detector det(k.scene);
  Mask small({120, 90});
  small.set(5, 5);
  det.extra(k.overview, "mug", {"mug", 0.9, {}, small});
  scripted_model model;
  CHECK_THROWS_WITH_AS((void)ground_kitchen(model, det), "view \"overview\": detection 3 (\"mug\"): the mask is 120x90 but the image is 240x180", error);
}

TEST_CASE("tiny masks are rejected and reported") {
  const Kitchen& k = kitchen();
  truth_detector det(k.scene);
  Mask speck(k.overview.rgb.size());
  speck.set(3, 3);
  speck.set(4, 3);
  det.extra(k.overview, "mug", {"mug", 0.95, *speck.bounding_box(), speck});
  scripted_model model;
  const VpgResult r = ground_kitchen(model, det);
  const auto rejected = r.issues(VpgIssue::mask_rejected);
  REQUIRE(rejected.size() == 1);
  CHECK(rejected[0]->message.find("too_small") != std::string::npos);
}

TEST_CASE("an invalid model answer is sent back with the reason and the next answer is used") {
  scripted_model model;
  model.then(R"({"objects": []})"); // rejected: no object
  truth_detector detector{kitchen().scene};
  const VpgResult r = ground_kitchen(model, detector);
  CHECK(r.scene.object_points.size() == 3);
  REQUIRE(model.requests().size() >= 2);
  const ChatRequest& retry = model.requests()[1];
  REQUIRE(retry.messages.size() == 4);
  CHECK(retry.messages[2].role == Role::assistant);
  CHECK(retry.messages[2].text() == R"({"objects": []})");
  CHECK(retry.messages[3].text().find("expected at least one object name") != std::string::npos);
  CHECK(r.issues(VpgIssue::model_answer_invalid).empty());
  CHECK(r.model_calls == 5); // 2 for naming, 3 close-ups
  CHECK(r.usage.total_tokens == 5 * 15);
}

TEST_CASE("answers that stay invalid are reported and the close-up gives no points") {
  scripted_model model;
  truth_detector detector{kitchen().scene};
  const Kitchen& k = kitchen();
  int calls = 0;
  k.configure(detector);
  model.otherwise([&](const ChatRequest& r) -> std::string {
    ++calls;
    if (r.schema->name == "mark_descriptors" && Kitchen::close_up_label(r.messages[1].text()) == "mug") return "not json";
    return k.answer(r);
  });
  view_set views = k.local_views();
  depth_raycaster rc;
  const VpgResult r = ground_scene(Kitchen::info(), k.overview_view(), views, model, detector, rc);
  const auto invalid = r.issues(VpgIssue::model_answer_invalid);
  REQUIRE(invalid.size() == 1);
  CHECK(invalid[0]->label == "mug");
  CHECK(invalid[0]->message.find("expected valid JSON") != std::string::npos);
  CHECK(points_of(r.scene, "white mug").empty());
  CHECK(points_of(r.scene, "microwave").size() == 3);
  CHECK(calls == 1 + 2 + 1 + 1); // naming, the mug twice (2 attempts), the other two close-ups once
}

TEST_CASE("marks the model leaves out are reported as not described") {
  scripted_model model;
  truth_detector detector{kitchen().scene};
  const Kitchen& k = kitchen();
  k.configure(detector);
  model.otherwise([&](const ChatRequest& r) -> std::string {
    std::string a = k.answer(r);
    if (r.schema->name != "mark_descriptors" || Kitchen::close_up_label(r.messages[1].text()) != "microwave") return a;
    nlohmann::json j = nlohmann::json::parse(a);
    j["marks"].erase(j["marks"].begin()); // drop mark 1 (the whole microwave)
    for (auto& m : j["marks"]) m["siblings"] = nlohmann::json::array({2, 3});
    return j.dump();
  });
  view_set views = k.local_views();
  depth_raycaster rc;
  const VpgResult r = ground_scene(Kitchen::info(), k.overview_view(), views, model, detector, rc);
  const auto nd = r.issues(VpgIssue::not_described);
  REQUIRE(nd.size() == 1);
  CHECK(nd[0]->message.find("mark 1") != std::string::npos);
  CHECK(points_of(r.scene, "microwave").size() == 2);
}

TEST_CASE("an object point without a close-up view is reported") {
  scripted_model model;
  truth_detector detector{kitchen().scene};
  const Kitchen& k = kitchen();
  k.configure(detector);
  model.otherwise([&](const ChatRequest& r) { return k.answer(r); });
  view_set views;
  const view_set all = k.local_views();
  for (const View& v : all.views())
    if (v.name() != "close-up cabinet") views.add(v);
  depth_raycaster rc;
  const VpgResult r = ground_scene(Kitchen::info(), k.overview_view(), views, model, detector, rc);
  const auto none = r.issues(VpgIssue::no_local_view);
  REQUIRE(none.size() == 1);
  CHECK(none[0]->label == "cabinet");
  CHECK(r.scene.object_points.size() == 3);
  CHECK(points_of(r.scene, "cabinet").empty());
}

TEST_CASE("same-label detections close together merge into one object point") {
  const Kitchen& k = kitchen();
  truth_detector det(k.scene);
  // The mug found twice: the whole mug, and its handle alone, reported as "mug" with a lower score.
  det.extra(k.overview, "mug", {"mug", 0.7, *k.overview.part_mask(2, 1).bounding_box(), k.overview.part_mask(2, 1)});
  scripted_model model;
  const VpgResult r = ground_kitchen(model, det);
  CHECK(r.scene.object_points.size() == 3);
  const auto merged = r.issues(VpgIssue::merged_object_point);
  REQUIRE(merged.size() == 1);
  CHECK(merged[0]->label == "mug");
  VpgOptions apart;
  apart.object_merge_distance = 0.01;
  scripted_model model2;
  truth_detector det2(k.scene);
  det2.extra(k.overview, "mug", {"mug", 0.7, *k.overview.part_mask(2, 1).bounding_box(), k.overview.part_mask(2, 1)});
  CHECK(ground_kitchen(model2, det2, apart).scene.object_points.size() == 4);
}

TEST_CASE("sibling groups become objects with distinct names, and repeated parts merge") {
  Scene scene;
  VpgOptions o;
  std::map<std::string, std::string> engine;
  std::vector<VpgDiagnostic> report;
  const auto part = [](int mark, const std::string& object, const std::string& name, std::vector<int> sib, Vec3 at,
                       std::string engine_id = {}) {
    GroundedPart p;
    p.mark = mark;
    p.lifted.hit.position = at;
    p.lifted.hit.object = std::move(engine_id);
    p.description.id = mark;
    p.description.object = object;
    p.description.part = name;
    p.description.siblings = std::move(sib);
    return p;
  };
  // Two bottles side by side in one close-up: two sibling groups of the same name.
  LocalGrounding a;
  a.object_point = 1;
  a.view = "a";
  a.parts = {part(1, "bottle", "cap", {2}, Vec3(0, 1, 0)), part(2, "bottle", "body", {}, Vec3(0, 0.9, 0)),
             part(3, "bottle", "cap", {4}, Vec3(0.2, 1, 0)), part(4, "bottle", "body", {3}, Vec3(0.2, 0.9, 0))};
  add_interaction_points(scene, a, o, engine, report);
  REQUIRE(scene.interaction_points.size() == 4);
  CHECK(scene.interaction_points[0].descriptor.object == "bottle");
  CHECK(scene.interaction_points[1].descriptor.object == "bottle"); // mark 2 joined by mark 1's sibling list
  CHECK(scene.interaction_points[2].descriptor.object == "bottle 2");
  CHECK(scene.interaction_points[3].descriptor.object == "bottle 2");
  CHECK(scene.interaction_points[2].id == 103);
  // A later close-up sees the second bottle's cap again (1 cm away) and a new part of it.
  LocalGrounding b;
  b.object_point = 2;
  b.view = "b";
  b.parts = {part(1, "water bottle", "cap", {2}, Vec3(0.2, 1.01, 0)), part(2, "water bottle", "label", {1}, Vec3(0.2, 0.95, 0.01))};
  add_interaction_points(scene, b, o, engine, report);
  REQUIRE(scene.interaction_points.size() == 5);
  CHECK(scene.interaction_points[4].id == 202);
  CHECK(scene.interaction_points[4].descriptor.object == "bottle 2");
  REQUIRE(report.size() == 1);
  CHECK(report[0].issue == VpgIssue::merged_interaction_point);
  // Engine object ids join views too.
  LocalGrounding c;
  c.object_point = 3;
  c.parts = {part(1, "kettle", "handle", {}, Vec3(5, 1, 0), "Kettle_01")};
  add_interaction_points(scene, c, o, engine, report);
  LocalGrounding d;
  d.object_point = 4;
  d.parts = {part(1, "electric kettle", "lid", {}, Vec3(5, 1.2, 0), "Kettle_01")};
  add_interaction_points(scene, d, o, engine, report);
  CHECK(scene.interaction_points.back().descriptor.object == "kettle");
}

TEST_CASE("options that would reuse interaction point ids are refused") {
  scripted_model model;
  truth_detector detector{kitchen().scene};
  VpgOptions o;
  o.max_marks = 100;
  CHECK_THROWS_WITH_AS((void)ground_kitchen(model, detector, o), "VPG options: max_marks (100) must be below id_stride (100)", error);
}

TEST_CASE("view_set picks the nearest view that sees the point unoccluded") {
  const Kitchen& k = kitchen();
  const view_set views = k.local_views();
  ObjectPoint o;
  o.position = k.anchors.at({"microwave", "handle"});
  REQUIRE(views.pick(o));
  CHECK(views.views()[*views.pick(o)].name() == "close-up microwave");
  o.position = Vec3(0, 5, -5); // behind every camera
  CHECK_FALSE(views.pick(o).has_value());
  // A point inside the cabinet, seen through its front: hidden.
  o.position = Vec3(1.2, 0.45, 1.6);
  CHECK_FALSE(views.pick(o).has_value());
}
