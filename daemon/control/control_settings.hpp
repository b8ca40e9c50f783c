// Settings of the runtime control socket (docs/control-socket.md), from the config's
//
//   daemon:
//     control: {socket: /run/jointd/control.sock, group: jointd, allow_uids: [1000, alice],
//               allow_gids: [jointd], max_line_bytes: 65536, max_clients: 32}
//
// socket defaults to control.sock in $RUNTIME_DIRECTORY (systemd's RuntimeDirectory=), else there
// is none. A peer may use the socket when it is root, the daemon's own user, in allow_uids, or has
// a group (primary or supplementary) in allow_gids, which defaults to the socket file's group.
// The accounts (group, allow_uids, allow_gids) are names or numbers the config resolves by hand;
// the rest is declared here (settings/fields.hpp).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <tuple>
#include <vector>

#include <jointd/settings/fields.hpp>

namespace jointd::control {

struct ControlSettings {
  std::filesystem::path socket;  // empty = no control socket
  gid_t group = 0;               // of the socket file, which has mode 0660
  std::vector<uid_t> allow_uids;
  std::vector<gid_t> allow_gids;
  std::size_t max_line_bytes = 65536;
  std::size_t max_clients = 32;

  static constexpr auto fields() {
    using S = ControlSettings;
    return std::tuple{
        settings::text("socket", &S::socket,
                       "the control socket; default $RUNTIME_DIRECTORY/control.sock, else none"),
        settings::number("max_line_bytes", &S::max_line_bytes, 1024, 64 << 20, "bytes",
                         "a longer request line is answered with an error and closed"),
        settings::number("max_clients", &S::max_clients, 1, 1024, "",
                         "connections at once; one more is answered with an error and closed"),
    };
  }
};

}  // namespace jointd::control
