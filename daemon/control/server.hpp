// The control socket: a Unix-domain stream socket served by one normal-priority thread with
// Boost.Asio, one JSON-RPC 2.0 message per line (docs/control-socket.md).
//
// - The socket file gets mode 0660 and the configured group; each connecting peer's credentials
//   (SO_PEERCRED, SO_PEERGROUPS) are checked against the allow lists, and a peer that is not
//   allowed gets one error line and is closed. An allowed peer is an operator or read-only
//   (access_of), which the dispatcher enforces per method.
// - Up to max_clients connections at once, of which operator_slots are kept for operators; a
//   connection idle for idle_timeout_s (no request read, nothing written) is told and closed.
// - Each connection's lines are answered in order, one at a time: while a request waits for the
//   RT thread (polled every millisecond) the connection reads no further, and a client that does
//   not read its answers stops being read. A line longer than max_line_bytes is answered with an
//   error and the connection closed. Many connections are served at once, up to max_clients.
// - Subscribed connections receive stream notifications (per-cycle RMS) that other threads hand
//   over with publish(); a subscriber that does not keep up loses notifications, never answers.
//
// Nothing here is on an RT path: the RT thread never waits for this thread, and this thread never
// waits for the RT thread either (it polls).
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "control/control_settings.hpp"
#include "control/dispatcher.hpp"

namespace jointd::control {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  // supplementary
};

// Root, the daemon's own user, a listed user, or a member of a listed group.
bool peer_allowed(const PeerCredentials& peer, const ControlSettings& settings, uid_t own_uid);
// An allowed peer's access: operator for root, the daemon's own user and a member (primary or
// supplementary) of operator_group; read-only for everyone else.
Access access_of(const PeerCredentials& peer, const ControlSettings& settings, uid_t own_uid);
// Who the operators are, for messages: "root, jointd's own user (uid 998) and group robot (gid
// 1001, daemon.control.operator_group)".
std::string operators_description(const ControlSettings& settings, uid_t own_uid);

class ControlServer {
 public:
  // Creates and listens on the socket (and tells `dispatcher` who the operators are): a stale
  // socket file (nobody listening) is replaced, a live one or another kind of file is left alone.
  // Throws std::runtime_error naming the path and why.
  ControlServer(const ControlSettings& settings, Dispatcher& dispatcher);
  // Stops serving and removes the socket file.
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  void start();  // the server's thread
  void stop();   // closes every connection and joins the thread; idempotent

  // Any thread: sends `notification` to every connection subscribed to `stream`.
  void publish(const std::string& stream, const Json& notification);
  // Any thread: connections now, in all, refused.
  Json stats() const;

 private:
  friend class Connection;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointd::control
