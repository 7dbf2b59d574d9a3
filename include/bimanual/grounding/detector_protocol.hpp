#pragma once
/// @file
/// The detector's JSON protocol (docs/grounding.md, "The detector protocol"): the request body
/// ("format": "bimanual-detect/1") and the answer ({"detections": [...]}), read with errors that
/// name the source, the JSON path and what was expected.

#include <bimanual/error.hpp>
#include <bimanual/grounding/detector.hpp>
#include <bimanual/grounding/masks.hpp>
#include <bimanual/grounding/png.hpp>
#include <bimanual/io/detail/reader.hpp>

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

/// The format tag of detector requests.
inline constexpr std::string_view detect_request_format = "bimanual-detect/1";

/// Thresholds a request passes on to the detection engine (Grounding DINO's box and text thresholds).
struct DetectThresholds {
  double box_threshold = 0.25;  ///< the engine drops boxes below this confidence
  double text_threshold = 0.25; ///< the engine drops phrases below this confidence
};

/// The request body: {format, image (PNG data URL), width, height, prompts, box_threshold, text_threshold}.
[[nodiscard]] inline nlohmann::json detect_request_to_json(const RgbImage& image, const std::vector<std::string>& prompts,
                                                           const DetectThresholds& t = {}) {
  nlohmann::json j;
  j["format"] = std::string(detect_request_format);
  j["image"] = png_data_url(image);
  j["width"] = image.width();
  j["height"] = image.height();
  j["prompts"] = prompts;
  j["box_threshold"] = t.box_threshold;
  j["text_threshold"] = t.text_threshold;
  return j;
}

/// One detection {label, score, box?, mask}: `box` [x0, y0, x1, y1] defaults to the mask's bounding box;
/// `mask` is COCO RLE (see masks.hpp) and must have the size `image`.
[[nodiscard]] inline Detection detection_from_json(const io::detail::node& n, ImageSize image) {
  n.require_object();
  Detection d;
  d.label = n.at("label").nonempty_string();
  const io::detail::node score = n.at("score");
  d.score = score.number();
  if (d.score < 0.0 || d.score > 1.0) score.fail("a score from 0 to 1");
  const io::detail::node mask = n.at("mask");
  d.mask = rle_from_json(mask);
  if (d.mask.size() != image)
    throw parse_error(mask.file(), mask.path() + ".size", "the image's size [" + std::to_string(image.height) + ", " +
                                                              std::to_string(image.width) + "] ([height, width])",
                      "[" + std::to_string(d.mask.height()) + ", " + std::to_string(d.mask.width()) + "]");
  if (const auto b = n.find("box")) {
    if (!b->json().is_array() || b->json().size() != 4) b->fail("[x0, y0, x1, y1] in pixels");
    d.box = {(*b)[0].number(), (*b)[1].number(), (*b)[2].number(), (*b)[3].number()};
    if (d.box.x1 < d.box.x0 || d.box.y1 < d.box.y0) b->fail("[x0, y0, x1, y1] with x0 <= x1 and y0 <= y1");
  } else if (const auto bb = d.mask.bounding_box()) {
    d.box = *bb;
  }
  return d;
}

/// Reads a detector answer {"detections": [...]} for an image of size `image`; `source_label` (the
/// detector's URL, a file) is the "file" of every error. Throws parse_error.
[[nodiscard]] inline std::vector<Detection> parse_detections(std::string_view text, ImageSize image,
                                                             const std::string& source_label) {
  const nlohmann::json j = io::detail::parse_json(text, source_label);
  const io::detail::node root(j, "$", source_label);
  root.require_object();
  std::vector<Detection> out;
  root.at("detections").each([&](const io::detail::node& n) { out.push_back(detection_from_json(n, image)); });
  return out;
}

/// The answer document for `detections` (uncompressed RLE masks), as a server would write it.
[[nodiscard]] inline nlohmann::json detections_to_json(const std::vector<Detection>& detections) {
  nlohmann::json arr = nlohmann::json::array();
  for (const Detection& d : detections)
    arr.push_back({{"label", d.label},
                   {"score", d.score},
                   {"box", {d.box.x0, d.box.y0, d.box.x1, d.box.y1}},
                   {"mask", rle_to_json(d.mask)}});
  return {{"detections", std::move(arr)}};
}

} // namespace bimanual
