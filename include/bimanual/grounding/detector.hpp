#pragma once
/// @file
/// The detector plug: an image and text prompts in, labelled detections (score, box, mask) out.
/// Grounded-SAM is the reference engine; `http_detector.hpp` speaks the JSON protocol of
/// docs/grounding.md, `detector_protocol.hpp` holds that protocol's encoding.

#include <bimanual/error.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/grounding/masks.hpp>

#include <cmath>
#include <concepts>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace bimanual {

/// One detected region.
struct Detection {
  std::string label;  ///< the prompt (or phrase) it answers, e.g. "mug" or "handle"
  double score = 0.0; ///< confidence in [0, 1]
  Box box;            ///< the box around it, pixels
  Mask mask;          ///< its pixels; the same size as the image
};

/// A failure of the detector service (transport, HTTP status, an unreadable answer).
class detector_error : public error {
 public:
  /// `status` is the HTTP status (0 without an answer); `server_message` the server's text, if any.
  detector_error(const std::string& what, int status = 0, std::string server_message = {})
      : error(what), status_(status), server_message_(std::move(server_message)) {}
  /// The HTTP status, 0 when no answer came.
  [[nodiscard]] int status() const noexcept { return status_; }
  /// What the server said, shortened (may be empty).
  [[nodiscard]] const std::string& server_message() const noexcept { return server_message_; }

 private:
  int status_ = 0;
  std::string server_message_;
};

namespace grounding_detail {
/// `T` has `detect(const RgbImage&, const std::vector<std::string>&)` giving detections.
template <class T>
concept has_detect = requires(T& d, const RgbImage& image, const std::vector<std::string>& prompts) {
  { d.detect(image, prompts) } -> std::convertible_to<std::vector<Detection>>;
};
} // namespace grounding_detail

/// Finds regions answering text prompts: `std::vector<Detection> detect(const RgbImage&, const
/// std::vector<std::string>& prompts)`. Masks must have the image's size; scores need not be
/// filtered (VPG applies its own threshold).
template <class T>
concept Detector = grounding_detail::has_detect<T>;

/// Compile-time check with a message naming what `T` lacks; use at entry points.
template <class T>
constexpr bool require_detector() noexcept {
  static_assert(grounding_detail::has_detect<T>,
                "a Detector needs a member `std::vector<bimanual::Detection> detect(const bimanual::RgbImage&, const "
                "std::vector<std::string>& prompts)` (callable on a non-const object)");
  return grounding_detail::has_detect<T>;
}

/// Throws a bimanual::error naming `source` and the detection when a detection's mask does not have
/// the image's size or its score is not a finite number.
inline void check_detections(const std::vector<Detection>& detections, ImageSize image, const std::string& source) {
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    const std::string who = source + ": detection " + std::to_string(i) + " (\"" + d.label + "\")";
    if (d.mask.size() != image)
      throw error(who + ": the mask is " + d.mask.size().to_string() + " but the image is " + image.to_string());
    if (!std::isfinite(d.score)) throw error(who + ": the score is not a finite number");
  }
}

} // namespace bimanual
