#include <jointd/socketcan/can_host.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>

namespace jointd::socketcan {

namespace {

double seconds_between(const timespec& from, const timespec& to) noexcept {
  return static_cast<double>(to.tv_sec - from.tv_sec) +
         static_cast<double>(to.tv_nsec - from.tv_nsec) * 1e-9;
}

bool has(SafetyActions actions, SafetyActions bit) noexcept {
  return (actions & bit) != 0;
}

}  // namespace

CanHost::CanHost(const hal::HalConfig& hal, const HostSettings& settings, Transport& transport)
    : joints_(hal.joints),
      settings_(settings),
      period_(hal.period_s),
      reply_deadline_s_{reply_deadline_s(settings, hal, false),
                        reply_deadline_s(settings, hal, true)},
      transport_(transport),
      boards_(hal.boards),
      tracker_(hal.joints, hal.period_s, settings.velocity_filter, settings.stale_limit_ticks,
               ReadingLimits{settings.max_joint_speed_rad_s, settings.position_tolerance_rad}),
      safety_(SafetyRules{
          settings.resync_ticks, settings.max_rearms,
          static_cast<std::uint64_t>(std::ceil(settings.rearm_window_s / hal.period_s - 1e-9))}),
      epoch_(monotonic_now()),
      events_(std::make_unique<rt::SpscRing<HostEvent, 256>>()) {
  for (const FootBoard& foot : settings.feet) {
    foot_info_.push_back(foot.info);
    feet_.push_back(Foot{foot.board});
  }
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

std::vector<canid_t> CanHost::receive_ids(std::size_t boards, std::span<const FootBoard> feet) {
  std::vector<canid_t> ids;
  for (const FootBoard& foot : feet) {
    ids.push_back(can::message_id(can::MessageKind::kFootForces, foot.board, 0));
  }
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

std::uint64_t CanHost::arm_attempts() const noexcept {
  return static_cast<std::uint64_t>(
      std::max<double>(settings_.resync_ticks + 1, std::ceil(settings_.arm_timeout_s / period_)));
}

void CanHost::request_arm() noexcept {
  if (mode() == HostMode::kArmed || arm_attempts_left_ > 0) return;
  arm_attempts_left_ = arm_attempts();
  step(SafetyEvent::kArmRequest);
}

void CanHost::request_disarm() noexcept {
  arm_attempts_left_ = 0;
  step(SafetyEvent::kDisarmRequest);
}

hal::Drives CanHost::drives() const noexcept {
  switch (safety_.status().state) {
    case SafetyState::kDisarmed:
      return hal::Drives::kDisarmed;
    case SafetyState::kArmed:
      return hal::Drives::kArmed;
    case SafetyState::kSafe:
    case SafetyState::kRecovering:
      return hal::Drives::kSafe;
    case SafetyState::kArming:
    case SafetyState::kArmingSafe:
      return hal::Drives::kArming;
    case SafetyState::kLatched:
      return hal::Drives::kLatched;
  }
  return hal::Drives::kSafe;
}

std::size_t CanHost::read_counters(std::span<hal::CounterReading> out) const noexcept {
  const HostCounters counters = published_counters_.load();
  std::size_t filled = 0;
  settings::for_each_field<HostCounters>([&](const auto& field) {
    if (filled < out.size())
      out[filled++] = hal::CounterReading{field.key, field.doc, counters.*field.member};
  });
  return filled;
}

std::string CanHost::why_arming_failed() const {
  std::string why;
  const auto add = [&why](const std::string& problem) {
    why += (why.empty() ? "" : "; ") + problem;
  };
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
    if (!problem.empty()) add("board " + std::to_string(b) + ": " + problem);
  }
  if (safety_.status().bus_off) add("bus-off");
  if (safety_.status().network_down) add("interface down");
  return why.empty() ? "the boards did not stay clean for resync_ticks exchanges" : why;
}

void CanHost::read(hal::StateFrame& out) const noexcept {
  out.time = sample_time_;
  const std::size_t joints = std::min(out.joints.size(), tracker_.size());
  for (std::size_t j = 0; j < joints; ++j) {
    const TrackedJoint& joint = tracker_[j];
    const Board& board = boards_[joints_[j].board];
    const bool valid = joint.sampled && joint.fault == ReadingFault::kNone &&
                       board.stale_ticks == 0 && host_faults(board) == 0 && !board.reports_fault;
    out.joints[j] = hal::JointState{joint.position, joint.velocity, joint.current, valid};
  }
  const std::size_t boards = std::min(out.boards.size(), boards_.size());
  std::uint32_t elsewhere = 0;
  for (const Board& board : boards_) elsewhere |= host_faults(board);
  for (std::size_t b = 0; b < boards; ++b) {
    const Board& board = boards_[b];
    std::uint32_t bits = board.fault_bits | host_faults(board);
    if (bits == 0 && (elsewhere != 0 || mode() == HostMode::kSafe)) bits |= kHostHeldSafe;
    if (safety_.status().error_passive) bits |= kHostErrorPassive;
    const bool heard = board.heartbeat_seen && board.stale_ticks == 0;
    // A silent board's last word on arming is no news of it: armed only as of this exchange.
    out.boards[b] = hal::BoardHealth{heard, heard && board.reports_armed, bits, board.stale_ticks,
                                     board.frames_lost};
  }
  for (std::size_t f = 0; f < std::min(out.feet.size(), feet_.size()); ++f) {
    out.feet[f] = hal::FootState{feet_[f].valid, feet_[f].force};
  }
}

void CanHost::write(const hal::CommandFrame& commands) noexcept {
  step(SafetyEvent::kCommandsDue);
  ++exchange_count_;
  ++counters_.exchanges;
  sequence_ = static_cast<std::uint8_t>(sequence_ + 1);
  // No page sent yet: whatever is queued now answers no command of this exchange.
  for (Board& board : boards_) board.sent_pages = board.fresh_pages = 0;
  for (Foot& foot : feet_) foot.fresh = foot.heard = false;
  drain();  // what came after the last deadline: late replies, heartbeats, error frames
  step(SafetyEvent::kFramesDrained, findings());
  schedule_diagnostics();
  send_commands(commands.commands);
  await_replies(after(monotonic_now(), reply_deadline_s_[diagnostics_board_ >= 0 ? 1 : 0]));
  close_exchange();
  if (arm_attempts_left_ > 0) {
    if (mode() == HostMode::kArmed) {
      arm_attempts_left_ = 0;
    } else if (--arm_attempts_left_ == 0) {
      emit(HostEvent::Kind::kArmGivenUp, -1, 0);
      step(SafetyEvent::kArmGivenUp);
    }
  }
  published_counters_.store(counters_);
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

void CanHost::send_commands(std::span<const double> commands) noexcept {
  sent_arm_ = send_arm_;
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    Board& board = boards_[b];
    for (std::uint8_t page = 0; page < board.pages; ++page) {
      can::Command command;
      command.sequence = sequence_;
      command.flags = static_cast<std::uint8_t>((send_arm_ ? can::kCommandArm : 0) |
                                                (send_clear_ ? can::kCommandClearFault : 0));
      if (diagnostics_board_ == static_cast<int>(b) && diagnostics_page_ == page) {
        command.flags |= can::kCommandDiagnosticsRequest;
      }
      for (std::size_t c = 0; c < can::kChannelsPerPage; ++c) {
        const int joint = board.joint[page * can::kChannelsPerPage + c];
        // A joint whose reading was refused is not driven on a guess of where it is.
        const bool commanded =
            send_arm_ && joint >= 0 && static_cast<std::size_t>(joint) < commands.size() &&
            tracker_[static_cast<std::size_t>(joint)].fault == ReadingFault::kNone;
        command.raw[c] = commanded ? encode(static_cast<std::size_t>(joint), commands[joint])
                                   : can::kCommandSentinel;
      }
      const can_frame frame = can::encode_command(static_cast<std::uint8_t>(b), page, command);
      switch (transport_.send(frame)) {
        case SendResult::kSent:  // not yet evidence that the bus works: a reply is
          board.sent_pages |= static_cast<std::uint8_t>(1u << page);
          break;
        case SendResult::kDropped:
          ++counters_.sends_dropped;
          ++board.frames_lost;
          break;
        case SendResult::kNetworkDown:
        case SendResult::kFailed:
          step(SafetyEvent::kNetworkDown);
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
    // A foot sensor board silent this long is not waited for (its frame is still taken when it
    // comes with the statuses): each exchange would otherwise last the whole deadline.
    return std::all_of(feet_.begin(), feet_.end(), [this](const Foot& foot) {
      return foot.fresh || foot.silent_ticks >= settings_.foot_silent_limit_ticks;
    });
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
    if (got == ReceiveResult::kNetworkDown) step(SafetyEvent::kNetworkDown);
    break;
  }
  counters_.receive_overflows = transport_.receive_overflows();
}

void CanHost::handle(const can_frame& frame) noexcept {
  const can::Address address = can::classify(frame);
  if (address.kind == can::MessageKind::kFootForces) {  // a foot sensor board's own number
    can::Address at;
    can::FootForces forces;
    if (can::decode_foot_forces(frame, at, forces)) return on_foot_forces(at, forces);
    ++counters_.corrupt_frames;
    return;
  }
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
    case can::MessageKind::kFootForces:  // taken above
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
  const auto page = static_cast<std::uint8_t>(1u << at.page);
  if (status.sequence != sequence_ || !(board.sent_pages & page)) {
    ++counters_.late_replies;
    return;
  }
  if (board.fresh_pages & page) {
    ++counters_.duplicate_replies;  // the first one counted; a second carries no time
    return;
  }
  board.fresh_pages |= page;
  if (safety_.bus_down()) step(SafetyEvent::kBusAnswered);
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
    take_reading(static_cast<std::size_t>(index), at.board,
                 static_cast<std::uint8_t>(at.page * can::kChannelsPerPage + c),
                 can::decode_position(status.raw_position[c]));
  }
}

void CanHost::on_foot_forces(const can::Address& at, const can::FootForces& forces) noexcept {
  const auto foot =
      std::find_if(feet_.begin(), feet_.end(), [&](const Foot& f) { return f.board == at.board; });
  if (foot == feet_.end()) {
    ++counters_.unknown_frames;
    return;
  }
  foot->heard = true;
  // It answers this exchange's commands: one of another sequence, or before any was sent, is late.
  const bool sent = std::any_of(boards_.begin(), boards_.end(),
                                [](const Board& board) { return board.sent_pages != 0; });
  if (forces.sequence != sequence_ || !sent) {
    ++counters_.late_replies;
    return;
  }
  if (foot->fresh) {
    ++counters_.duplicate_replies;
    return;
  }
  foot->fresh = true;
  const std::size_t cells = foot_info_[static_cast<std::size_t>(foot - feet_.begin())].cells;
  // Every cell the foot has, or none: its centre of pressure needs them all. An unusable frame
  // leaves the last good forces, as a missing one does.
  foot->usable = !forces.fault;
  for (std::size_t c = 0; c < cells; ++c) {
    foot->usable = foot->usable && forces.raw[c] != can::kFootForceSentinel;
  }
  if (!foot->usable) return;
  for (std::size_t c = 0; c < cells; ++c) foot->force[c] = can::decode_foot_force(forces.raw[c]);
}

void CanHost::take_reading(std::size_t joint, std::uint8_t board, std::uint8_t channel,
                           double position) noexcept {
  const ReadingFault before = tracker_[joint].fault;
  const ReadingFault fault = tracker_.sample(joint, position, exchange_count_);
  switch (fault) {
    case ReadingFault::kNone:
      break;
    case ReadingFault::kMissing:
      ++counters_.missing_readings;
      break;
    case ReadingFault::kOutOfRange:
      ++counters_.out_of_range_readings;
      break;
    case ReadingFault::kImplausibleStep:
      ++counters_.implausible_steps;
      break;
  }
  if (fault == before) return;
  HostEvent event{
      exchange_count_,
      fault == ReadingFault::kNone ? HostEvent::Kind::kJointValid : HostEvent::Kind::kJointInvalid,
      board, static_cast<std::uint32_t>(fault)};
  event.joint = static_cast<int>(joint);
  event.channel = channel;
  event.value = position;
  events_->try_push(event);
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
      tracker_.set_current(static_cast<std::size_t>(index), current);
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
  if (report.bus_off) step(SafetyEvent::kBusOff);
  if (report.restarted) step(SafetyEvent::kBusRestarted);
  if (report.error_passive) step(SafetyEvent::kErrorPassive);
  if (report.error_warning || report.controller_overflow) step(SafetyEvent::kErrorWarning);
  if (report.back_to_active) step(SafetyEvent::kBackToActive);
}

std::uint32_t CanHost::board_faults(const Board& board) const noexcept {
  std::uint32_t bits = 0;
  if (board.stale_ticks >= settings_.stale_limit_ticks) bits |= kHostLost;
  if (board.reports_fault) bits |= kHostBoardFault;
  if (board.heartbeat_seen && !board.protocol_ok) bits |= kHostProtocolMismatch;
  if (board.unexpected_disarm) bits |= kHostUnexpectedDisarm;
  return bits;
}

std::uint32_t CanHost::bus_faults() const noexcept {
  return (safety_.status().bus_off ? kHostBusOff : 0u) |
         (safety_.status().network_down ? kHostNetworkDown : 0u);
}

std::uint32_t CanHost::host_faults(const Board& board) const noexcept {
  return board_faults(board) | bus_faults();
}

BoardFindings CanHost::findings() const noexcept {
  BoardFindings found{false, true};
  for (const Board& board : boards_) {
    const bool fault = board_faults(board) != 0;
    found.any_fault = found.any_fault || fault;
    found.all_clean = found.all_clean && board.heartbeat_seen && board.protocol_ok &&
                      board.stale_ticks == 0 && !fault;
  }
  return found;
}

void CanHost::close_exchange() noexcept {
  sample_time_ = seconds_between(epoch_, monotonic_now());
  for (Board& board : boards_) {
    for (std::uint8_t page = 0; page < board.pages; ++page) {
      if (!(board.fresh_pages & (1u << page))) ++board.frames_lost;
    }
    board.stale_ticks = board.fresh_pages == (1u << board.pages) - 1 ? 0 : board.stale_ticks + 1;
    if (board.stale_ticks >= settings_.stale_limit_ticks) {
      for (int index : board.joint) {
        if (index >= 0) tracker_.resync(static_cast<std::size_t>(index));
      }
    }
  }
  for (Foot& foot : feet_) {
    if (!foot.fresh) ++counters_.foot_frames_missed;
    foot.silent_ticks = foot.heard ? 0 : foot.silent_ticks + 1;
    if (foot.fresh && !foot.usable) ++counters_.foot_faults;
    // A stale foot keeps its last forces, invalid, as a stale joint keeps its last position.
    foot.valid = foot.fresh && foot.usable;
  }
  step(SafetyEvent::kExchangeClosed, findings());
}

void CanHost::step(SafetyEvent event, const BoardFindings& found) noexcept {
  const SafetyActions actions = safety_.on(event, found);
  if (has(actions, kSendArmed | kSendDisarmed)) {
    send_arm_ = has(actions, kSendArmed);
    send_clear_ = has(actions, kRequestClear);
  }
  if (has(actions, kLogFaults)) log_faults();  // before the disarms it names are forgotten
  if (has(actions, kForgetDisarms)) {
    for (Board& board : boards_) board.unexpected_disarm = false;  // reported; it is disarmed now
  }
  if (has(actions, kCountSafeEntry)) ++counters_.safe_entries;
  if (has(actions, kResyncPositions)) tracker_.resync_all();
  if (has(actions, kCountRecovery)) ++counters_.recoveries;
  if (has(actions, kCountLatch)) ++counters_.latches;
  if (has(actions, kCountArmingFault)) ++counters_.arming_faults;
  if (has(actions, kLogRecovered))
    emit(HostEvent::Kind::kRecovered, -1, rearms_in_window(safety_.status(), safety_.rules()));
  if (has(actions, kLogLatched)) emit(HostEvent::Kind::kLatched, -1, safety_.rules().max_rearms);
  if (has(actions, kLogErrorPassive)) emit(HostEvent::Kind::kBusWarning, -1, 1);
  if (has(actions, kLogBusWarning)) emit(HostEvent::Kind::kBusWarning, -1, 0);
  if (has(actions, kLogBackToActive)) emit(HostEvent::Kind::kBackToActive, -1, 0);
}

void CanHost::log_faults() noexcept {
  // One line for the bus, one for each board with a fault of its own (with the bus down, a
  // board unheard is the bus's doing).
  const std::uint32_t bus = bus_faults();
  if (bus != 0) emit(HostEvent::Kind::kSafeState, -1, bus);
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    const std::uint32_t faults = board_faults(boards_[b]) & (bus != 0 ? ~kHostLost : ~0u);
    if (faults != 0) emit(HostEvent::Kind::kSafeState, static_cast<int>(b), faults);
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
