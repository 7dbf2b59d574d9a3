#pragma once
/// @file
/// `any_model_client`: a type-erased `ModelClient`, for choosing a client at run time (a live
/// server, a recorder around it, a replay of a cassette, a fixture) behind one planner type.
#include <bimanual/model/concepts.hpp>

#include <memory>
#include <type_traits>
#include <utility>

namespace bimanual {

/// Holds any `ModelClient`, owned or borrowed (`borrow`), and forwards `chat` to it. Copies share
/// the held client.
class any_model_client {
 public:
  /// Takes ownership of `client`.
  template <class C>
    requires(!std::is_same_v<std::remove_cvref_t<C>, any_model_client> && ModelClient<std::remove_cvref_t<C>>)
  explicit any_model_client(C&& client)
      : self_(std::make_shared<holder<std::remove_cvref_t<C>>>(std::forward<C>(client))) {}

  /// Borrows `*client`, which must outlive every copy of this object.
  template <class C>
    requires ModelClient<C>
  [[nodiscard]] static any_model_client borrow(C* client) {
    return any_model_client(std::make_shared<borrowed<C>>(client));
  }

  /// Asks the held client.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request) { return self_->chat(request); }

 private:
  struct base {
    virtual ~base() = default;
    virtual ChatResponse chat(const ChatRequest& request) = 0;
  };
  template <class C>
  struct holder final : base {
    explicit holder(C c) : client(std::move(c)) {}
    ChatResponse chat(const ChatRequest& request) override { return client.chat(request); }
    C client;
  };
  template <class C>
  struct borrowed final : base {
    explicit borrowed(C* c) : client(c) {}
    ChatResponse chat(const ChatRequest& request) override { return client->chat(request); }
    C* client;
  };
  explicit any_model_client(std::shared_ptr<base> self) : self_(std::move(self)) {}

  std::shared_ptr<base> self_;
};

static_assert(ModelClient<any_model_client>);

} // namespace bimanual
