// jointd-disarm: stops every drive the daemon's config names, from outside the daemon. The unit
// runs it as ExecStopPost=, so the boards get their disarm frames however jointd ended — SIGKILL,
// a watchdog kill, a crash its own handler could not report — within a few periods of its end,
// before the boards' watchdogs would have to (docs/running.md).
//
//   jointd-disarm --config /etc/jointd/jointd.yaml      disarm frames, three rounds a period apart
//   jointd-disarm --config FILE --print-interface       the CAN interface, or nothing (no CAN)
//
// A config whose backend is not socketcan has nothing to disarm: exit 0. Exit 2 for a config
// that does not load, 1 when the bus cannot be opened or the frames do not go out.
#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/document.hpp>
#include <jointd/socketcan/disarm.hpp>
#include <jointd/socketcan/host_settings.hpp>
#include <jointd/socketcan/transport.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <system_error>

namespace {

// Three rounds: a frame lost to a disturbance on the bus is sent again a period later.
constexpr int kRounds = 3;

int usage() {
  std::fputs("usage: jointd-disarm --config FILE [--print-interface]\n", stderr);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace jointd;
  std::string config;
  bool print_interface = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else if (arg == "--print-interface") {
      print_interface = true;
    } else {
      return usage();
    }
  }
  if (config.empty()) return usage();

  hal::HalConfig hal;
  std::string interface;
  try {
    const auto document = settings::Document::load(config);
    const settings::ConfigSource& section = document->section("hal");
    hal = hal::parse_hal_config(section);
    if (hal.backend == "socketcan")
      interface = socketcan::parse_host_settings(section, true).interface;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jointd-disarm: %s\n", e.what());
    return 2;
  }
  if (print_interface) {
    if (!interface.empty()) std::printf("%s\n", interface.c_str());
    return 0;
  }
  if (interface.empty()) {
    std::printf("jointd-disarm: backend %s drives no CAN bus: nothing to disarm\n",
                hal.backend.c_str());
    return 0;
  }
  try {
    const auto bus = socketcan::open_can_socket(interface, {});
    const timespec period{0, static_cast<long>(hal.period_s * 1e9)};
    std::size_t frames = 0;
    std::size_t sent = 0;
    for (int round = 0; round < kRounds; ++round) {
      if (round > 0) ::nanosleep(&period, nullptr);
      const auto stop = socketcan::disarm_frames(hal, static_cast<std::uint8_t>(round));
      frames += stop.size();
      sent += socketcan::send_now(*bus, stop);
    }
    std::printf("jointd-disarm: %zu of %zu disarm frames sent to %zu boards on %s\n", sent, frames,
                hal.boards, interface.c_str());
    return sent == frames ? 0 : 1;
  } catch (const std::system_error& e) {
    std::fprintf(stderr, "jointd-disarm: cannot open the CAN bus %s: %s\n", interface.c_str(),
                 e.what());
    return 1;
  }
}
