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

}  // namespace

int main(int argc, char** argv) {
  using namespace jointd;
  std::string config_path, interface;
  int socket_fd = -1;
  double idle_period = 0.004;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) {
      usage();
      return 2;
    }
    const char* value = argv[++i];
    if (arg == "--config")
      config_path = value;
    else if (arg == "--interface")
      interface = value;
    else if (arg == "--socket-fd")
      socket_fd = std::atoi(value);
    else if (arg == "--idle-period")
      idle_period = std::atof(value);
    else {
      usage();
      return 2;
    }
  }
  if (config_path.empty() || interface.empty() == (socket_fd < 0) || !(idle_period > 0)) {
    usage();
    return 2;
  }
  std::signal(SIGTERM, [](int) { g_stop = true; });
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGPIPE, SIG_IGN);

  try {
    const YAML::Node root = settings::load_yaml_file(config_path);
    const settings::ConfigSource source{root["hal"], config_path};
    const hal::HalConfig hal = hal::parse_hal_config(source);
    const can_board_sim::BoardSettings settings = can_board_sim::parse_board_settings(source);
    if (settings.inner != "mock") {
      settings::ConfigReader(source)["can_sim"]["inner"].fail(
          "this process drives the mock plant only");
    }
    const std::unique_ptr<hal::Backend> plant = hal::make_mock_backend();
    plant->configure(source);
    std::string why_not;
    if (!plant->arm(why_not)) throw std::runtime_error(why_not);
    // The host's own section (a jointd config's, its interface and all, or feet alone).
    const socketcan::HostSettings host = socketcan::parse_host_settings(
        source, settings::ConfigReader(source)["socketcan"]["interface"].defined());
    can_board_sim::BoardSimulator boards(hal, settings, *plant,
                                         can_board_sim::foot_sensor_boards(source, host, *plant));
    const std::unique_ptr<socketcan::Transport> bus =
        socket_fd >= 0 ? socketcan::adopt_frame_socket(socket_fd)
                       : socketcan::open_can_socket(interface, command_ids(hal.boards));
    ::fcntl(STDIN_FILENO, F_SETFL, ::fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);
    std::puts("ready");
    std::fflush(stdout);
    can_board_sim::BoardServer(boards, *bus, idle_period).run(g_stop, STDIN_FILENO);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "can_board_sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
