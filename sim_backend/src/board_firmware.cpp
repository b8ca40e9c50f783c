#include "board_firmware.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace jointd::sim {

namespace {

constexpr double kQuadratureEdges = 4;  // counts per encoder line

}  // namespace

BoardFirmware::BoardFirmware(std::span<const hal::JointInfo> joints, std::size_t boards,
                             const SensorParameters& sensors, const CanParameters& can,
                             double gear_ratio, double period, std::uint64_t seed)
    : joints_(joints.begin(), joints.end()),
      current_resolution_(sensors.current_resolution),
      velocity_filter_(sensors.velocity_filter),
      period_(period),
      loss_probability_(can.frame_loss_probability),
      stale_limit_(static_cast<std::uint64_t>(can.stale_limit_ticks)),
      random_(seed),
      encoder_noise_(sensors.encoder_noise),
      written_(joints.size(), 0.0),
      board_written_(boards, 0),
      applied_(joints.size(), 0.0),
      command_slots_(static_cast<std::size_t>(can.command_latency_ticks) + 1),
      command_values_(command_slots_ * joints.size(), 0.0),
      command_present_(command_slots_ * boards, 0),
      counts_(joints.size(), 0),
      velocity_estimate_(joints.size(), 0.0),
      status_slots_(static_cast<std::size_t>(can.sensor_delay_ticks) + 1),
      status_(status_slots_ * joints.size()),
      view_(joints.size()),
      health_(boards) {
  const double motor_counts_per_rad =
      sensors.encoder_lines * kQuadratureEdges * gear_ratio / (2 * std::numbers::pi);
  for (const hal::JointInfo& joint : joints_) {
    resolution_.push_back(joint.actuator == hal::ActuatorKind::kDcMotor ? 1.0 / motor_counts_per_rad
                                                                        : sensors.servo_resolution);
  }
  for (hal::BoardHealth& board : health_) board.online = true;
}

void BoardFirmware::start(std::span<const double> positions, std::span<const double> currents) {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    counts_[j] = static_cast<std::int64_t>(std::floor(positions[j] / resolution_[j]));
    velocity_estimate_[j] = 0;
  }
  measure(positions, currents, view_);
  for (std::size_t slot = 0; slot < status_slots_; ++slot) {
    std::copy(view_.begin(), view_.end(),
              status_.begin() + static_cast<std::ptrdiff_t>(slot * joints_.size()));
  }
  for (std::size_t j = 0; j < joints_.size(); ++j) applied_[j] = view_[j].position;
}

void BoardFirmware::arm() noexcept {
  armed_ = true;
  std::fill(command_present_.begin(), command_present_.end(), 0);
  std::fill(board_written_.begin(), board_written_.end(), 0);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const bool servo = joints_[j].actuator == hal::ActuatorKind::kServo;
    applied_[j] = servo ? static_cast<double>(counts_[j]) * resolution_[j] : 0.0;
  }
  for (hal::BoardHealth& board : health_) board.armed = true;
}

void BoardFirmware::disarm() noexcept {
  armed_ = false;
  for (hal::BoardHealth& board : health_) board.armed = false;
}

void BoardFirmware::fault(std::uint32_t bits) noexcept {
  for (hal::BoardHealth& board : health_) board.fault_bits |= bits;
}

void BoardFirmware::write(std::span<const double> commands) noexcept {
  const std::size_t count = std::min(commands.size(), joints_.size());
  for (std::size_t j = 0; j < count; ++j) {
    const hal::JointInfo& joint = joints_[j];
    double command = std::clamp(commands[j], -joint.command_limit, joint.command_limit);
    if (joint.actuator == hal::ActuatorKind::kServo) {
      command = std::clamp(command, joint.position_min, joint.position_max);
    }
    written_[j] = command;
    board_written_[joint.board] = 1;
  }
}

void BoardFirmware::read(hal::StateFrame& out) const noexcept {
  const std::size_t joints = std::min(out.joints.size(), view_.size());
  std::copy_n(view_.begin(), joints, out.joints.begin());
  const std::size_t boards = std::min(out.boards.size(), health_.size());
  std::copy_n(health_.begin(), boards, out.boards.begin());
}

bool BoardFirmware::lost() noexcept {
  if (loss_probability_ <= 0) return false;
  const double uniform = static_cast<double>(random_() >> 11) * 0x1.0p-53;
  return uniform < loss_probability_;
}

void BoardFirmware::transmit() noexcept {
  const std::size_t boards = health_.size();
  char* present = &command_present_[command_next_ * boards];
  double* values = &command_values_[command_next_ * joints_.size()];
  for (std::size_t b = 0; b < boards; ++b) {
    present[b] = 0;
    if (!armed_ || !board_written_[b]) continue;  // nothing sent: the board holds
    if (lost()) {
      ++health_[b].frames_lost;
      continue;
    }
    present[b] = 1;
  }
  std::copy(written_.begin(), written_.end(), values);
  std::fill(board_written_.begin(), board_written_.end(), 0);

  // The oldest slot holds the frames sent command_latency_ticks periods ago.
  command_next_ = (command_next_ + 1) % command_slots_;
  const char* due_present = &command_present_[command_next_ * boards];
  const double* due = &command_values_[command_next_ * joints_.size()];
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (due_present[joints_[j].board]) applied_[j] = due[j];
  }
}

void BoardFirmware::measure(std::span<const double> positions, std::span<const double> currents,
                            std::span<hal::JointState> into) noexcept {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const auto counts = static_cast<std::int64_t>(std::floor(positions[j] / resolution_[j]));
    const double difference = static_cast<double>(counts - counts_[j]) * resolution_[j] / period_;
    counts_[j] = counts;
    velocity_estimate_[j] += velocity_filter_ * (difference - velocity_estimate_[j]);
    into[j].position = static_cast<double>(counts) * resolution_[j];
    // No draw at σ = 0, so a noise-free run keeps its frame-loss sequence and readings exactly.
    if (encoder_noise_ > 0 && joints_[j].actuator == hal::ActuatorKind::kDcMotor) {
      into[j].position += encoder_noise_ * unit_normal_(random_);
    }
    into[j].velocity = velocity_estimate_[j];
    into[j].current = std::round(currents[j] / current_resolution_) * current_resolution_;
    into[j].valid = true;
  }
}

void BoardFirmware::sample(std::span<const double> positions,
                           std::span<const double> currents) noexcept {
  const std::span<hal::JointState> slot(&status_[status_next_ * joints_.size()], joints_.size());
  measure(positions, currents, slot);
  // The oldest slot is the sample taken sensor_delay_ticks periods ago: it arrives now.
  status_next_ = (status_next_ + 1) % status_slots_;
  const hal::JointState* arriving = &status_[status_next_ * joints_.size()];
  for (std::size_t b = 0; b < health_.size(); ++b) {
    hal::BoardHealth& board = health_[b];
    const bool arrived = !lost();
    if (arrived) {
      board.stale_ticks = 0;
    } else {
      ++board.stale_ticks;
      ++board.frames_lost;
    }
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      if (joints_[j].board != b) continue;
      if (arrived) view_[j] = arriving[j];
      view_[j].valid = board.fault_bits == 0 && board.stale_ticks <= stale_limit_;
    }
  }
}

}  // namespace jointd::sim
