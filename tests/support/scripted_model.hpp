#pragma once
/// @file
/// A scripted ModelClient for tests: answers come from a queue of texts, then from a handler that
/// sees the request; every request is recorded. Running out of answers is a bimanual::error.

#include <bimanual/error.hpp>
#include <bimanual/model/concepts.hpp>

#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace bimanual::test {

/// A ModelClient whose answers are scripted.
class scripted_model {
 public:
  /// Computes an answer's text from the request.
  using handler = std::function<std::string(const ChatRequest&)>;

  /// Queues `text` as the next answer.
  void then(std::string text) { queue_.push_back(std::move(text)); }
  /// Answers with `h` whenever the queue is empty.
  void otherwise(handler h) { handler_ = std::move(h); }
  /// Every request so far.
  [[nodiscard]] const std::vector<ChatRequest>& requests() const noexcept { return requests_; }

  /// The next scripted answer (finish reason "stop", a token count of 10 in and 5 out).
  ChatResponse chat(const ChatRequest& request) {
    requests_.push_back(request);
    ChatResponse r;
    if (!queue_.empty()) {
      r.text = std::move(queue_.front());
      queue_.pop_front();
    } else if (handler_) {
      r.text = handler_(request);
    } else {
      throw error("scripted_model: no answer left for request " + std::to_string(requests_.size()));
    }
    r.finish_reason = "stop";
    r.model = "scripted";
    r.usage = {10, 5, 15, 0};
    return r;
  }

 private:
  std::deque<std::string> queue_;
  handler handler_;
  std::vector<ChatRequest> requests_;
};

static_assert(ModelClient<scripted_model>);

} // namespace bimanual::test
