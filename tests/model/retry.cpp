#include <bimanual/model/retry.hpp>

#include <doctest/doctest.h>

#include <chrono>
#include <vector>

using namespace bimanual;
using namespace std::chrono_literals;
using std::chrono::milliseconds;

TEST_CASE("retryable statuses are 408, 409, 429 and 5xx") {
  for (int s : {408, 409, 429, 500, 502, 503, 504, 599}) CHECK(is_retryable_status(s));
  for (int s : {200, 301, 400, 401, 403, 404, 422, 600}) CHECK_FALSE(is_retryable_status(s));
}

TEST_CASE("a 429 for insufficient quota is not retried, by code or by type") {
  CHECK(is_retryable_http_failure(429, "rate_limit_exceeded", "requests"));
  CHECK_FALSE(is_retryable_http_failure(429, "insufficient_quota", ""));
  CHECK_FALSE(is_retryable_http_failure(429, "", "insufficient_quota"));
  CHECK(is_retryable_http_failure(503, "insufficient_quota", ""));
  CHECK_FALSE(is_retryable_http_failure(401, "", ""));
}

TEST_CASE("the backoff ceiling doubles from base and stops at cap without overflow") {
  RetryPolicy p;
  p.base = 100ms;
  p.cap = 1000ms;
  CHECK(backoff_ceiling(p, 1) == 100ms);
  CHECK(backoff_ceiling(p, 2) == 200ms);
  CHECK(backoff_ceiling(p, 3) == 400ms);
  CHECK(backoff_ceiling(p, 4) == 800ms);
  CHECK(backoff_ceiling(p, 5) == 1000ms);
  CHECK(backoff_ceiling(p, 1000) == 1000ms);
  p.base = 5000ms;
  CHECK(backoff_ceiling(p, 1) == 1000ms);
}

TEST_CASE("full jitter stays within [0, ceiling] and reaches both ends of it") {
  RetryPolicy p;
  p.base = 8ms;
  p.cap = 64ms;
  JitterSource rng(42);
  for (int retry = 1; retry <= 6; ++retry) {
    const auto ceiling = backoff_ceiling(p, retry);
    bool saw_low = false, saw_high = false;
    for (int i = 0; i < 2000; ++i) {
      const auto d = jittered_backoff(p, retry, rng);
      REQUIRE(d >= 0ms);
      REQUIRE(d <= ceiling);
      saw_low = saw_low || d <= ceiling / 8;
      saw_high = saw_high || d >= ceiling - ceiling / 8;
    }
    CHECK(saw_low);
    CHECK(saw_high);
  }
}

TEST_CASE("full jitter averages half the ceiling") {
  RetryPolicy p;
  p.base = 1000ms;
  p.cap = 1000ms;
  JitterSource rng(7);
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) sum += static_cast<double>(jittered_backoff(p, 1, rng).count());
  CHECK(sum / n == doctest::Approx(500.0).epsilon(0.03));
}

TEST_CASE("the same seed gives the same waits and another seed other waits") {
  RetryPolicy p;
  const auto draw = [&](std::uint64_t seed) {
    JitterSource rng(seed);
    std::vector<milliseconds> out;
    for (int retry = 1; retry <= 8; ++retry) out.push_back(jittered_backoff(p, retry, rng));
    return out;
  };
  CHECK(draw(1234) == draw(1234));
  CHECK(draw(1234) != draw(4321));
}

TEST_CASE("the splitmix64 jitter source is fixed across platforms") {
  JitterSource rng(0);
  CHECK(rng.next() == 0xE220A8397B1DCDAFull);
  CHECK(rng.next() == 0x6E789E6AA1B965F4ull);
}

TEST_CASE("a server hint replaces the jitter and is cut to max_server_wait") {
  RetryPolicy p;
  p.max_server_wait = 2000ms;
  JitterSource rng(1);
  CHECK(retry_delay(p, 1, 50ms, rng) == 50ms);
  CHECK(retry_delay(p, 3, 0ms, rng) == 0ms);
  CHECK(retry_delay(p, 1, 3600000ms, rng) == 2000ms);
  CHECK(retry_delay(p, 1, std::nullopt, rng) <= backoff_ceiling(p, 1));
}

TEST_CASE("retry-after-ms reads whole and fractional milliseconds") {
  CHECK(parse_retry_after_ms("50") == 50ms);
  CHECK(parse_retry_after_ms(" 20 ") == 20ms);
  CHECK(parse_retry_after_ms("12.0") == 12ms);
  CHECK(parse_retry_after_ms("12.25") == 13ms);
  CHECK_FALSE(parse_retry_after_ms("").has_value());
  CHECK_FALSE(parse_retry_after_ms("-5").has_value());
  CHECK_FALSE(parse_retry_after_ms("soon").has_value());
  CHECK_FALSE(parse_retry_after_ms("5.").has_value());
}

TEST_CASE("http dates parse in all three RFC 9110 forms") {
  using std::chrono::sys_days;
  const auto want = sys_days{std::chrono::year{1994} / 11 / 6} + std::chrono::hours(8) + std::chrono::minutes(49) +
                    std::chrono::seconds(37);
  CHECK(parse_http_date("Sun, 06 Nov 1994 08:49:37 GMT") == want);
  CHECK(parse_http_date("Sunday, 06-Nov-94 08:49:37 GMT") == want);
  CHECK(parse_http_date("Sun Nov  6 08:49:37 1994") == want);
  CHECK_FALSE(parse_http_date("Sun, 06 Nov 1994 08:49:37 PST").has_value());
  CHECK_FALSE(parse_http_date("Sun, 06 Foo 1994 08:49:37 GMT").has_value());
  CHECK_FALSE(parse_http_date("yesterday").has_value());
}

TEST_CASE("Retry-After takes seconds or a date relative to now") {
  const auto now = std::chrono::sys_days{std::chrono::year{2024} / 1 / 1} + std::chrono::hours(12);
  CHECK(parse_retry_after("3", now) == 3000ms);
  CHECK(parse_retry_after("0", now) == 0ms);
  CHECK(parse_retry_after("Mon, 01 Jan 2024 12:00:20 GMT", now) == 20000ms);
  CHECK(parse_retry_after("Mon, 01 Jan 2024 11:00:00 GMT", now) == 0ms);
  CHECK_FALSE(parse_retry_after("1.5", now).has_value());
  CHECK_FALSE(parse_retry_after("later", now).has_value());
}

TEST_CASE("retry-after-ms wins over Retry-After and unreadable values count as absent") {
  const auto now = std::chrono::system_clock::now();
  CHECK(server_retry_hint("50", "10", now) == 50ms);
  CHECK(server_retry_hint(std::nullopt, "10", now) == 10000ms);
  CHECK(server_retry_hint("junk", "2", now) == 2000ms);
  CHECK_FALSE(server_retry_hint(std::nullopt, std::nullopt, now).has_value());
  CHECK_FALSE(server_retry_hint("junk", "junk", now).has_value());
}

static_assert(backoff_ceiling(RetryPolicy{4, milliseconds(10), milliseconds(15), milliseconds(60)}, 2) == milliseconds(15),
              "the ceiling is computable at compile time");
