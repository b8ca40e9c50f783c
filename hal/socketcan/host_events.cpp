#include <jointd/can/protocol.hpp>
#include <jointd/socketcan/host_events.hpp>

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
    case HostEvent::Kind::kArmGivenUp:
      return "arming given up: the boards did not stay clean for resync_ticks exchanges" + at;
  }
  return "unknown event" + at;
}

}  // namespace jointd::socketcan
