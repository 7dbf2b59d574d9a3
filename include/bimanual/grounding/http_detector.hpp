#pragma once
/// @file
/// The HTTP detector adapter: a `Detector` that POSTs the protocol's request (detector_protocol.hpp) to a
/// service such as the reference Grounded-SAM server (examples/grounding/grounded_sam_server.py) and reads
/// its detections. Compiled: link `bimanual::grounding_http` (libcurl). docs/grounding.md has the protocol.

#include <bimanual/grounding/detector.hpp>
#include <bimanual/grounding/detector_protocol.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/model/retry.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace bimanual {

/// Settings of the HTTP detector.
struct HttpDetectorOptions {
  std::string url = "http://127.0.0.1:8000/detect";  ///< where requests are POSTed (http or https)
  DetectThresholds thresholds;                        ///< passed to the engine in every request
  std::string api_key_env;                            ///< an environment variable holding a bearer token; empty: none sent
  std::chrono::milliseconds connect_timeout{10'000};  ///< the longest wait for a connection, per attempt
  std::chrono::milliseconds total_timeout{120'000};   ///< the longest whole exchange, per attempt
  RetryPolicy retry{3, std::chrono::milliseconds{500}, std::chrono::milliseconds{5'000}, std::chrono::milliseconds{30'000}}; ///< attempts and backoff
  std::optional<std::uint64_t> jitter_seed;           ///< fixes the backoff jitter (tests); random when absent
  std::vector<std::pair<std::string, std::string>> headers; ///< extra request headers
  std::string ca_file;                                ///< a CA bundle for TLS instead of the system's (verification stays on)
  std::size_t max_response_bytes = 256u << 20;        ///< a longer answer is an error
};

/// A Detector over HTTP. Transport failures, timeouts and 408/429/5xx answers are retried by the policy
/// (honouring Retry-After); what still fails is a `detector_error` (status, server message), and a 2xx
/// answer that does not follow the protocol is a `parse_error` naming the URL and the JSON path.
/// One object may be used from one thread at a time.
class http_detector {
 public:
  /// A detector posting to `options.url`. Invalid options (no http(s) URL, timeouts not above zero, no
  /// attempt) are a bimanual::error; the token, if configured, is read from the environment here.
  explicit http_detector(HttpDetectorOptions options);

  /// The detections of `prompts` on `image`.
  std::vector<Detection> detect(const RgbImage& image, const std::vector<std::string>& prompts);

  /// The settings.
  [[nodiscard]] const HttpDetectorOptions& options() const noexcept { return options_; }
  /// HTTP requests sent by the last `detect`, the first included.
  [[nodiscard]] int last_attempts() const noexcept { return last_attempts_; }

 private:
  HttpDetectorOptions options_;
  std::string token_;
  JitterSource jitter_;
  int last_attempts_ = 0;
};

static_assert(Detector<http_detector>);

} // namespace bimanual
