#include <jointd/can_board_sim/board_server.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <vector>

namespace jointd::can_board_sim {

namespace {

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> result;
  std::size_t at = 0;
  while (at < line.size()) {
    const std::size_t start = line.find_first_not_of(" \t\r", at);
    if (start == std::string_view::npos) break;
    const std::size_t end = std::min(line.find_first_of(" \t\r", start), line.size());
    result.push_back(line.substr(start, end - start));
    at = end;
  }
  return result;
}

bool number(std::string_view word, std::uint32_t& out) {
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), out);
  return error == std::errc{} && end == word.data() + word.size();
}

}  // namespace

std::optional<Fault> parse_fault(std::string_view line) {
  const std::vector<std::string_view> w = words(line);
  if (w.empty()) return std::nullopt;
  Fault fault;
  std::uint32_t value = 0;
  static constexpr std::pair<std::string_view, FaultKind> kBusWide[] = {
      {"bus_off", FaultKind::kBusOff},
      {"bus_off_quiet", FaultKind::kBusOffQuiet},
      {"error_passive", FaultKind::kErrorPassive}};
  for (const auto& [word, bus_kind] : kBusWide) {
    if (w[0] != word) continue;
    if (w.size() != 2 || !number(w[1], fault.duration_ticks)) return std::nullopt;
    fault.kind = bus_kind;
    return fault;
  }
  static constexpr std::pair<std::string_view, FaultKind> kKinds[] = {
      {"silence", FaultKind::kSilence},       {"late", FaultKind::kLateReplies},
      {"corrupt", FaultKind::kCorruptFrames}, {"frozen", FaultKind::kFrozenSequence},
      {"latch", FaultKind::kLatch},           {"no_reading", FaultKind::kNoReading},
      {"reading", FaultKind::kWrongReading},  {"duplicate", FaultKind::kDuplicateStatus},
      {"early", FaultKind::kEarlyStatus},     {"foot_silence", FaultKind::kFootSilence},
      {"foot_fault", FaultKind::kFootFault},  {"foot_no_reading", FaultKind::kFootNoReading}};
  const auto* kind = std::find_if(std::begin(kKinds), std::end(kKinds),
                                  [&](const auto& k) { return k.first == w[0]; });
  if (kind == std::end(kKinds) || w.size() < 3 || w.size() > 5) return std::nullopt;
  fault.kind = kind->second;
  if (!number(w[1], value) || value >= can::kMaxBoards) return std::nullopt;
  fault.board = static_cast<std::uint8_t>(value);
  if (!number(w[2], fault.duration_ticks)) return std::nullopt;
  if (fault.kind == FaultKind::kNoReading || fault.kind == FaultKind::kWrongReading ||
      fault.kind == FaultKind::kFootNoReading) {
    // "<kind> <board> <ticks> <channel or cell>", and for `reading` the position in rad.
    const std::size_t words_needed = fault.kind == FaultKind::kWrongReading ? 5 : 4;
    const std::size_t channels =
        fault.kind == FaultKind::kFootNoReading ? can::kFootCellsPerFrame : 6;
    if (w.size() != words_needed || !number(w[3], value) || value >= channels) return std::nullopt;
    fault.channel = static_cast<std::uint8_t>(value);
    if (fault.kind == FaultKind::kWrongReading) {
      const auto [end, error] =
          std::from_chars(w[4].data(), w[4].data() + w[4].size(), fault.position);
      if (error != std::errc{} || end != w[4].data() + w[4].size()) return std::nullopt;
    }
    return fault;
  }
  if (w.size() == 5) return std::nullopt;
  if (w.size() == 4) {
    if (!number(w[3], value)) return std::nullopt;
    if (fault.kind == FaultKind::kLateReplies)
      fault.delay_ticks = value;
    else if (fault.kind == FaultKind::kLatch && value > 0 && value <= 0xFF)
      fault.bits = static_cast<std::uint8_t>(value);
    else
      return std::nullopt;
  }
  return fault;
}

BoardServer::BoardServer(BoardSimulator& boards, socketcan::Transport& bus, double idle_period_s)
    : boards_(boards), bus_(bus), idle_period_s_(idle_period_s) {}

void BoardServer::flush() noexcept {
  can_frame frame{};
  while (boards_.transmit(frame)) bus_.send(frame);  // a full queue drops it, as a board would
}

bool BoardServer::read_control(int fd) {
  char buffer[256];
  const ssize_t got = ::read(fd, buffer, sizeof buffer);
  if (got == 0) return false;
  if (got < 0) return errno == EAGAIN || errno == EINTR;
  control_.append(buffer, static_cast<std::size_t>(got));
  for (std::size_t end = control_.find('\n'); end != std::string::npos; end = control_.find('\n')) {
    const std::string line = control_.substr(0, end);
    control_.erase(0, end + 1);
    if (line == "quit") return false;
    if (const std::optional<Fault> fault = parse_fault(line)) {
      boards_.inject(*fault);
      flush();
    } else if (!line.empty()) {
      std::fprintf(stderr, "can_board_sim: ignoring control line '%s'\n", line.c_str());
    }
  }
  return true;
}

void BoardServer::run(const std::atomic<bool>& stop, int control_fd) {
  flush();  // the boot heartbeats
  timespec idle_deadline = socketcan::after(socketcan::monotonic_now(), idle_period_s_);
  // With a control descriptor, look at it at least every 10 ms.
  const double control_period = 0.01;
  while (!stop.load(std::memory_order_relaxed)) {
    const timespec now = socketcan::monotonic_now();
    timespec deadline = idle_deadline;
    const timespec control_deadline = socketcan::after(now, control_period);
    if (control_fd >= 0 && (control_deadline.tv_sec < deadline.tv_sec ||
                            (control_deadline.tv_sec == deadline.tv_sec &&
                             control_deadline.tv_nsec < deadline.tv_nsec))) {
      deadline = control_deadline;
    }
    if (bus_.wait(deadline)) {
      can_frame frame{};
      while (bus_.receive(frame) == socketcan::ReceiveResult::kFrame) {
        can::Address at;
        can::Command command;
        if (can::decode_command(frame, at, command) && at.page == 0 &&
            (!has_sequence_ || command.sequence != sequence_)) {
          if (has_sequence_) boards_.advance();  // the previous exchange's period is over
          has_sequence_ = true;
          sequence_ = command.sequence;
          idle_deadline = socketcan::after(socketcan::monotonic_now(), idle_period_s_);
        }
        boards_.receive(frame);
        flush();
      }
    } else {
      const timespec after_wait = socketcan::monotonic_now();
      if (after_wait.tv_sec > idle_deadline.tv_sec ||
          (after_wait.tv_sec == idle_deadline.tv_sec &&
           after_wait.tv_nsec >= idle_deadline.tv_nsec)) {
        boards_.advance();
        flush();
        idle_deadline = socketcan::after(after_wait, idle_period_s_);
      }
    }
    if (control_fd >= 0 && !read_control(control_fd)) return;
  }
}

}  // namespace jointd::can_board_sim
