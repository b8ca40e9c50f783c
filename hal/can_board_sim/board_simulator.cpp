#include <linux/can/error.h>
#include <jointd/can_board_sim/board_simulator.hpp>
#include <jointd/settings/read_fields.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace jointd::can_board_sim {

BoardSettings parse_board_settings(const settings::ConfigSource& source) {
  const settings::ConfigReader section = settings::ConfigReader(source)["can_sim"];
  BoardSettings s;
  settings::read_fields(section, s);
  if (s.inner == "can_sim" || s.inner == "socketcan") {
    section["inner"].fail("expected a plant backend (sim, mock), found '" + s.inner + "'");
  }
  return s;
}

std::vector<FootSensorBoard> foot_sensor_boards(const settings::ConfigSource& source,
                                                const socketcan::HostSettings& host,
                                                const hal::Backend& plant) {
  std::vector<FootSensorBoard> boards;
  const auto plant_feet = plant.feet();
  for (std::size_t f = 0; f < host.feet.size(); ++f) {
    const hal::FootInfo& declared = host.feet[f].info;
    const auto found =
        std::find_if(plant_feet.begin(), plant_feet.end(),
                     [&](const hal::FootInfo& foot) { return foot.name == declared.name; });
    const settings::ConfigReader entry = settings::ConfigReader(source)["socketcan"]["feet"][f];
    if (found == plant_feet.end()) {
      entry["name"].fail("the inner backend has no foot '" + declared.name + "'");
    }
    if (found->cells != declared.cells) {
      entry["cells"].fail("the inner backend's foot has " + std::to_string(found->cells) +
                          " cells");
    }
    boards.push_back({host.feet[f].board, static_cast<std::size_t>(found - plant_feet.begin())});
  }
  return boards;
}

BoardSimulator::BoardSimulator(const hal::HalConfig& hal, const BoardSettings& settings,
                               hal::Backend& inner, std::vector<FootSensorBoard> feet)
    : inner_(inner),
      settings_(settings),
      joints_(hal.joints),
      boards_(hal.boards),
      heartbeat_ticks_(static_cast<std::uint32_t>(
          std::max(1.0, std::round(can::kHeartbeatPeriodS / hal.period_s)))),
      joint_states_(hal.joints.size()),
      inner_health_(inner.board_count()),
      foot_states_(inner.feet().size()),
      outputs_(hal.joints.size(), 0.0) {
  for (const FootSensorBoard& sensor : feet) feet_.push_back(FootSensor{sensor});
  for (Board& board : boards_) board.joint.fill(-1);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    Board& board = boards_[joints_[j].board];
    if (joints_[j].actuator == hal::ActuatorKind::kServo) board.kind = can::BoardKind::kServo;
    board.pages = static_cast<std::uint8_t>(can::page_count(board.kind));
    board.joint[joints_[j].channel] = static_cast<int>(j);
  }
  plant_.joints = joint_states_;
  plant_.boards = inner_health_;
  plant_.feet = foot_states_;
  inner_.read(plant_);
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    hold(boards_[b]);
    heartbeat(b);  // at boot
  }
}

BoardView BoardSimulator::board(std::size_t index) const noexcept {
  const Board& board = boards_[index];
  return BoardView{board.armed && board.latched == 0, board.latched, board.commands, board.refused};
}

void BoardSimulator::receive(const can_frame& frame) noexcept {
  if (bus_off() || link_down())
    return;  // the host's controller is off the bus: nothing it sends arrives
  const can::Address address = can::classify(frame);
  if (address.kind != can::MessageKind::kCommand || address.board >= boards_.size()) return;
  can::Address at;
  can::Command command;
  if (!can::decode_command(frame, at, command) || at.page >= boards_[at.board].pages) {
    ++boards_[address.board].refused;
    return;
  }
  on_command(at, command);
  if (!exchange_seen_ || command.sequence != exchange_sequence_) {
    exchange_seen_ = true;
    exchange_sequence_ = command.sequence;
    send_foot_forces(command.sequence);
  }
}

void BoardSimulator::send_foot_forces(std::uint8_t sequence) noexcept {
  for (const FootSensor& sensor : feet_) {
    if (ticks_ < sensor.silent_until) continue;
    const hal::FootState& foot = foot_states_[sensor.sensor.plant_foot];
    const std::size_t cells = inner_.feet()[sensor.sensor.plant_foot].cells;
    can::FootForces forces;
    forces.sequence = sequence;
    forces.fault = !foot.valid || ticks_ < sensor.fault_until;
    for (std::size_t c = 0; c < can::kFootCellsPerFrame; ++c) {
      const bool missing = ticks_ < sensor.no_reading_until && c == sensor.no_reading_cell;
      forces.raw[c] =
          c < cells && !missing ? can::encode_foot_force(foot.force[c]) : can::kFootForceSentinel;
    }
    push(can::encode_foot_forces(sensor.sensor.board, forces));
  }
}

void BoardSimulator::on_command(const can::Address& at, const can::Command& command) noexcept {
  Board& board = boards_[at.board];
  ++board.commands;
  board.since_command = 0;
  board.version_ok = command.version == can::kProtocolVersion;
  if (!board.version_ok) latch(board, can::kFaultProtocol);
  if (at.page == 0) {  // every page of one exchange carries the same sequence
    board.same_sequence =
        board.has_sequence && command.sequence == board.last_sequence ? board.same_sequence + 1 : 0;
    board.has_sequence = true;
    board.last_sequence = command.sequence;
    if (board.same_sequence + 1 >= settings_.freeze_limit) latch(board, can::kFaultSequenceFrozen);
  }
  bool cleared = false;
  if ((command.flags & can::kCommandClearFault) && board.latched != 0) {
    cleared = board.version_ok && board.same_sequence == 0 && ticks_ >= board.latch_until;
    if (cleared) board.latched = 0;
  }

  // Arming takes a command of its own after a latch clears.
  const bool arm = (command.flags & can::kCommandArm) && board.latched == 0 && !cleared;
  if (arm && !board.armed) hold(board);
  if (!arm && board.armed) hold(board);
  board.armed = arm;
  if (arm) {
    for (std::size_t c = 0; c < can::kChannelsPerPage; ++c) {
      const std::size_t channel = at.page * can::kChannelsPerPage + c;
      const std::int16_t raw = command.raw[c];
      if (board.kind == can::BoardKind::kDcMotor) {
        board.command[channel] = raw == can::kCommandSentinel ? 0.0 : can::decode_volts(raw);
      } else if (raw != can::kCommandSentinel) {  // the sentinel keeps the held target
        board.command[channel] = can::decode_servo_target(raw);
      }
    }
  }

  const can::Status status =
      status_of(board, at.page, ticks_ < board.frozen_until ? board.frozen_echo : command.sequence);
  can::Diagnostics diagnostics;
  diagnostics.fault_bits = board.latched;
  diagnostics.raw_supply = can::encode_supply(settings_.supply_voltage);
  for (std::size_t c = 0; c < can::kChannelsPerPage; ++c) {
    const int joint = board.joint[at.page * can::kChannelsPerPage + c];
    diagnostics.raw_current[c] =
        joint < 0 ? can::kCurrentSentinel
                  : can::encode_current(joint_states_[static_cast<std::size_t>(joint)].current);
  }
  send(at.board, can::encode_status(at.board, at.page, status));
  if (ticks_ < board.duplicate_until) send(at.board, can::encode_status(at.board, at.page, status));
  if (command.flags & can::kCommandDiagnosticsRequest) {
    send(at.board, can::encode_diagnostics(at.board, at.page, diagnostics));
  }
}

can::Status BoardSimulator::status_of(const Board& board, std::uint8_t page,
                                      std::uint8_t sequence) const noexcept {
  can::Status status;
  status.sequence = sequence;
  status.armed = board.armed;
  status.fault = board.latched != 0;
  for (std::size_t c = 0; c < can::kChannelsPerPage; ++c) {
    const std::size_t channel = page * can::kChannelsPerPage + c;
    const int joint = board.joint[channel];
    if (joint < 0) {
      status.raw_position[c] = can::kPositionSentinel;
    } else if (ticks_ < board.reading_until && channel == board.reading_channel) {
      status.raw_position[c] =
          board.reading_missing ? can::kPositionSentinel : can::encode_position(board.reading);
    } else {
      status.raw_position[c] =
          can::encode_position(joint_states_[static_cast<std::size_t>(joint)].position);
    }
  }
  return status;
}

void BoardSimulator::latch(Board& board, std::uint8_t bits) noexcept {
  if (board.armed) hold(board);
  board.armed = false;
  board.latched |= bits;
}

void BoardSimulator::hold(Board& board) noexcept {
  for (std::size_t channel = 0; channel < kChannels; ++channel) {
    const int joint = board.joint[channel];
    if (joint < 0) continue;
    board.command[channel] = board.kind == can::BoardKind::kServo
                                 ? joint_states_[static_cast<std::size_t>(joint)].position
                                 : 0.0;
  }
}

void BoardSimulator::advance() noexcept {
  for (Board& board : boards_) {
    if (++board.since_command >= settings_.watchdog_ticks && board.armed) {
      latch(board, can::kFaultWatchdog);
    }
  }
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const Board& board = boards_[joints_[j].board];
    const double command = board.command[joints_[j].channel];
    const bool live = board.armed && board.latched == 0;
    outputs_[j] = live || board.kind == can::BoardKind::kServo ? command : 0.0;
  }
  inner_.write(hal::CommandFrame{outputs_});
  inner_.advance();
  inner_.read(plant_);
  // A status of the sequence the host will send next, there before its command (a misbehaving
  // node, or one answering a command it expects).
  for (std::size_t b = 0; b < boards_.size(); ++b) {
    const Board& board = boards_[b];
    if (ticks_ >= board.early_until || !board.has_sequence) continue;
    const auto next = static_cast<std::uint8_t>(board.last_sequence + 1);
    for (std::uint8_t page = 0; page < board.pages; ++page)
      send(b, can::encode_status(static_cast<std::uint8_t>(b), page, status_of(board, page, next)));
  }
  ++ticks_;

  if (ticks_ == bus_off_until_ && announce_restart_) push_error(CAN_ERR_RESTARTED, 0);
  if (passive_ && ticks_ >= passive_until_) {
    passive_ = false;
    push_error(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
  }
  while (delayed_size_ > 0 && delayed_[delayed_head_].release <= ticks_) {
    push(delayed_[delayed_head_].frame);
    delayed_head_ = (delayed_head_ + 1) % kQueue;
    --delayed_size_;
  }
  if (ticks_ % heartbeat_ticks_ == 0) {
    for (std::size_t b = 0; b < boards_.size(); ++b) heartbeat(b);
  }
}

void BoardSimulator::inject(const Fault& fault) noexcept {
  const std::uint64_t until = ticks_ + fault.duration_ticks;
  if (inject_bus_fault(fault, until) || inject_foot_fault(fault, until)) return;
  if (fault.board < boards_.size()) inject_board_fault(boards_[fault.board], fault, until);
}

bool BoardSimulator::inject_bus_fault(const Fault& fault, std::uint64_t until) noexcept {
  if (fault.kind == FaultKind::kBusOff || fault.kind == FaultKind::kBusOffQuiet) {
    bus_off_until_ = until;
    announce_restart_ = fault.kind == FaultKind::kBusOff;
    push_error(CAN_ERR_BUSOFF, 0);
    return true;
  }
  if (fault.kind == FaultKind::kLinkDown) {
    link_down_until_ = until;
    return true;
  }
  if (fault.kind == FaultKind::kErrorPassive) {
    passive_ = true;
    passive_until_ = until;
    push_error(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
    return true;
  }
  return false;
}

bool BoardSimulator::inject_foot_fault(const Fault& fault, std::uint64_t until) noexcept {
  if (fault.kind != FaultKind::kFootSilence && fault.kind != FaultKind::kFootFault &&
      fault.kind != FaultKind::kFootNoReading) {
    return false;
  }
  const auto foot = std::find_if(feet_.begin(), feet_.end(), [&](const FootSensor& f) {
    return f.sensor.board == fault.board;
  });
  if (foot == feet_.end()) return true;
  if (fault.kind == FaultKind::kFootSilence) foot->silent_until = until;
  if (fault.kind == FaultKind::kFootFault) foot->fault_until = until;
  if (fault.kind == FaultKind::kFootNoReading) {
    foot->no_reading_until = until;
    foot->no_reading_cell = fault.channel;
  }
  return true;
}

void BoardSimulator::inject_board_fault(Board& board, const Fault& fault,
                                        std::uint64_t until) noexcept {
  switch (fault.kind) {
    case FaultKind::kSilence:
      board.silent_until = until;
      break;
    case FaultKind::kLateReplies:
      board.late_until = until;
      board.late_delay = std::max<std::uint32_t>(1, fault.delay_ticks);
      break;
    case FaultKind::kCorruptFrames:
      board.corrupt_until = until;
      break;
    case FaultKind::kFrozenSequence:
      board.frozen_until = until;
      board.frozen_echo = board.last_sequence;
      break;
    case FaultKind::kLatch:
      board.latch_until = until;
      latch(board, fault.bits);
      break;
    case FaultKind::kNoReading:
    case FaultKind::kWrongReading:
      board.reading_until = until;
      board.reading_missing = fault.kind == FaultKind::kNoReading;
      board.reading_channel = fault.channel;
      board.reading = fault.position;
      break;
    case FaultKind::kDuplicateStatus:
      board.duplicate_until = until;
      break;
    case FaultKind::kEarlyStatus:
      board.early_until = until;
      break;
    case FaultKind::kBusOff:
    case FaultKind::kBusOffQuiet:
    case FaultKind::kLinkDown:
    case FaultKind::kErrorPassive:
    case FaultKind::kFootSilence:
    case FaultKind::kFootFault:
    case FaultKind::kFootNoReading:
      break;
  }
}

void BoardSimulator::send(std::size_t index, can_frame frame) noexcept {
  const Board& board = boards_[index];
  if (bus_off() || link_down() || ticks_ < board.silent_until) return;
  if (ticks_ < board.corrupt_until) frame.len = static_cast<std::uint8_t>(frame.len - 1);
  if (ticks_ < board.late_until) {
    if (delayed_size_ == kQueue) return;  // a board's transmit queue is full: the frame is lost
    delayed_[(delayed_head_ + delayed_size_) % kQueue] = Delayed{ticks_ + board.late_delay, frame};
    ++delayed_size_;
    return;
  }
  push(frame);
}

void BoardSimulator::push(const can_frame& frame) noexcept {
  if (out_size_ == kQueue) return;  // as on a board: a full transmit queue loses the frame
  outbox_[(out_head_ + out_size_) % kQueue] = frame;
  ++out_size_;
}

void BoardSimulator::push_error(canid_t classes, std::uint8_t controller) noexcept {
  can_frame frame{};
  frame.can_id = CAN_ERR_FLAG | classes;
  frame.len = CAN_ERR_DLC;
  frame.data[1] = controller;
  push(frame);
}

void BoardSimulator::heartbeat(std::size_t index) noexcept {
  const Board& board = boards_[index];
  can::Heartbeat beat;
  beat.kind = board.kind;
  beat.state = board.latched != 0 ? can::BoardState::kFaulted
               : board.armed      ? can::BoardState::kArmed
                                  : can::BoardState::kDisarmed;
  beat.fault_bits = board.latched;
  send(index, can::encode_heartbeat(static_cast<std::uint8_t>(index), beat));
}

bool BoardSimulator::transmit(can_frame& out) noexcept {
  if (out_size_ == 0) return false;
  out = outbox_[out_head_];
  out_head_ = (out_head_ + 1) % kQueue;
  --out_size_;
  return true;
}

}  // namespace jointd::can_board_sim
