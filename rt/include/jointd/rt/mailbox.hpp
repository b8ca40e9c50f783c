// Mailbox: a non-RT thread asks the real-time thread to do one thing at its next tick and learns
// when it was done. The RT side's work is what the controller ABI marks [RT] but the operator
// starts: export a learned table into a preallocated buffer, import one, reset, checkpoint.
//
// One request is in flight at a time. A requester posts {kind, target, payload} and gets a ticket;
// the RT thread polls pending() once per tick, does the work, and calls complete(status, tick);
// the ticket holder collects the completion, which frees the mailbox for the next request. The
// payload buffer belongs to the requester and must stay valid until it has collected.
//
//   requester (non-RT)        state        RT thread
//   try_post   kFree -> kClaimed -> kPosted
//                                  kPosted -> kDone        pending(), work, complete()
//   try_collect      kDone  -> kFree
//
// Any number of requester threads may post (the claim is a compare-exchange); only the holder of
// a ticket collects it. A requester that gives up waiting must still collect later: until then the
// mailbox stays busy and the RT thread may still write to the payload.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace jointd::rt {

struct Request {
  std::uint32_t kind = 0;          // what to do; the daemon defines the kinds
  std::uint32_t target = 0;        // e.g. a joint index
  std::span<std::byte> payload{};  // input and/or output, owned by the requester
};

struct Completion {
  std::int32_t status = 0;  // 0 on success; the meaning of others is the kind's
  std::uint64_t tick = 0;   // the RT tick at which the request was carried out
};

class Mailbox {
 public:
  using Ticket = std::uint64_t;

  // Requester side. nullopt while another request is in flight.
  std::optional<Ticket> try_post(const Request& request) noexcept {
    std::uint32_t expected = kFree;
    if (!state_.compare_exchange_strong(expected, kClaimed, std::memory_order_acquire,
                                        std::memory_order_relaxed)) {
      return std::nullopt;
    }
    request_ = request;
    const Ticket ticket = ticket_.load(std::memory_order_relaxed) + 1;
    ticket_.store(ticket, std::memory_order_relaxed);
    state_.store(kPosted, std::memory_order_release);
    return ticket;
  }

  // Requester side: the completion of `ticket` once the RT thread has finished it, exactly once.
  std::optional<Completion> try_collect(Ticket ticket) noexcept {
    // The ticket is read after the acquire, so a kDone seen here is known to be this ticket's.
    if (state_.load(std::memory_order_acquire) != kDone) return std::nullopt;
    if (ticket_.load(std::memory_order_relaxed) != ticket) return std::nullopt;
    const Completion completion = completion_;
    state_.store(kFree, std::memory_order_release);
    return completion;
  }

  // [RT] The request to carry out now, or nullptr. It stays pending until complete().
  const Request* pending() const noexcept {
    return state_.load(std::memory_order_acquire) == kPosted ? &request_ : nullptr;
  }

  // [RT] Finish the pending request. Only valid while pending() returns it.
  void complete(std::int32_t status, std::uint64_t tick) noexcept {
    completion_ = Completion{status, tick};
    state_.store(kDone, std::memory_order_release);
  }

 private:
  enum State : std::uint32_t { kFree, kClaimed, kPosted, kDone };

  std::atomic<std::uint32_t> state_{kFree};
  std::atomic<Ticket> ticket_{0};
  Request request_;
  Completion completion_;
};

}  // namespace jointd::rt
