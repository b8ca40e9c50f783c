// Settings of the live view, Foxglove's WebSocket server (docs/live-view.md), from the config's
//
//   daemon:
//     foxglove: {listen: 127.0.0.1:8765, max_clients: 4, queue_messages: 256, urdf: guroo.urdf,
//                parameters: read}
//
// Off unless `listen` is set.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>

#include <jointd/settings/fields.hpp>

namespace jointd::live {

struct FoxgloveSettings {
  std::string listen;  // host:port; empty = no server
  std::size_t max_clients = 4;
  std::size_t queue_messages = 256;
  std::filesystem::path urdf;       // hal.urdf; empty = no robot channels
  std::string parameters = "read";  // off, read or write (checked by daemon/config)

  bool parameters_readable() const noexcept { return parameters != "off"; }
  bool parameters_writable() const noexcept { return parameters == "write"; }

  static constexpr auto fields() {
    using S = FoxgloveSettings;
    return std::tuple{
        settings::text("listen", &S::listen,
                       "address:port of the Foxglove WebSocket server (e.g. 127.0.0.1:8765; "
                       "0.0.0.0 for every interface); empty = no server"),
        settings::number("max_clients", &S::max_clients, 1, 64, "",
                         "Foxglove connections at once; one more is closed with a reason"),
        settings::number("queue_messages", &S::queue_messages, 1, 65536, "messages",
                         "messages waiting for one client; a client that falls further behind "
                         "loses the newest (counted: foxglove.messages_dropped)"),
        settings::text("parameters", &S::parameters,
                       "Foxglove's parameters (JOINT.CONTROLLER.PARAM, e.g. knee.fam.alpha, under "
                       "the control socket's policy): off, not offered; read, a set is refused; "
                       "write, set as an operator would, logged with the client's address"),
    };
  }
};

struct Endpoint {
  std::string address;
  std::uint16_t port = 0;
};

// "address:port" (an IPv6 address in brackets: [::1]:8765) split; nullopt if it is not one.
std::optional<Endpoint> parse_endpoint(std::string_view text);

}  // namespace jointd::live
