#include <jointd/can/protocol.hpp>
#include <jointd/socketcan/host_events.hpp>
#include <jointd/socketcan/joint_tracker.hpp>

#include <cstdio>
#include <utility>

namespace jointd::socketcan {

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

std::string describe(const HostEvent& event, std::span<const hal::JointInfo> joints) {
  const std::string who = event.board < 0 ? "bus" : "board " + std::to_string(event.board);
  const auto joint = [&] {
    const auto index = static_cast<std::size_t>(event.joint);
    std::string text = event.joint >= 0 && index < joints.size()
                           ? joints[index].name
                           : "joint " + std::to_string(event.joint);
    return text + " (" + who + " channel " + std::to_string(event.channel) + ")";
  };
  const std::string at = " (exchange " + std::to_string(event.exchange) + ")";
  switch (event.kind) {
    case HostEvent::Kind::kSafeState:
      return "every joint to the safe state: " + who + ": " + describe_fault_bits(event.bits) + at;
    case HostEvent::Kind::kBoardFaults:
      return who + " latched faults: " + describe_fault_bits(event.bits) + at;
    case HostEvent::Kind::kRecovered:
      return "recovered: positions re-synchronised, re-armed (automatic re-arm " +
             std::to_string(event.bits) + " in the window)" + at;
    case HostEvent::Kind::kLatched:
      return "latched: " + std::to_string(event.bits) +
             " automatic re-arms already in rearm_window_s, so every joint stays disarmed "
             "until an operator arms" +
             at;
    case HostEvent::Kind::kBusWarning:
      return std::string("bus warning: ") +
             (event.bits ? "error-passive" : "error counters high or controller overflow") + at;
    case HostEvent::Kind::kBackToActive:
      return "bus back to error-active" + at;
    case HostEvent::Kind::kArmGivenUp:
      return "arming given up: the boards did not stay clean for resync_ticks exchanges" + at;
    case HostEvent::Kind::kJointInvalid: {
      const auto fault = static_cast<ReadingFault>(event.bits);
      char value[48] = "no reading";
      if (fault != ReadingFault::kMissing)
        std::snprintf(value, sizeof value, "read %.4f rad, %s", event.value,
                      std::string(describe(fault)).c_str());
      return joint() + " invalid, not driven until it reads plausibly: " + value + at;
    }
    case HostEvent::Kind::kJointValid:
      return joint() + " valid again" + at;
  }
  return "unknown event" + at;
}

}  // namespace jointd::socketcan
