// Settings of the runtime control socket (docs/control-socket.md), from the config's
//
//   daemon:
//     control: {socket: /run/jointd/control.sock, group: jointd, allow_uids: [1000, alice],
//               allow_gids: [jointd], operator_group: robot, max_line_bytes: 65536,
//               max_clients: 32, operator_slots: 2, idle_timeout_s: 300}
//
// socket defaults to control.sock in $RUNTIME_DIRECTORY (systemd's RuntimeDirectory=), else there
// is none. A peer may use the socket when it is root, the daemon's own user, in allow_uids, or has
// a group (primary or supplementary) in allow_gids, which defaults to the socket file's group.
// Of those, root, the daemon's own user and the members of operator_group are operators (they may
// change things); everyone else may only read.
// The accounts (group, allow_uids, allow_gids, operator_group) are names or numbers the config
// resolves by hand; the rest is declared here (settings/fields.hpp).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <tuple>
#include <vector>

#include <jointd/settings/fields.hpp>

namespace jointd::control {

struct ControlSettings {
  std::filesystem::path socket;  // empty = no control socket
  gid_t group = 0;               // of the socket file, which has mode 0660
  std::vector<uid_t> allow_uids;
  std::vector<gid_t> allow_gids;
  std::optional<gid_t> operator_group;  // none: root and the daemon's own user only
  std::size_t max_line_bytes = 65536;
  std::size_t max_clients = 32;
  std::size_t operator_slots = 2;
  double idle_timeout_s = 300;

  static constexpr auto fields() {
    using S = ControlSettings;
    return std::tuple{
        settings::text("socket", &S::socket,
                       "the control socket; default $RUNTIME_DIRECTORY/control.sock, else none"),
        settings::number("max_line_bytes", &S::max_line_bytes, 1024, 64 << 20, "bytes",
                         "a longer request line is answered with an error and closed"),
        settings::number("max_clients", &S::max_clients, 1, 1024, "",
                         "connections at once; one more is answered with an error and closed"),
        settings::number("operator_slots", &S::operator_slots, 0, 1023, "",
                         "of max_clients, kept for operators: read-only peers together hold at "
                         "most max_clients - operator_slots (less than max_clients)"),
        settings::number("idle_timeout_s", &S::idle_timeout_s, 0, 86400, "s",
                         "a connection that sends no request and takes no answer or "
                         "notification for this long is told and closed; 0 = never"),
    };
  }
};

}  // namespace jointd::control
