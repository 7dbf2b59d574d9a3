#pragma once
/// @file
/// The retry policy of the HTTP clients, as pure functions: which failures are retried,
/// exponential backoff with full jitter from a seedable source, and the server's
/// `retry-after-ms` / `Retry-After` hints (seconds or HTTP date), capped.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

namespace bimanual {

/// How often and how long to retry.
struct RetryPolicy {
  int max_attempts = 4;                          ///< HTTP requests in all, the first included (1: never retry)
  std::chrono::milliseconds base{500};           ///< the ceiling of the first retry's wait
  std::chrono::milliseconds cap{20'000};         ///< the largest ceiling of any wait
  std::chrono::milliseconds max_server_wait{60'000}; ///< a server's retry-after hint is cut to this
  friend bool operator==(const RetryPolicy&, const RetryPolicy&) = default;
};

/// A small seedable random source for jitter (splitmix64): the same seed gives the same waits
/// on every platform and standard library.
class JitterSource {
 public:
  /// A source started at `seed`.
  explicit constexpr JitterSource(std::uint64_t seed) noexcept : state_(seed) {}
  /// The next 64 random bits.
  constexpr std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// A uniform integer in [0, n] (n >= 0).
  constexpr std::int64_t uniform_to(std::int64_t n) noexcept {
    if (n <= 0) return 0;
    const std::uint64_t range = static_cast<std::uint64_t>(n) + 1;
    // Rejection sampling keeps the draw exactly uniform.
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
    std::uint64_t r = next();
    while (r >= limit) r = next();
    return static_cast<std::int64_t>(r % range);
  }

 private:
  std::uint64_t state_;
};

/// True for the statuses that are retried: 408, 409, 429 and 5xx.
[[nodiscard]] constexpr bool is_retryable_status(int status) noexcept {
  return status == 408 || status == 409 || status == 429 || (status >= 500 && status <= 599);
}

/// True when an HTTP failure is retried: a retryable status, except a 429 whose code or type is
/// `insufficient_quota` (waiting does not refill a quota).
[[nodiscard]] constexpr bool is_retryable_http_failure(int status, std::string_view code, std::string_view type) noexcept {
  if (status == 429 && (code == "insufficient_quota" || type == "insufficient_quota")) return false;
  return is_retryable_status(status);
}

/// The ceiling of the wait before retry number `retry` (1 = the first retry):
/// min(cap, base * 2^(retry - 1)); never overflows.
[[nodiscard]] constexpr std::chrono::milliseconds backoff_ceiling(const RetryPolicy& p, int retry) noexcept {
  const std::int64_t cap = p.cap.count() < 0 ? 0 : p.cap.count();
  std::int64_t c = p.base.count() < 0 ? 0 : p.base.count();
  if (c >= cap) return std::chrono::milliseconds(cap);
  for (int i = 1; i < retry; ++i) {
    if (c > cap / 2) return std::chrono::milliseconds(cap);
    c *= 2;
  }
  return std::chrono::milliseconds(c < cap ? c : cap);
}

/// Full jitter: a wait drawn uniformly from [0, backoff_ceiling(p, retry)].
[[nodiscard]] constexpr std::chrono::milliseconds jittered_backoff(const RetryPolicy& p, int retry,
                                                                   JitterSource& rng) noexcept {
  return std::chrono::milliseconds(rng.uniform_to(backoff_ceiling(p, retry).count()));
}

/// The wait before retry number `retry`: the server's hint cut to `max_server_wait` when there is
/// one, else full jitter.
[[nodiscard]] constexpr std::chrono::milliseconds retry_delay(const RetryPolicy& p, int retry,
                                                              std::optional<std::chrono::milliseconds> server_hint,
                                                              JitterSource& rng) noexcept {
  if (server_hint) {
    const auto h = server_hint->count() < 0 ? std::chrono::milliseconds(0) : *server_hint;
    return h < p.max_server_wait ? h : p.max_server_wait;
  }
  return jittered_backoff(p, retry, rng);
}

namespace model_detail {

/// `s` without leading and trailing spaces and tabs.
[[nodiscard]] constexpr std::string_view trim_http(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

/// Reads the unsigned decimal at the front of `s` (at most 18 digits), advancing `s`.
[[nodiscard]] constexpr std::optional<std::int64_t> take_digits(std::string_view& s, std::size_t max_digits = 18) noexcept {
  std::size_t n = 0;
  std::int64_t v = 0;
  while (n < s.size() && s[n] >= '0' && s[n] <= '9') {
    if (n == max_digits) return std::nullopt;
    v = v * 10 + (s[n] - '0');
    ++n;
  }
  if (n == 0) return std::nullopt;
  s.remove_prefix(n);
  return v;
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
[[nodiscard]] constexpr std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) noexcept {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

/// The month number (1..12) of a three-letter English month name, or 0.
[[nodiscard]] constexpr unsigned month_number(std::string_view m) noexcept {
  constexpr std::string_view names[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                        "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  for (unsigned i = 0; i < 12; ++i)
    if (names[i] == m) return i + 1;
  return 0;
}

/// Reads "HH:MM:SS" at the front of `s` as seconds of the day.
[[nodiscard]] constexpr std::optional<std::int64_t> take_clock(std::string_view& s) noexcept {
  const auto h = take_digits(s, 2);
  if (!h || s.empty() || s.front() != ':') return std::nullopt;
  s.remove_prefix(1);
  const auto mi = take_digits(s, 2);
  if (!mi || s.empty() || s.front() != ':') return std::nullopt;
  s.remove_prefix(1);
  const auto se = take_digits(s, 2);
  if (!se || *h > 23 || *mi > 59 || *se > 60) return std::nullopt;
  return *h * 3600 + *mi * 60 + *se;
}

/// Consumes `lit` at the front of `s`.
[[nodiscard]] constexpr bool take_literal(std::string_view& s, std::string_view lit) noexcept {
  if (s.substr(0, lit.size()) != lit) return false;
  s.remove_prefix(lit.size());
  return true;
}

} // namespace model_detail

/// The time an HTTP date names (RFC 9110: IMF-fixdate "Sun, 06 Nov 1994 08:49:37 GMT", the
/// obsolete RFC 850 "Sunday, 06-Nov-94 08:49:37 GMT" and asctime "Sun Nov  6 08:49:37 1994"),
/// or nothing.
[[nodiscard]] constexpr std::optional<std::chrono::sys_seconds> parse_http_date(std::string_view text) noexcept {
  using namespace model_detail;
  std::string_view s = trim_http(text);
  const auto comma = s.find(',');
  std::int64_t year = 0;
  unsigned month = 0, day = 0;
  std::optional<std::int64_t> clock;
  if (comma != std::string_view::npos) {
    s.remove_prefix(comma + 1);
    if (!take_literal(s, " ")) return std::nullopt;
    const auto d = take_digits(s, 2);
    if (!d) return std::nullopt;
    day = static_cast<unsigned>(*d);
    const bool rfc850 = !s.empty() && s.front() == '-';
    if (!take_literal(s, rfc850 ? "-" : " ")) return std::nullopt;
    month = month_number(s.substr(0, 3));
    s.remove_prefix(s.size() < 3 ? s.size() : 3);
    if (!take_literal(s, rfc850 ? "-" : " ")) return std::nullopt;
    const auto y = take_digits(s, 4);
    if (!y) return std::nullopt;
    year = *y;
    if (rfc850) year += year < 70 ? 2000 : (year < 100 ? 1900 : 0);
    if (!take_literal(s, " ")) return std::nullopt;
    clock = take_clock(s);
    if (!take_literal(s, " GMT") || !s.empty()) return std::nullopt;
  } else {
    // asctime: "Sun Nov  6 08:49:37 1994"
    if (s.size() < 4 || s[3] != ' ') return std::nullopt;
    s.remove_prefix(4);
    month = month_number(s.substr(0, 3));
    s.remove_prefix(s.size() < 3 ? s.size() : 3);
    if (!take_literal(s, " ")) return std::nullopt;
    if (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    const auto d = take_digits(s, 2);
    if (!d || !take_literal(s, " ")) return std::nullopt;
    day = static_cast<unsigned>(*d);
    clock = take_clock(s);
    if (!take_literal(s, " ")) return std::nullopt;
    const auto y = take_digits(s, 4);
    if (!y || !s.empty()) return std::nullopt;
    year = *y;
  }
  if (month == 0 || day < 1 || day > 31 || !clock) return std::nullopt;
  const std::int64_t seconds = days_from_civil(year, month, day) * 86400 + *clock;
  return std::chrono::sys_seconds(std::chrono::seconds(seconds));
}

/// The wait a `retry-after-ms` header asks for (a non-negative number of milliseconds, fractions
/// rounded up), or nothing.
[[nodiscard]] constexpr std::optional<std::chrono::milliseconds> parse_retry_after_ms(std::string_view text) noexcept {
  std::string_view s = model_detail::trim_http(text);
  const auto whole = model_detail::take_digits(s);
  if (!whole) return std::nullopt;
  std::int64_t ms = *whole;
  if (!s.empty() && s.front() == '.') {
    s.remove_prefix(1);
    bool any_nonzero = false, any_digit = false;
    while (!s.empty() && s.front() >= '0' && s.front() <= '9') {
      any_digit = true;
      any_nonzero = any_nonzero || s.front() != '0';
      s.remove_prefix(1);
    }
    if (!any_digit) return std::nullopt;
    if (any_nonzero) ++ms;
  }
  if (!s.empty()) return std::nullopt;
  return std::chrono::milliseconds(ms);
}

/// The wait a `Retry-After` header asks for: delta-seconds, or an HTTP date taken relative to `now`
/// (a date in the past asks for no wait); nothing when the value is neither.
[[nodiscard]] constexpr std::optional<std::chrono::milliseconds> parse_retry_after(
    std::string_view text, std::chrono::system_clock::time_point now) noexcept {
  std::string_view s = model_detail::trim_http(text);
  std::string_view digits = s;
  if (const auto secs = model_detail::take_digits(digits, 12); secs && digits.empty())
    return std::chrono::milliseconds(*secs * 1000);
  const auto date = parse_http_date(s);
  if (!date) return std::nullopt;
  const auto delta = std::chrono::duration_cast<std::chrono::milliseconds>(*date - now);
  return delta.count() > 0 ? delta : std::chrono::milliseconds(0);
}

/// The server's hint from both headers (pass nothing for an absent header): `retry-after-ms` wins
/// over `Retry-After`; an unreadable value counts as absent.
[[nodiscard]] constexpr std::optional<std::chrono::milliseconds> server_retry_hint(
    std::optional<std::string_view> retry_after_ms, std::optional<std::string_view> retry_after,
    std::chrono::system_clock::time_point now) noexcept {
  if (retry_after_ms)
    if (auto v = parse_retry_after_ms(*retry_after_ms)) return v;
  if (retry_after)
    if (auto v = parse_retry_after(*retry_after, now)) return v;
  return std::nullopt;
}

} // namespace bimanual
