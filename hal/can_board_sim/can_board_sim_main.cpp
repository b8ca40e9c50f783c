// can_board_sim: GuRoo's motor boards as a process, for a real or virtual CAN bus (vcan0 in the
// qemu test, a bench) or one end of a frame socketpair. The plant is the `mock` backend.
//
//   can_board_sim --config boards.yaml (--interface vcan0 | --socket-fd 3) [--idle-period 0.004]
//
// The config is a jointd config whose `hal` section has the joints, `can_sim` (inner: mock) and
// `mock`; with foot sensor boards, `socketcan.feet` as the host declares them and the mock's feet
// of their names (`mock.feet`), whose forces they send. Fault lines on standard input
// (board_server.hpp), "quit" or its end stop it. It prints "ready" on standard output once the bus
// is open.
#include <yaml-cpp/yaml.h>
#include <jointd/can_board_sim/board_server.hpp>
#include <jointd/hal/joint_map.hpp>
#include <jointd/hal/mock_backend.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/yaml_file.hpp>
#include <jointd/socketcan/transport.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

namespace {

std::atomic<bool> g_stop{false};

void usage() {
  std::fputs(
      "usage: can_board_sim --config FILE (--interface IFACE | --socket-fd N) "
      "[--idle-period SECONDS]\n",
      stderr);
}

std::vector<canid_t> command_ids(std::size_t boards) {
  std::vector<canid_t> ids;
  for (std::size_t b = 0; b < boards; ++b) {
    for (std::uint8_t page = 0; page < jointd::can::kMaxPages; ++page) {
      ids.push_back(jointd::can::message_id(jointd::can::MessageKind::kCommand,
                                            static_cast<std::uint8_t>(b), page));
    }
  }
  return ids;
}

struct Options {
  std::string config_path;
  std::string interface;
  int socket_fd = -1;
  double idle_period = 0.004;
};

// The command line; nothing, after the usage, when it is not one.
std::optional<Options> parse_options(int argc, char** argv) {
  Options options;
  bool known = argc % 2 == 1;  // options in pairs
  for (int i = 1; known && i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    const char* value = argv[i + 1];
    if (arg == "--config") {
      options.config_path = value;
    } else if (arg == "--interface") {
      options.interface = value;
    } else if (arg == "--socket-fd") {
      options.socket_fd = std::atoi(value);
    } else if (arg == "--idle-period") {
      options.idle_period = std::atof(value);
    } else {
      known = false;
    }
  }
  if (!known || options.config_path.empty() ||
      options.interface.empty() == (options.socket_fd < 0) || !(options.idle_period > 0)) {
    usage();
    return std::nullopt;
  }
  return options;
}

// The boards over the bus until a stop: throws on a config or bus it cannot use.
void serve(const Options& options) {
  using namespace jointd;
  const YAML::Node root = settings::load_yaml_file(options.config_path);
  const settings::ConfigSource source{root["hal"], options.config_path};
  const hal::HalConfig hal = hal::parse_hal_config(source);
  const can_board_sim::BoardSettings settings = can_board_sim::parse_board_settings(source);
  if (settings.inner != "mock") {
    settings::ConfigReader(source)["can_sim"]["inner"].fail(
        "this process drives the mock plant only");
  }
  const std::unique_ptr<hal::Backend> plant = hal::make_mock_backend();
  plant->configure(source);
  std::string why_not;
  if (!jointd::hal::arm_now(*plant, why_not)) throw std::runtime_error(why_not);
  // The host's own section (a jointd config's, its interface and all, or feet alone).
  const socketcan::HostSettings host = socketcan::parse_host_settings(
      source, settings::ConfigReader(source)["socketcan"]["interface"].defined());
  can_board_sim::BoardSimulator boards(hal, settings, *plant,
                                       can_board_sim::foot_sensor_boards(source, host, *plant));
  const std::unique_ptr<socketcan::Transport> bus =
      options.socket_fd >= 0
          ? socketcan::adopt_frame_socket(options.socket_fd)
          : socketcan::open_can_socket(options.interface, command_ids(hal.boards));
  ::fcntl(STDIN_FILENO, F_SETFL, ::fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);
  std::puts("ready");
  std::fflush(stdout);
  can_board_sim::BoardServer(boards, *bus, options.idle_period).run(g_stop, STDIN_FILENO);
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Options> options = parse_options(argc, argv);
  if (!options) return 2;
  std::signal(SIGTERM, [](int) { g_stop = true; });
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGPIPE, SIG_IGN);
  try {
    serve(*options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "can_board_sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
