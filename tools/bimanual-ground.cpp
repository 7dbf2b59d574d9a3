// bimanual-ground: runs Visual Point Grounding on a folder of views and writes a bimanual-scene/1 file.
//
//   bimanual-ground --views DIR --detector URL --model-url URL --out scene.json [options]
//
// DIR holds `overview.<png|ppm>` and any number of close-up views `<name>.<png|ppm>`, each with its camera
// `<name>.camera.json` ("format": "bimanual-camera/1") and optionally a depth image
// `<name>.depth.<png|pgm|pfm>` (read as the camera file's "depth" section says). docs/grounding.md has
// the formats. Exit status: 0 the scene was written, 1 it was written without any object point, 2 the
// input could not be used (the message says why).

#include <bimanual/grounding.hpp>
#include <bimanual/grounding/http_detector.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/model/openai.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bimanual;

namespace {

const char* usage_text =
    "usage: bimanual-ground --views DIR --detector URL --model-url URL --out FILE [options]\n"
    "  --views DIR          overview.<png|ppm> + close-ups, each with <name>.camera.json and <name>.depth.<png|pgm|pfm>\n"
    "  --detector URL       the detector service (POST, docs/grounding.md), e.g. http://127.0.0.1:8000/detect\n"
    "  --model-url URL      an OpenAI-compatible API root, e.g. https://api.openai.com/v1 or http://127.0.0.1:8080/v1\n"
    "  --model NAME         the vision model (default gpt-4.1)\n"
    "  --api-key-env VAR    the environment variable holding the model's key (default OPENAI_API_KEY; '' for none)\n"
    "  --detector-key-env VAR  an environment variable holding the detector's bearer token (default none)\n"
    "  --out FILE           the scene file to write\n"
    "  --name NAME          the scene's machine name (default: the folder's name)\n"
    "  --label TEXT         the scene label, e.g. \"Convenience Store\" (default: the name)\n"
    "  --command TEXT       a command the robot may be given (repeatable)\n"
    "  --commands-file FILE one command per line\n"
    "  --objects A,B,...    use these object labels instead of asking the model\n"
    "  --agent X,Y,Z[,H]    the agent's start position (and heading in degrees)\n"
    "  --min-score S        detections below are dropped (default 0.35)\n"
    "  --adjacency M        object points this close are adjacent (default 1.5)\n"
    "  --marks-dir DIR      write each Set-of-Marks image there as <view>.marks.png\n"
    "  --report FILE        write what did not become a point, and why, as JSON\n";

struct usage_error : error {
  using error::error;
};

/// One view's depth settings, by view name, behind one raycaster.
class per_view_depth {
 public:
  void set(const std::string& view, DepthSettings s) { settings_[view] = s; }
  RayResult raycast(const View& v, const Pixel& px) const {
    const auto it = settings_.find(v.name());
    return depth_raycaster(it == settings_.end() ? DepthSettings{} : it->second).raycast(v, px);
  }

 private:
  std::map<std::string, DepthSettings> settings_;
};

std::optional<fs::path> find_with(const fs::path& dir, const std::string& stem, std::initializer_list<const char*> exts) {
  for (const char* e : exts)
    if (fs::exists(dir / (stem + e))) return dir / (stem + e);
  return std::nullopt;
}

View load_view(const fs::path& dir, const std::string& stem, per_view_depth& depth_of) {
  const auto image_path = find_with(dir, stem, {".png", ".ppm"});
  if (!image_path) throw error((dir / stem).string() + ": no image (.png or .ppm)");
  const std::string cam_path = (dir / (stem + ".camera.json")).string();
  const std::string cam_text = io::detail::read_text_file(cam_path);
  const nlohmann::json cam_json = io::detail::parse_json(cam_text, cam_path);
  const io::detail::node root(cam_json, "$", cam_path);
  Camera cam = camera_from_json(root);
  const DepthSettings ds = depth_settings_from_json(root);
  depth_of.set(stem, ds);
  RgbImage image = load_rgb_image(image_path->string());
  std::optional<DepthImage> depth;
  if (const auto dp = find_with(dir, stem, {".depth.png", ".depth.pgm", ".depth.pfm"})) depth = load_depth_image(dp->string(), ds);
  require_image_size(cam.size(), image.size(), image_path->string() + " (camera " + cam_path + ")");
  if (depth) require_image_size(cam.size(), depth->size(), "the depth image of " + stem + " (camera " + cam_path + ")");
  return View(stem, std::move(image), std::move(cam), std::move(depth));
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

double number_arg(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !std::isfinite(d)) throw usage_error(flag + ": expected a number, got \"" + v + "\"");
  return d;
}

int run(int argc, char** argv) {
  std::map<std::string, std::string> one;
  std::vector<std::string> commands;
  const std::vector<std::string> valued{"--views", "--detector", "--model-url", "--model", "--api-key-env", "--detector-key-env",
                                        "--out", "--name", "--label", "--command", "--commands-file", "--objects", "--agent",
                                        "--min-score", "--adjacency", "--marks-dir", "--report"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << usage_text;
      return 0;
    }
    if (std::find(valued.begin(), valued.end(), a) == valued.end()) throw usage_error("unknown argument \"" + a + "\"");
    if (i + 1 >= argc) throw usage_error(a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--command")
      commands.push_back(v);
    else
      one[a] = v;
  }
  for (const char* required : {"--views", "--detector", "--model-url", "--out"})
    if (!one.count(required)) throw usage_error(std::string("missing ") + required);

  const fs::path dir = one["--views"];
  if (!fs::is_directory(dir)) throw file_error(dir.string(), "not a folder");
  if (one.count("--commands-file")) {
    std::istringstream lines(io::detail::read_text_file(one["--commands-file"]));
    for (std::string line; std::getline(lines, line);)
      if (line.find_first_not_of(" \t\r") != std::string::npos) commands.push_back(line);
  }

  SceneInfo info;
  info.name = one.count("--name") ? one["--name"] : fs::absolute(dir).lexically_normal().filename().string();
  if (info.name.empty()) info.name = "grounded_scene";
  info.label = one.count("--label") ? one["--label"] : info.name;
  info.commands = commands;
  if (one.count("--agent")) {
    const auto parts = split(one["--agent"], ',');
    if (parts.size() != 3 && parts.size() != 4) throw usage_error("--agent: expected X,Y,Z or X,Y,Z,HEADING");
    info.agent.position = Vec3(number_arg("--agent", parts[0]), number_arg("--agent", parts[1]), number_arg("--agent", parts[2]));
    if (parts.size() == 4) info.agent.heading_deg = number_arg("--agent", parts[3]);
  }

  VpgOptions options;
  if (one.count("--objects")) options.object_labels = split(one["--objects"], ',');
  if (one.count("--min-score")) options.min_score = number_arg("--min-score", one["--min-score"]);
  if (one.count("--adjacency")) options.adjacency_threshold = number_arg("--adjacency", one["--adjacency"]);

  per_view_depth raycaster;
  const View overview = load_view(dir, "overview", raycaster);
  view_set views;
  std::vector<std::string> stems;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    const std::string suffix = ".camera.json";
    if (f.size() > suffix.size() && f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const std::string stem = f.substr(0, f.size() - suffix.size());
      if (stem != "overview") stems.push_back(stem);
    }
  }
  std::sort(stems.begin(), stems.end());
  for (const std::string& s : stems) views.add(load_view(dir, s, raycaster));

  OpenAIClientOptions mo;
  mo.base_url = one["--model-url"];
  if (one.count("--model")) mo.model = one["--model"];
  if (one.count("--api-key-env")) mo.api_key_env = one["--api-key-env"];
  openai_client model(mo);
  HttpDetectorOptions dopt;
  dopt.url = one["--detector"];
  if (one.count("--detector-key-env")) dopt.api_key_env = one["--detector-key-env"];
  http_detector detector(dopt);

  const VpgResult result = ground_scene(info, overview, views, model, detector, raycaster, options);
  save_grounded_scene(one["--out"], result);

  if (one.count("--marks-dir")) {
    fs::create_directories(one["--marks-dir"]);
    for (const LocalGrounding& l : result.locals)
      if (!l.marked_image.empty()) save_png((fs::path(one["--marks-dir"]) / (l.view + ".marks.png")).string(), l.marked_image);
  }
  if (one.count("--report")) {
    nlohmann::ordered_json rep;
    rep["scene"] = one["--out"];
    rep["object_labels"] = result.object_labels;
    rep["object_points"] = result.scene.object_points.size();
    rep["interaction_points"] = result.scene.interaction_points.size();
    rep["model_calls"] = result.model_calls;
    rep["tokens"] = result.usage.total_tokens;
    nlohmann::ordered_json issues = nlohmann::ordered_json::array();
    for (const VpgDiagnostic& d : result.diagnostics)
      issues.push_back({{"issue", std::string(to_string(d.issue))}, {"view", d.view}, {"label", d.label}, {"message", d.message}});
    rep["diagnostics"] = std::move(issues);
    io::detail::write_text_file_atomically(one["--report"], rep.dump(2) + "\n");
  }
  std::cerr << "bimanual-ground: " << result.scene.object_points.size() << " object points, "
            << result.scene.interaction_points.size() << " interaction points, " << result.diagnostics.size()
            << " diagnostics, " << result.model_calls << " model calls -> " << one["--out"] << "\n";
  for (const VpgDiagnostic& d : result.diagnostics) std::cerr << "  " << to_string(d.issue) << ": " << d.message << "\n";
  return result.scene.object_points.empty() ? 1 : 0;
}

} // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const usage_error& e) {
    std::cerr << "bimanual-ground: " << e.what() << "\n" << usage_text;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bimanual-ground: " << e.what() << "\n";
    return 2;
  }
}
