// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility> (GCC 12, C++20).
#include <utility>

#include "control/server.hpp"

#include "control/request_poller.hpp"

#include <jointd/rt/syscall_filter.hpp>

#include <fmt/format.h>
#include <grp.h>
#include <pwd.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>
#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

namespace jointd::control {

namespace asio = boost::asio;
using Socket = asio::local::stream_protocol::socket;

namespace {

// A connection stops being read while this much of its output is unsent, and drops stream
// notifications beyond the second bound; answers are never dropped.
constexpr std::size_t kReadPauseBytes = 256 * 1024;
constexpr std::size_t kEventDropBytes = 1024 * 1024;
// An idle connection told it is closed gets this long to take the message.
constexpr auto kIdleGrace = std::chrono::seconds(1);

// The groups of `uid`'s account (its primary `gid` among them), for a kernel without
// SO_PEERGROUPS; empty when the account is unknown.
std::vector<gid_t> account_groups(uid_t uid, gid_t gid) {
  struct passwd entry {};
  struct passwd* found = nullptr;
  std::array<char, 4096> buffer{};
  if (::getpwuid_r(uid, &entry, buffer.data(), buffer.size(), &found) != 0 || found == nullptr) {
    return {};
  }
  std::vector<gid_t> groups(64);
  for (int attempt = 0; attempt < 2; ++attempt) {
    int count = static_cast<int>(groups.size());
    if (::getgrouplist(found->pw_name, gid, groups.data(), &count) >= 0) {
      groups.resize(static_cast<std::size_t>(count));
      return groups;
    }
    groups.resize(static_cast<std::size_t>(count));
  }
  return {};
}

std::optional<PeerCredentials> credentials_of(int fd) {
  ucred cred{};
  socklen_t length = sizeof cred;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &length) != 0) return std::nullopt;
  PeerCredentials peer{cred.pid, cred.uid, cred.gid, {}};
  std::vector<gid_t> groups(64);
  for (int attempt = 0; attempt < 2; ++attempt) {
    socklen_t bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) == 0) {
      groups.resize(bytes / sizeof(gid_t));
      peer.groups = std::move(groups);
      break;
    }
    if (errno != ERANGE) {
      // A kernel before 4.13: the account's groups instead of the process's.
      peer.groups = account_groups(cred.uid, cred.gid);
      break;
    }
    groups.resize(bytes / sizeof(gid_t) + 1);
  }
  return peer;
}

std::string error_line(int code, const std::string& message) {
  return serialize(error_message(nullptr, RpcError(code, message))) + "\n";
}

}  // namespace

bool peer_allowed(const PeerCredentials& peer, const ControlSettings& settings, uid_t own_uid) {
  const auto listed = [](const auto& list, auto id) {
    return std::find(list.begin(), list.end(), id) != list.end();
  };
  if (peer.uid == 0 || peer.uid == own_uid || listed(settings.allow_uids, peer.uid)) return true;
  if (listed(settings.allow_gids, peer.gid)) return true;
  return std::any_of(peer.groups.begin(), peer.groups.end(),
                     [&](gid_t g) { return listed(settings.allow_gids, g); });
}

Access access_of(const PeerCredentials& peer, const ControlSettings& settings, uid_t own_uid) {
  if (peer.uid == 0 || peer.uid == own_uid) return Access::kOperator;
  if (!settings.operator_group) return Access::kReadOnly;
  const gid_t group = *settings.operator_group;
  const bool member = peer.gid == group ||
                      std::find(peer.groups.begin(), peer.groups.end(), group) != peer.groups.end();
  return member ? Access::kOperator : Access::kReadOnly;
}

std::string operators_description(const ControlSettings& settings, uid_t own_uid) {
  const std::string users = fmt::format("root, jointd's own user (uid {})", own_uid);
  if (!settings.operator_group) {
    return users + " only: daemon.control.operator_group is not set";
  }
  struct group entry {};
  struct group* found = nullptr;
  std::array<char, 4096> buffer{};
  const gid_t gid = *settings.operator_group;
  const bool named =
      ::getgrgid_r(gid, &entry, buffer.data(), buffer.size(), &found) == 0 && found != nullptr;
  return fmt::format("{} and the members of group {}(gid {}, daemon.control.operator_group)", users,
                     named ? std::string(found->gr_name) + " " : std::string(), gid);
}

class Connection;

struct ControlServer::Impl {
  Impl(const ControlSettings& s, Dispatcher& d) : settings(s), dispatcher(d) {}

  void accept();
  void close_all();

  ControlSettings settings;
  Dispatcher& dispatcher;
  asio::io_context io;
  asio::local::stream_protocol::acceptor acceptor{io};
  std::set<std::shared_ptr<Connection>> connections;  // server thread only
  std::size_t serving = 0;                            // of them, admitted (not being refused)
  std::size_t serving_read_only = 0;                  // of those, read-only
  std::thread thread;
  bool listening = false;
  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> refused{0};
  std::atomic<std::uint64_t> open{0};
};

class Connection final : public Session, public std::enable_shared_from_this<Connection> {
 public:
  Connection(ControlServer::Impl& server, Socket socket, Peer peer)
      : server_(server),
        socket_(std::move(socket)),
        poller_(server.io.get_executor()),
        idle_timer_(server.io),
        peer_(peer) {}

  void start() {
    serving_ = true;
    ++server_.serving;
    if (peer_.access == Access::kReadOnly) ++server_.serving_read_only;
    active();
    watch_idle();
    read_more();
  }

  const Peer& peer() const override { return peer_; }

  // Sends one error line and closes: the peer was not allowed in.
  void refuse(const std::string& line) {
    close_when_flushed_ = true;
    send(line, false);
  }

  void subscribe(std::string_view stream, bool on) override {
    if (stream == "cycles") subscribed_cycles_ = on;
  }
  bool subscribed(const std::string& stream) const {
    return stream == "cycles" && subscribed_cycles_;
  }

  void send_event(const std::string& line) { send(line, true); }

  void close() {
    if (closed_) return;
    closed_ = true;
    poller_.cancel();
    idle_timer_.cancel();
    if (pending_) pending_->abandon();
    if (serving_) {
      --server_.serving;
      if (peer_.access == Access::kReadOnly) --server_.serving_read_only;
    }
    boost::system::error_code ignored;
    socket_.shutdown(Socket::shutdown_both, ignored);
    socket_.close(ignored);
    server_.open.fetch_sub(1, std::memory_order_relaxed);
    server_.connections.erase(shared_from_this());
  }

 private:
  void read_more() {
    if (closed_ || reading_ || end_of_input_ || close_when_flushed_) return;
    if (pending_ || outbox_bytes_ > kReadPauseBytes) return;  // resumed when they clear
    reading_ = true;
    socket_.async_read_some(
        asio::buffer(read_buffer_),
        [self = shared_from_this()](const boost::system::error_code& error, std::size_t bytes) {
          self->on_read(error, bytes);
        });
  }

  void on_read(const boost::system::error_code& error, std::size_t bytes) {
    reading_ = false;
    if (closed_) return;
    if (error) {
      if (error != asio::error::eof) {
        close();
        return;
      }
      end_of_input_ = true;  // answer what came before the hang-up, then close
    } else {
      inbox_.append(read_buffer_.data(), bytes);
    }
    process_lines();
    read_more();
    finish_if_done();
  }

  // Answers complete lines in order until one has to wait for the RT thread.
  void process_lines() {
    const std::size_t limit = server_.settings.max_line_bytes;
    while (!pending_ && !closed_ && !close_when_flushed_) {
      const std::size_t newline = inbox_.find('\n', scanned_);
      std::string line;
      if (newline == std::string::npos) {
        scanned_ = inbox_.size();
        if (inbox_.size() > limit) {
          refuse_overlong();
          return;
        }
        if (!end_of_input_ || inbox_.empty()) return;
        line = std::move(inbox_);  // a last line without its '\n'
        inbox_.clear();
      } else {
        if (newline > limit) {
          refuse_overlong();
          return;
        }
        line = inbox_.substr(0, newline);
        inbox_.erase(0, newline + 1);
      }
      scanned_ = 0;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      active();
      Exchange exchange = server_.dispatcher.handle(line, *this);
      if (exchange.poll()) {
        respond(exchange);
      } else {
        pending_.emplace(std::move(exchange));
        // Held weakly: the connection is the server's until close(), which drops the poll.
        poller_.add([weak = weak_from_this()] {
          const auto self = weak.lock();
          return !self || self->answer_pending();
        });
      }
    }
  }

  void refuse_overlong() {
    inbox_.clear();
    scanned_ = 0;
    refuse(error_line(kInvalidRequest, fmt::format("request line longer than {} bytes; closing",
                                                   server_.settings.max_line_bytes)));
  }

  // The request waiting for the RT thread, polled: once answered, the lines after it.
  bool answer_pending() {
    if (closed_ || !pending_) return true;
    if (!pending_->poll()) return false;
    respond(*pending_);
    pending_.reset();
    process_lines();
    read_more();
    finish_if_done();
    return true;
  }

  void respond(const Exchange& exchange) {
    std::string line = exchange.response();
    if (line.empty()) return;  // notifications only
    line += '\n';
    send(std::move(line), false);
  }

  void send(std::string line, bool droppable) {
    if (closed_) return;
    if (droppable && outbox_bytes_ > kEventDropBytes) return;
    outbox_bytes_ += line.size();
    outbox_.push_back(std::move(line));
    if (!writing_) write_next();
  }

  void write_next() {
    writing_ = true;
    asio::async_write(
        socket_, asio::buffer(outbox_.front()),
        [self = shared_from_this()](const boost::system::error_code& error, std::size_t) {
          self->writing_ = false;
          if (self->closed_) return;
          self->outbox_bytes_ -= self->outbox_.front().size();
          self->outbox_.pop_front();
          if (error) {
            self->close();
            return;
          }
          self->active();
          if (!self->outbox_.empty()) {
            self->write_next();
            return;
          }
          self->read_more();
          self->finish_if_done();
        });
  }

  void active() { last_active_ = std::chrono::steady_clock::now(); }

  // Closes the connection once nothing came from it and nothing could be written to it for
  // idle_timeout_s: idle connections must not keep others (the operator) out. A subscriber that
  // reads its notifications stays; one waiting for the RT thread is not idle.
  void watch_idle() {
    const double timeout_s = server_.settings.idle_timeout_s;
    if (timeout_s <= 0) return;
    const auto timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(timeout_s));
    idle_timer_.expires_at(closing_idle_ ? std::chrono::steady_clock::now() + kIdleGrace
                                         : last_active_ + timeout);
    idle_timer_.async_wait(
        [self = shared_from_this(), timeout, timeout_s](const boost::system::error_code& error) {
          if (error || self->closed_) return;
          if (self->closing_idle_) {
            self->close();  // it did not take the message in time either
            return;
          }
          if (self->pending_ || std::chrono::steady_clock::now() < self->last_active_ + timeout) {
            if (self->pending_) self->active();
            self->watch_idle();
            return;
          }
          spdlog::info("control socket: closing the connection of uid {} pid {}: idle for {} s",
                       self->peer_.uid, self->peer_.pid, timeout_s);
          self->closing_idle_ = true;
          self->refuse(error_line(
              kUnavailable,
              fmt::format("idle for {} s (daemon.control.idle_timeout_s); closing", timeout_s)));
          self->watch_idle();
        });
  }

  // Closes once a refused or hung-up connection has nothing left to say.
  void finish_if_done() {
    if (closed_ || writing_ || !outbox_.empty() || pending_) return;
    if (close_when_flushed_) {
      close();
      return;
    }
    if (end_of_input_ && inbox_.empty()) close();
  }

  ControlServer::Impl& server_;
  Socket socket_;
  RequestPoller poller_;  // pending_, until it answers
  asio::steady_timer idle_timer_;
  Peer peer_;
  std::chrono::steady_clock::time_point last_active_;
  std::array<char, 16384> read_buffer_{};
  std::string inbox_;
  std::size_t scanned_ = 0;  // inbox_ holds no '\n' before this
  std::optional<Exchange> pending_;
  std::deque<std::string> outbox_;
  std::size_t outbox_bytes_ = 0;
  bool reading_ = false;
  bool writing_ = false;
  bool end_of_input_ = false;
  bool close_when_flushed_ = false;
  bool closed_ = false;
  bool serving_ = false;  // admitted: counted in server_.serving
  bool closing_idle_ = false;
  bool subscribed_cycles_ = false;
};

void ControlServer::Impl::accept() {
  acceptor.async_accept([this](const boost::system::error_code& error, Socket socket) {
    if (error) {
      if (error == asio::error::operation_aborted) return;  // stopping
      spdlog::warn("control socket: accept failed: {}", error.message());
      accept();
      return;
    }
    accepted.fetch_add(1, std::memory_order_relaxed);
    open.fetch_add(1, std::memory_order_relaxed);
    const std::optional<PeerCredentials> peer = credentials_of(socket.native_handle());
    const uid_t own_uid = ::geteuid();
    const Access access = peer ? access_of(*peer, settings, own_uid) : Access::kReadOnly;
    auto connection = std::make_shared<Connection>(
        *this, std::move(socket),
        Peer{peer ? peer->pid : 0, peer ? peer->uid : static_cast<uid_t>(-1), access, {}});
    connections.insert(connection);
    // Read-only peers together may not take the slots kept for operators.
    const bool full =
        serving >= settings.max_clients ||
        (access == Access::kReadOnly &&
         serving_read_only + std::min(settings.operator_slots, settings.max_clients) >=
             settings.max_clients);
    if (!peer || !peer_allowed(*peer, settings, own_uid)) {
      refused.fetch_add(1, std::memory_order_relaxed);
      const std::string who =
          peer ? fmt::format("uid {} (gid {}, pid {})", peer->uid, peer->gid, peer->pid)
               : std::string("a peer without credentials");
      spdlog::warn("control socket: refused {}: not in daemon.control.allow_uids/allow_gids", who);
      connection->refuse(error_line(
          kNotPermitted, fmt::format("{} may not use this socket (daemon.control.allow_uids, "
                                     "allow_gids)",
                                     who)));
    } else if (full) {
      refused.fetch_add(1, std::memory_order_relaxed);
      connection->refuse(error_line(
          kUnavailable, fmt::format("too many clients ({} at once, {} of them kept for operators); "
                                    "try again later",
                                    settings.max_clients, settings.operator_slots)));
    } else {
      connection->start();
    }
    accept();
  });
}

void ControlServer::Impl::close_all() {
  boost::system::error_code ignored;
  acceptor.close(ignored);
  // close() erases from the set: iterate over a copy.
  const auto all = connections;
  for (const auto& connection : all) connection->close();
}

namespace {

// A socket file nobody listens on is left over from a daemon that died: replace it. A live one,
// or a file of another kind, is not ours to remove.
void clear_stale_socket(asio::io_context& io, const std::filesystem::path& path) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) return;
  if (!S_ISSOCK(info.st_mode)) {
    throw std::runtime_error(path.string() + " exists and is not a socket; not replacing it");
  }
  Socket probe(io);
  boost::system::error_code error;
  probe.connect(asio::local::stream_protocol::endpoint(path.string()), error);
  if (!error) throw std::runtime_error("another process is listening on " + path.string());
  if (::unlink(path.c_str()) != 0) {
    throw std::runtime_error("cannot remove the stale socket " + path.string() + ": " +
                             std::strerror(errno));
  }
}

}  // namespace

ControlServer::ControlServer(const ControlSettings& settings, Dispatcher& dispatcher)
    : impl_(std::make_unique<Impl>(settings, dispatcher)) {
  dispatcher.set_operators(operators_description(settings, ::geteuid()));
  const std::filesystem::path& path = settings.socket;
  if (path.string().size() >= sizeof(sockaddr_un::sun_path)) {
    throw std::runtime_error(fmt::format("control socket path {} is longer than {} bytes",
                                         path.string(), sizeof(sockaddr_un::sun_path) - 1));
  }
  clear_stale_socket(impl_->io, path);
  const auto fail = [&path](const std::string& what, const boost::system::error_code& error) {
    throw std::runtime_error(
        fmt::format("control socket {}: {}: {}", path.string(), what, error.message()));
  };
  boost::system::error_code error;
  asio::local::stream_protocol::acceptor& acceptor = impl_->acceptor;
  acceptor.open(asio::local::stream_protocol(), error);
  if (error) fail("socket", error);
  acceptor.bind(asio::local::stream_protocol::endpoint(path.string()), error);
  if (error) fail("bind", error);
  // Before listen(): nobody can connect while the mode and group are not yet in place.
  const auto fail_errno = [&path](const std::string& what) {
    throw std::runtime_error(
        fmt::format("control socket {}: {}: {}", path.string(), what, rt::describe_errno(errno)));
  };
  if (::chmod(path.c_str(), 0660) != 0) fail_errno("chmod 0660");
  // The file has the daemon's own group already (the default, daemon.control.group): no chown,
  // which the unit's system call filter refuses (@chown is in @privileged).
  struct stat bound {};
  if (::stat(path.c_str(), &bound) != 0) fail_errno("stat");
  if (bound.st_gid != settings.group &&
      ::chown(path.c_str(), static_cast<uid_t>(-1), settings.group) != 0) {
    fail_errno(fmt::format("chown to group {}", settings.group));
  }
  acceptor.listen(asio::socket_base::max_listen_connections, error);
  if (error) fail("listen", error);
  impl_->listening = true;
}

ControlServer::~ControlServer() {
  stop();
  if (impl_->listening) ::unlink(impl_->settings.socket.c_str());
}

void ControlServer::start() {
  impl_->accept();
  impl_->thread = std::thread([impl = impl_.get()] {
    for (;;) {
      try {
        impl->io.run();
        return;
      } catch (const std::exception& e) {
        // A handler's failure costs that request, not the server.
        spdlog::error("control socket: {}", e.what());
      }
    }
  });
}

void ControlServer::stop() {
  if (!impl_->thread.joinable()) return;
  asio::post(impl_->io, [impl = impl_.get()] { impl->close_all(); });
  impl_->thread.join();
}

void ControlServer::publish(const std::string& stream, const Json& notification) {
  std::string line = serialize(notification) + "\n";
  asio::post(impl_->io, [impl = impl_.get(), stream, line = std::move(line)] {
    for (const auto& connection : impl->connections) {
      if (connection->subscribed(stream)) connection->send_event(line);
    }
  });
}

Json ControlServer::stats() const {
  return Json{{"clients", impl_->open.load(std::memory_order_relaxed)},
              {"connections", impl_->accepted.load(std::memory_order_relaxed)},
              {"refused", impl_->refused.load(std::memory_order_relaxed)}};
}

}  // namespace jointd::control
