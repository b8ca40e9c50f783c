#include <jointd/settings/config_reader.hpp>
#include <jointd/socketcan/can_host.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>

namespace jointd::socketcan {

namespace {

constexpr std::uint32_t kBusWide = kHostBusOff | kHostNetworkDown;

double seconds_between(const timespec& from, const timespec& to) noexcept {
  return static_cast<double>(to.tv_sec - from.tv_sec) +
         static_cast<double>(to.tv_nsec - from.tv_nsec) * 1e-9;
}

}  // namespace

HostSettings parse_host_settings(const settings::ConfigSource& source, bool with_interface) {
  const settings::ConfigReader section = settings::ConfigReader(source)["socketcan"];
  const double period = settings::ConfigReader(source)["period_s"].number(1e-4, 1.0);
  HostSettings s;
  if (with_interface) {
    section.allow_only({"interface", "reply_timeout_s", "stale_limit_ticks", "velocity_filter",
                        "diagnostics_every_ticks", "resync_ticks", "auto_rearm", "arm_timeout_s"});
    s.interface = section["interface"].text();
    if (s.interface.empty()) section["interface"].fail("expected a CAN interface name, found ''");
  } else if (section.defined()) {
    section.allow_only({"reply_timeout_s", "stale_limit_ticks", "velocity_filter",
                        "diagnostics_every_ticks", "resync_ticks", "auto_rearm", "arm_timeout_s"});
  }
  // Beyond the period the loop overruns: only for emulators and slow test machines.
  s.reply_timeout_s =
      section["reply_timeout_s"].number_or(std::min(s.reply_timeout_s, period), 1e-5, 1.0);
  s.stale_limit_ticks =
      static_cast<std::uint32_t>(section["stale_limit_ticks"].integer_or(1, 1, 1000));
  s.velocity_filter = section["velocity_filter"].number_or(0.5, 0.0, 1.0);
  if (s.velocity_filter <= 0) section["velocity_filter"].fail("expected a filter gain above 0");
  s.diagnostics_every_ticks =
      static_cast<std::uint32_t>(section["diagnostics_every_ticks"].integer_or(4, 1, 1000));
  s.resync_ticks = static_cast<std::uint32_t>(section["resync_ticks"].integer_or(3, 1, 1000));
  s.auto_rearm = section["auto_rearm"].boolean_or(true);
  s.arm_timeout_s = section["arm_timeout_s"].number_or(0.5, period, 60.0);
  return s;
}

std::string describe_fault_bits(std::uint32_t bits) {
  static constexpr std::pair<std::uint32_t, const char*> kNames[] = {
      {can::kFaultWatchdog, "watchdog: commands stopped"},
      {can::kFaultSequenceFrozen, "command sequence frozen"},
      {can::kFaultOverCurrent, "over-current"},
      {can::kFaultOverTemperature, "over-temperature"},
      {can::kFaultUnderVoltage, "supply under-voltage"},
      {can::kFaultEncoder, "encoder"},
      {can::kFaultProtocol, "command of another protocol version"},
      {can::kFaultInternal, "internal"},
      {kHostLost, "no reply within the deadline"},
      {kHostBoardFault, "board reports a latched fault"},
      {kHostProtocolMismatch, "heartbeat of another protocol version or board kind"},
      {kHostUnexpectedDisarm, "disarmed itself while commanded armed"},
      {kHostBusOff, "bus-off"},
      {kHostNetworkDown, "CAN interface down"},
      {kHostHeldSafe, "held safe for a fault elsewhere"},
      {kHostErrorPassive, "bus error-passive"},
  };
  std::string text;
  for (const auto& [bit, name] : kNames) {
    if (!(bits & bit)) continue;
    if (!text.empty()) text += ", ";
    text += name;
  }
  return text.empty() ? "none" : text;
}

std::string describe(const HostEvent& event) {
  const std::string who = event.board < 0 ? "bus" : "board " + std::to_string(event.board);
  const std::string at = " (exchange " + std::to_string(event.exchange) + ")";
  switch (event.kind) {
    case HostEvent::Kind::kSafeState:
      return "every joint to the safe state: " + who + ": " + describe_fault_bits(event.bits) + at;
    case HostEvent::Kind::kBoardFaults:
      return who + " latched faults: " + describe_fault_bits(event.bits) + at;
    case HostEvent::Kind::kRecovered:
      return std::string("recovered: positions re-synchronised, ") +
             (event.bits ? "re-armed" : "staying disarmed until armed") + at;
    case HostEvent::Kind::kBusWarning:
      return std::string("bus warning: ") +
             (event.bits ? "error-passive" : "error counters high or controller overflow") + at;
    case HostEvent::Kind::kBackToActive:
      return "bus back to error-active" + at;
  }
  return "unknown event" + at;
}

CanHost::CanHost(const hal::HalConfig& hal, const HostSettings& settings, Transport& transport)
    : joints_(hal.joints),
      settings_(settings),
      period_(hal.period_s),
      transport_(transport),
      boards_(hal.boards),
      joint_state_(hal.joints.size()),
      epoch_(monotonic_now()),
      events_(std::make_unique<rt::SpscRing<HostEvent, 256>>()) {
  for (Board& board : boards_) board.joint.fill(-1);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const hal::JointInfo& info = joints_[j];
    Board& board = boards_[info.board];
    board.kind = info.actuator == hal::ActuatorKind::kServo ? can::BoardKind::kServo
                                                            : can::BoardKind::kDcMotor;
    board.pages = static_cast<std::uint8_t>(can::page_count(board.kind));
    board.joint[info.channel] = static_cast<int>(j);
  }
}

std::vector<canid_t> CanHost::receive_ids(std::size_t boards) {
  std::vector<canid_t> ids;
  for (std::size_t b = 0; b < boards; ++b) {
    const auto board = static_cast<std::uint8_t>(b);
    for (std::uint8_t page = 0; page < can::kMaxPages; ++page) {
      ids.push_back(can::message_id(can::MessageKind::kStatus, board, page));
      ids.push_back(can::message_id(can::MessageKind::kDiagnostics, board, page));
    }
    ids.push_back(can::message_id(can::MessageKind::kHeartbeat, board, 0));
  }
  return ids;
}

bool CanHost::arm(std::string& why_not, bool lockstep) {
  if (mode_ == HostMode::kArmed) return true;
  const auto attempts = static_cast<std::uint64_t>(
      std::max<double>(settings_.resync_ticks + 1, std::ceil(settings_.arm_timeout_s / period_)));
  mode_ = HostMode::kRecovering;
  arming_ = true;
  clean_exchanges_ = 0;
  timespec next = monotonic_now();
  for (std::uint64_t attempt = 0; attempt < attempts && mode_ != HostMode::kArmed; ++attempt) {
    write(hal::CommandFrame{});
    if (!lockstep) {
      next = after(next, period_);
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
  }
  arming_ = false;
  if (mode_ == HostMode::kArmed) return true;

  why_not.clear();
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    const Board& board = boards_[b];
    std::string problem;
    if (!board.heartbeat_seen)
      problem = "no heartbeat";
    else if (!board.protocol_ok)
      problem = "another protocol version or board kind";
    else if (board.stale_ticks > 0)
      problem = "no status reply";
    else if (board.reports_fault)
      problem = "fault latched: " + describe_fault_bits(board.fault_bits);
    if (problem.empty()) continue;
    why_not += (why_not.empty() ? "" : "; ") + ("board " + std::to_string(b) + ": " + problem);
  }
  if (bus_off_) why_not += (why_not.empty() ? "" : "; ") + std::string("bus-off");
  if (network_down_) why_not += (why_not.empty() ? "" : "; ") + std::string("interface down");
  if (why_not.empty()) why_not = "the boards did not stay clean for resync_ticks exchanges";
  mode_ = HostMode::kDisarmed;
  return false;
}

void CanHost::disarm() noexcept {
  mode_ = HostMode::kDisarmed;
  write(hal::CommandFrame{});
}

void CanHost::read(hal::StateFrame& out) const noexcept {
  out.time = sample_time_;
  const std::size_t joints = std::min(out.joints.size(), joint_state_.size());
  for (std::size_t j = 0; j < joints; ++j) {
    const Joint& joint = joint_state_[j];
    const Board& board = boards_[joints_[j].board];
    const bool valid =
        joint.sampled && board.stale_ticks == 0 && host_faults(board) == 0 && !board.reports_fault;
    out.joints[j] = hal::JointState{joint.position, joint.velocity, joint.current, valid};
  }
  const std::size_t boards = std::min(out.boards.size(), boards_.size());
  std::uint32_t elsewhere = 0;
  for (const Board& board : boards_) elsewhere |= host_faults(board);
  for (std::size_t b = 0; b < boards; ++b) {
    const Board& board = boards_[b];
    std::uint32_t bits = board.fault_bits | host_faults(board);
    if (bits == 0 && (elsewhere != 0 || mode_ == HostMode::kSafe)) bits |= kHostHeldSafe;
    if (error_passive_) bits |= kHostErrorPassive;
    out.boards[b] =
        hal::BoardHealth{board.heartbeat_seen && board.stale_ticks == 0, board.reports_armed, bits,
                         board.stale_ticks, board.frames_lost};
  }
}

void CanHost::write(const hal::CommandFrame& commands) noexcept {
  const bool arm = mode_ == HostMode::kArmed;
  const bool clear_fault =
      mode_ == HostMode::kRecovering || (mode_ == HostMode::kSafe && !bus_off_ && !network_down_);
  exchange(commands.commands, arm, clear_fault);
}

void CanHost::exchange(std::span<const double> commands, bool arm, bool clear_fault) noexcept {
  ++exchange_count_;
  ++counters_.exchanges;
  sequence_ = static_cast<std::uint8_t>(sequence_ + 1);
  drain();  // what came after the last deadline: late replies, heartbeats, error frames
  if (check_faults() && (mode_ == HostMode::kArmed || mode_ == HostMode::kRecovering)) {
    enter_safe();  // a fault that arrived between exchanges: this tick's commands go out safe
    arm = false;
    clear_fault = !bus_off_ && !network_down_;
  }
  for (Board& board : boards_) board.fresh_pages = 0;
  schedule_diagnostics();
  send_commands(commands, arm, clear_fault);
  await_replies(after(monotonic_now(), settings_.reply_timeout_s));
  close_exchange();
}

std::int16_t CanHost::encode(std::size_t joint, double command) const noexcept {
  const hal::JointInfo& info = joints_[joint];
  if (!std::isfinite(command)) return can::kCommandSentinel;  // drive off / hold: never a guess
  if (info.actuator == hal::ActuatorKind::kServo) {
    const double target = std::clamp(command, info.position_min, info.position_max);
    return can::encode_servo_target(std::clamp(target, -info.command_limit, info.command_limit));
  }
  return can::encode_volts(std::clamp(command, -info.command_limit, info.command_limit));
}

void CanHost::send_commands(std::span<const double> commands, bool arm, bool clear_fault) noexcept {
  sent_arm_ = arm;
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    Board& board = boards_[b];
    for (std::uint8_t page = 0; page < board.pages; ++page) {
      can::Command command;
      command.sequence = sequence_;
      command.flags = static_cast<std::uint8_t>((arm ? can::kCommandArm : 0) |
                                                (clear_fault ? can::kCommandClearFault : 0));
      if (diagnostics_board_ == static_cast<int>(b) && diagnostics_page_ == page) {
        command.flags |= can::kCommandDiagnosticsRequest;
      }
      for (std::size_t c = 0; c < can::kChannelsPerPage; ++c) {
        const int joint = board.joint[page * can::kChannelsPerPage + c];
        const bool commanded =
            arm && joint >= 0 && static_cast<std::size_t>(joint) < commands.size();
        command.raw[c] = commanded ? encode(static_cast<std::size_t>(joint), commands[joint])
                                   : can::kCommandSentinel;
      }
      const can_frame frame = can::encode_command(static_cast<std::uint8_t>(b), page, command);
      switch (transport_.send(frame)) {
        case SendResult::kSent:
          network_down_ = false;
          break;
        case SendResult::kDropped:
          ++counters_.sends_dropped;
          ++board.frames_lost;
          break;
        case SendResult::kNetworkDown:
        case SendResult::kFailed:
          network_down_ = true;
          ++board.frames_lost;
          break;
      }
    }
  }
}

void CanHost::await_replies(const timespec& deadline) noexcept {
  const auto all_answered = [this] {
    for (const Board& board : boards_) {
      if (board.fresh_pages != (1u << board.pages) - 1) return false;
    }
    return true;
  };
  drain();
  while (!all_answered() && transport_.wait(deadline)) drain();
}

void CanHost::drain() noexcept {
  can_frame frame{};
  for (;;) {
    const ReceiveResult got = transport_.receive(frame);
    if (got == ReceiveResult::kFrame) {
      handle(frame);
      continue;
    }
    if (got == ReceiveResult::kNetworkDown) network_down_ = true;
    break;
  }
  counters_.receive_overflows = transport_.receive_overflows();
}

void CanHost::handle(const can_frame& frame) noexcept {
  const can::Address address = can::classify(frame);
  if (address.kind != can::MessageKind::kError && address.board >= boards_.size()) {
    ++counters_.unknown_frames;
    return;
  }
  can::Address at;
  switch (address.kind) {
    case can::MessageKind::kStatus: {
      can::Status status;
      if (can::decode_status(frame, at, status)) return on_status(at, status);
      break;
    }
    case can::MessageKind::kDiagnostics: {
      can::Diagnostics diagnostics;
      if (can::decode_diagnostics(frame, at, diagnostics)) return on_diagnostics(at, diagnostics);
      break;
    }
    case can::MessageKind::kHeartbeat: {
      can::Heartbeat heartbeat;
      if (can::decode_heartbeat(frame, at, heartbeat)) return on_heartbeat(at, heartbeat);
      break;
    }
    case can::MessageKind::kError: {
      can::ErrorReport report;
      if (can::decode_error(frame, report)) return on_error(report);
      break;
    }
    case can::MessageKind::kCommand:
    case can::MessageKind::kUnknown:
      ++counters_.unknown_frames;
      return;
  }
  ++counters_.corrupt_frames;
}

void CanHost::on_status(const can::Address& at, const can::Status& status) noexcept {
  Board& board = boards_[at.board];
  if (at.page >= board.pages) {
    ++counters_.corrupt_frames;
    return;
  }
  if (status.sequence != sequence_) {
    ++counters_.late_replies;
    return;
  }
  board.fresh_pages |= static_cast<std::uint8_t>(1u << at.page);
  board.reports_fault = status.fault;
  board.reports_armed = status.armed;
  if (!status.fault) {
    board.fault_bits = 0;
    board.fault_bits_known = false;
  }
  if (sent_arm_ && !status.armed && !status.fault) board.unexpected_disarm = true;
  for (std::size_t c = 0; c < can::kChannelsPerPage; ++c) {
    const int index = board.joint[at.page * can::kChannelsPerPage + c];
    if (index < 0) continue;
    const double position = can::decode_position(status.raw_position[c]);
    if (std::isnan(position)) continue;
    Joint& joint = joint_state_[static_cast<std::size_t>(index)];
    const std::uint64_t gap = exchange_count_ - joint.last_sample;
    if (joint.resync || gap > settings_.stale_limit_ticks) {
      joint.velocity = 0;
    } else {
      const double rate = (position - joint.position) / (period_ * static_cast<double>(gap));
      joint.velocity += settings_.velocity_filter * (rate - joint.velocity);
    }
    joint.position = position;
    joint.last_sample = exchange_count_;
    joint.sampled = true;
    joint.resync = false;
  }
}

void CanHost::on_diagnostics(const can::Address& at, const can::Diagnostics& diagnostics) noexcept {
  Board& board = boards_[at.board];
  if (at.page >= board.pages) {
    ++counters_.corrupt_frames;
    return;
  }
  for (std::size_t c = 0; c < can::kChannelsPerPage; ++c) {
    const int index = board.joint[at.page * can::kChannelsPerPage + c];
    const double current = can::decode_current(diagnostics.raw_current[c]);
    if (index >= 0 && !std::isnan(current))
      joint_state_[static_cast<std::size_t>(index)].current = current;
  }
  if (diagnostics.fault_bits != 0 &&
      (!board.fault_bits_known || diagnostics.fault_bits != board.fault_bits)) {
    emit(HostEvent::Kind::kBoardFaults, at.board, diagnostics.fault_bits);
  }
  board.fault_bits = diagnostics.fault_bits;
  board.fault_bits_known = true;
}

void CanHost::on_heartbeat(const can::Address& at, const can::Heartbeat& heartbeat) noexcept {
  Board& board = boards_[at.board];
  board.heartbeat_seen = true;
  board.protocol_ok = heartbeat.version == can::kProtocolVersion && heartbeat.kind == board.kind;
  if (heartbeat.fault_bits != 0) {
    board.fault_bits = heartbeat.fault_bits;
    board.fault_bits_known = true;
  }
}

void CanHost::on_error(const can::ErrorReport& report) noexcept {
  ++counters_.error_frames;
  if (report.bus_off) bus_off_ = true;
  if (report.restarted) bus_off_ = false;
  if (report.error_passive && !error_passive_) {
    error_passive_ = true;
    emit(HostEvent::Kind::kBusWarning, -1, 1);
  } else if ((report.error_warning || report.controller_overflow) && !error_passive_) {
    emit(HostEvent::Kind::kBusWarning, -1, 0);
  }
  if (report.back_to_active && error_passive_) {
    error_passive_ = false;
    emit(HostEvent::Kind::kBackToActive, -1, 0);
  }
}

std::uint32_t CanHost::host_faults(const Board& board) const noexcept {
  std::uint32_t bits = 0;
  if (board.stale_ticks >= settings_.stale_limit_ticks) bits |= kHostLost;
  if (board.reports_fault) bits |= kHostBoardFault;
  if (board.heartbeat_seen && !board.protocol_ok) bits |= kHostProtocolMismatch;
  if (board.unexpected_disarm) bits |= kHostUnexpectedDisarm;
  if (bus_off_) bits |= kHostBusOff;
  if (network_down_) bits |= kHostNetworkDown;
  return bits;
}

bool CanHost::board_clean(const Board& board) const noexcept {
  return board.heartbeat_seen && board.protocol_ok && board.stale_ticks == 0 &&
         host_faults(board) == 0;
}

bool CanHost::check_faults() noexcept {
  bool any_fault = false;
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    const std::uint32_t faults = host_faults(boards_[b]);
    if (faults == 0) continue;
    any_fault = true;
    // Logged once, on the way into the safe state; arm() reports its own failures.
    if (!arming_ && (mode_ == HostMode::kArmed || mode_ == HostMode::kRecovering)) {
      emit(HostEvent::Kind::kSafeState, (faults & kBusWide) ? -1 : static_cast<int>(b), faults);
    }
  }
  return any_fault;
}

void CanHost::close_exchange() noexcept {
  sample_time_ = seconds_between(epoch_, monotonic_now());
  bool all_clean = true;
  for (Board& board : boards_) {
    for (std::uint8_t page = 0; page < board.pages; ++page) {
      if (!(board.fresh_pages & (1u << page))) ++board.frames_lost;
    }
    board.stale_ticks = board.fresh_pages == (1u << board.pages) - 1 ? 0 : board.stale_ticks + 1;
    if (board.stale_ticks >= settings_.stale_limit_ticks) {
      for (int index : board.joint) {
        if (index >= 0) joint_state_[static_cast<std::size_t>(index)].resync = true;
      }
    }
    all_clean = all_clean && board_clean(board);
  }
  const bool any_fault = check_faults();

  switch (mode_) {
    case HostMode::kArmed:
    case HostMode::kRecovering:
      if (any_fault) {
        enter_safe();
        break;
      }
      if (mode_ == HostMode::kRecovering) {
        clean_exchanges_ = all_clean ? clean_exchanges_ + 1 : 0;
        if (clean_exchanges_ >= settings_.resync_ticks) {
          finish_recovery(arming_ || settings_.auto_rearm);
        }
      }
      break;
    case HostMode::kSafe:
      if (!any_fault) {
        mode_ = HostMode::kRecovering;
        clean_exchanges_ = 0;
      }
      break;
    case HostMode::kDisarmed:
      break;
  }
}

void CanHost::enter_safe() noexcept {
  if (mode_ != HostMode::kSafe && !arming_) ++counters_.safe_entries;
  mode_ = HostMode::kSafe;
  clean_exchanges_ = 0;
  for (Board& board : boards_) board.unexpected_disarm = false;  // reported; it is disarmed now
}

void CanHost::finish_recovery(bool rearm) noexcept {
  for (Joint& joint : joint_state_) joint.resync = true;
  mode_ = rearm ? HostMode::kArmed : HostMode::kDisarmed;
  if (!arming_) {
    ++counters_.recoveries;
    emit(HostEvent::Kind::kRecovered, -1, rearm ? 1 : 0);
  }
}

void CanHost::schedule_diagnostics() noexcept {
  diagnostics_board_ = -1;
  // A board with a fault latched but not yet explained is asked first.
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    if (boards_[b].reports_fault && !boards_[b].fault_bits_known) {
      diagnostics_board_ = static_cast<int>(b);
      diagnostics_page_ = 0;
      return;
    }
  }
  if (exchange_count_ % settings_.diagnostics_every_ticks != 0) return;
  std::size_t slots = 0;
  for (const Board& board : boards_) slots += board.pages;
  if (slots == 0) return;
  std::size_t slot = diagnostics_cursor_++ % slots;
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    if (slot < boards_[b].pages) {
      diagnostics_board_ = static_cast<int>(b);
      diagnostics_page_ = static_cast<std::uint8_t>(slot);
      return;
    }
    slot -= boards_[b].pages;
  }
}

void CanHost::emit(HostEvent::Kind kind, int board, std::uint32_t bits) noexcept {
  events_->try_push(HostEvent{exchange_count_, kind, board, bits});
}

}  // namespace jointd::socketcan
