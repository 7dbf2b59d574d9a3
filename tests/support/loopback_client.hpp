#pragma once
/// @file
/// The OpenAI-compatible client's settings for a loopback test server: no key, short bounded timeouts,
/// fast seeded retries (so retry tests take milliseconds and nothing hangs).

#include <bimanual/model/openai.hpp>

#include <chrono>
#include <string>

namespace bimanual::test {

/// Client settings for the server at `base_url` ("http://127.0.0.1:<port>/v1").
inline OpenAIClientOptions loopback_client_options(const std::string& base_url) {
  using namespace std::chrono_literals;
  OpenAIClientOptions o;
  o.base_url = base_url;
  o.model = "loopback-model";
  o.api_key_env = "";
  o.connect_timeout = 2000ms;
  o.total_timeout = 5000ms;
  o.retry.max_attempts = 3;
  o.retry.base = 5ms;
  o.retry.cap = 20ms;
  o.retry.max_server_wait = 200ms;
  o.jitter_seed = 1;
  return o;
}

} // namespace bimanual::test
