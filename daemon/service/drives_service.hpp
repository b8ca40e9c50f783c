// What moves the robot, over the control socket: drives.arm and drives.disarm (the loop's tick
// asks the HAL, core/control_loop.hpp), motion.list, motion.start [name] and motion.stop. A run
// that waits for an operator (motion.start: on_request, or a start after an unclean stop) comes up
// with the drives disarmed and the motion waiting: drives.arm, then motion.start.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "control/dispatcher.hpp"
#include "core/control_loop.hpp"

namespace jointd::service {

// "disarmed", "arming", "armed", "safe", "latched": as stats and the methods show the drives.
std::string_view drives_name(hal::Drives drives) noexcept;

class DrivesService {
 public:
  explicit DrivesService(core::ControlLoop& loop) : loop_(loop) {}

  void add_methods(control::Dispatcher& dispatcher);

 private:
  // Answered once the ticks after the request have told how the drives are: armed, or disarmed
  // with the motion waiting; an error when arming gave up or is still under way after kRtTimeout.
  control::Reply drives_request(bool arm);
  control::Json motion_request(bool run, std::size_t motion);
  control::Json motion_start(const std::optional<std::string>& name);
  control::Json motion_list() const;

  core::ControlLoop& loop_;
};

}  // namespace jointd::service
