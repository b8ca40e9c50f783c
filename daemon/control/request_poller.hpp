// Requests that wait for the RT thread (a parameter's acknowledgement, a table's export), polled on
// a server's own thread every kPollInterval until they answer: the thread serving its clients
// never waits. The control socket's connections and the live view's sessions each keep one.
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace jointd::control {

class RequestPoller {
 public:
  static constexpr auto kPollInterval = std::chrono::milliseconds(1);
  // Returns true once the request answered (it has sent its answer itself); false to be polled
  // again. It may add polls and cancel the poller.
  using Poll = std::function<bool()>;

  explicit RequestPoller(const boost::asio::any_io_executor& executor)
      : state_(std::make_shared<State>(executor)) {}
  RequestPoller(const RequestPoller&) = delete;
  RequestPoller& operator=(const RequestPoller&) = delete;
  ~RequestPoller() { cancel(); }

  // Polls `poll` from the next interval on (the caller has tried it once), in the order added.
  void add(Poll poll) {
    state_->waiting.push_back(std::move(poll));
    arm(state_);
  }
  std::size_t waiting() const noexcept { return state_->waiting.size(); }
  // Polls no more: the waiting requests are dropped (abandoned by their owners).
  void cancel() noexcept {
    state_->timer.cancel();
    state_->armed = false;
    ++state_->generation;
    state_->waiting.clear();
  }

 private:
  // Shared with the timer's handler, which may run after the poller is gone (then it does
  // nothing).
  struct State {
    explicit State(const boost::asio::any_io_executor& executor) : timer(executor) {}
    boost::asio::steady_timer timer;
    std::vector<Poll> waiting;
    std::uint64_t generation = 0;  // one more at each cancel()
    bool armed = false;
  };

  static void arm(const std::shared_ptr<State>& state) {
    if (state->armed || state->waiting.empty()) return;
    state->armed = true;
    state->timer.expires_after(kPollInterval);
    state->timer.async_wait([state](const boost::system::error_code& error) {
      if (error || !state->armed) return;
      state->armed = false;
      poll_all(state);
    });
  }

  // Each waiting request once; those still waiting go first again, before any their answers
  // added.
  static void poll_all(const std::shared_ptr<State>& state) {
    std::vector<Poll> polling = std::exchange(state->waiting, {});
    std::vector<Poll> still;
    const std::uint64_t generation = state->generation;
    for (Poll& poll : polling) {
      if (state->generation != generation) return;  // cancelled by an answer
      if (!poll()) still.push_back(std::move(poll));
    }
    if (state->generation != generation) return;
    state->waiting.insert(state->waiting.begin(), std::make_move_iterator(still.begin()),
                          std::make_move_iterator(still.end()));
    arm(state);
  }

  std::shared_ptr<State> state_;
};

}  // namespace jointd::control
