// openai_embedder: POST /embeddings in batches, results reordered by index.

#include <bimanual/model/openai.hpp>

#include "http.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <utility>

namespace bimanual {

struct openai_embedder::impl {
  OpenAIEmbedderOptions options;
  openai_detail::http_endpoint endpoint;
  std::string url;
  std::atomic<std::size_t> learned_dimension{0};
  std::atomic<std::size_t> requests{0};
  mutable std::mutex usage_mutex;
  Usage usage;

  explicit impl(OpenAIEmbedderOptions o)
      : options(std::move(o)), endpoint(options, "openai_embedder"), url(endpoint.url("/embeddings")) {
    if (options.model.empty()) throw error("openai_embedder: model must not be empty");
    if (options.batch_size == 0) throw error("openai_embedder: batch_size must be at least 1");
    if (options.dimensions && *options.dimensions == 0) throw error("openai_embedder: dimensions must be at least 1");
  }
};

openai_embedder::openai_embedder(OpenAIEmbedderOptions options) : impl_(std::make_unique<impl>(std::move(options))) {}
openai_embedder::~openai_embedder() = default;
openai_embedder::openai_embedder(openai_embedder&&) noexcept = default;
openai_embedder& openai_embedder::operator=(openai_embedder&&) noexcept = default;

const OpenAIEmbedderOptions& openai_embedder::options() const noexcept { return impl_->options; }
const std::string& openai_embedder::embeddings_url() const noexcept { return impl_->url; }
bool openai_embedder::has_api_key() const noexcept { return impl_->endpoint.has_key(); }
std::size_t openai_embedder::requests_sent() const noexcept { return impl_->requests.load(); }

Usage openai_embedder::usage() const {
  std::lock_guard<std::mutex> lock(impl_->usage_mutex);
  return impl_->usage;
}

std::size_t openai_embedder::dimension() const {
  if (impl_->options.dimensions) return *impl_->options.dimensions;
  if (const std::size_t d = impl_->learned_dimension.load()) return d;
  return embed("dimension").size();
}

std::vector<float> openai_embedder::embed(std::string_view text) const {
  const std::string input(text);
  auto vectors = embed_batch(std::span<const std::string>(&input, 1));
  return std::move(vectors.front());
}

std::vector<std::vector<float>> openai_embedder::embed_batch(std::span<const std::string> texts) const {
  impl& m = *impl_;
  std::vector<std::vector<float>> out;
  out.reserve(texts.size());
  const openai_detail::call_settings settings = m.endpoint.settings(nullptr);
  const std::optional<std::size_t> send_dims = m.options.send_dimensions ? m.options.dimensions : std::nullopt;
  const std::string source = "<response from " + openai_detail::display_url(m.url) + ">";
  for (std::size_t start = 0; start < texts.size(); start += m.options.batch_size) {
    const auto chunk = texts.subspan(start, std::min(m.options.batch_size, texts.size() - start));
    const std::string body = openai_wire::embeddings_body(m.options.model, chunk, send_dims, m.options.extra_body)
                                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    openai_detail::call_stats stats;
    openai_detail::http_result r;
    try {
      r = m.endpoint.post(m.url, [&] { return body; }, settings, stats);
    } catch (...) {
      m.requests += static_cast<std::size_t>(stats.attempts);
      throw;
    }
    m.requests += static_cast<std::size_t>(stats.attempts);
    openai_wire::Embeddings e;
    try {
      e = openai_wire::parse_embeddings(r.body, source, chunk.size());
    } catch (const parse_error& err) {
      throw m.endpoint.invalid_response(r, m.url, err.what(), stats);
    }
    const std::size_t got = e.vectors.front().size();
    std::size_t want = m.options.dimensions.value_or(0);
    if (want == 0) {
      std::size_t expected = 0;
      if (!m.learned_dimension.compare_exchange_strong(expected, got)) want = expected;
    }
    if (want != 0 && got != want)
      throw m.endpoint.invalid_response(r, m.url,
                                        source + ": expected vectors of " + std::to_string(want) + " numbers, got " +
                                            std::to_string(got),
                                        stats);
    {
      std::lock_guard<std::mutex> lock(m.usage_mutex);
      m.usage += e.usage;
    }
    for (auto& v : e.vectors) out.push_back(std::move(v));
  }
  return out;
}

} // namespace bimanual
