#include "app/loop_log.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <jointd/settings/fields.hpp>

namespace jointd::app {

namespace {

using Kind = core::SupervisorEventKind;

// The learning supervisor's decisions and its error and tilt guard's, with their figures (deg).
std::string what_learning_did(const core::SupervisorEvent& event) {
  const double value = settings::degrees(event.value);
  const double reference = settings::degrees(event.reference);
  switch (event.kind) {
    case Kind::kWarmupEnded:
      return fmt::format("warm-up over after {} cycles: learning starts", event.count);
    case Kind::kRolledBack:
      return fmt::format(
          "table rolled back to its best: RMS {:.3f} deg rose above the best's "
          "{:.3f} deg (roll-back {} since that best)",
          value, reference, event.count);
    case Kind::kRebaselined:
      return fmt::format(
          "the plant changed: the restored best table ran at {:.3f} deg, not back "
          "towards its {:.3f} deg, and is the new best",
          value, reference);
    case Kind::kFrozen:
      return fmt::format(
          "learning frozen on the best table ({:.3f} deg; this trial {:.3f} deg) "
          "after {} roll-backs without a new best",
          reference, value, event.count);
    case Kind::kRelearning:
      return fmt::format(
          "learns again: its frozen table's RMS {:.3f} deg rose above the best's "
          "{:.3f} deg {} cycles in a row (the plant changed)",
          value, reference, event.count);
    case Kind::kGuardTrippedError:
    case Kind::kGuardTrippedTilt:
      return fmt::format(
          "guard tripped: {} {:.2f} deg > {:.2f} deg; correction zeroed, learning "
          "frozen",
          event.kind == Kind::kGuardTrippedError ? "|error|" : "tilt", value, reference);
    case Kind::kGuardResumed:
      return fmt::format(
          "guard resumed: a whole cycle inside its range (RMS {:.3f} deg), "
          "learning again",
          value);
    case Kind::kSlowedDown:
      return fmt::format(
          "learning slowed: RMS {:.3f} deg rose above the best's {:.3f} deg; it learns at 1/{} "
          "of its rate",
          value, reference, 1u << event.count);
    case Kind::kSpedUp:
      return fmt::format(
          "learning faster again after calm cycles (RMS {:.3f} deg): 1/{} of its rate", value,
          1u << event.count);
    case Kind::kDelayEstimated:
      return fmt::format(
          "actuator delay measured: {} trajectory ticks (correlation {:.2f}, measured up to the "
          "start of cycle {}; estimate {} of the joint)",
          static_cast<std::uint32_t>(event.value), event.reference, event.cycle, event.count);
    default:
      break;
  }
  return core::kind_name(event.kind);
}

// The balance guard's and the gait stabiliser's decisions (core::is_balance_event), with their
// figures (mm).
std::string what_the_balance_guard_did(const core::SupervisorEvent& event) {
  switch (event.kind) {
    case Kind::kBalanceHeld:
      return fmt::format(
          "balance guard: the support margin fell to {:.1f} mm (below {:.1f} mm): every table "
          "rolled back to its best, learning held (hold {} since the motion started)",
          event.value * 1e3, event.reference * 1e3, event.count);
    case Kind::kBalanceReleased:
      return fmt::format(
          "balance guard released after {} clean cycles (smallest margin {:.1f} mm): learning "
          "again",
          event.count, event.value * 1e3);
    case Kind::kBalanceSlowed:
      return fmt::format(
          "balance guard: the support margin shrank to {:.1f} mm (below {:.1f} mm): every "
          "learning rate halved (at most 1/{} of its own now)",
          event.value * 1e3, event.reference * 1e3, 1u << event.count);
    case Kind::kStabiliserSaturated:
      return fmt::format(
          "gait stabiliser saturated in {} trajectory ticks: it asked to shift the pelvis by "
          "{:.1f} mm and was held at its {:.1f} mm (balance.stabiliser.max_shift_mm)",
          event.count, event.value * 1e3, event.reference * 1e3);
    default:
      break;
  }
  return core::kind_name(event.kind);
}

std::string what_the_supervisor_did(const core::SupervisorEvent& event) {
  return core::is_balance_event(event.kind) ? what_the_balance_guard_did(event)
                                            : what_learning_did(event);
}

}  // namespace

void log_cycle(const core::CycleRecord& record, const std::vector<core::JointStack>& joints) {
  std::string line;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].trajectory_stages.empty()) continue;
    line += fmt::format(" {} {:.3f}", joints[j].info.name, settings::degrees(record.rms[j]));
  }
  spdlog::info("cycle {} done at {:.1f} s; learning joints' RMS [deg]:{}", record.cycle,
               record.end_time, line.empty() ? " none" : line);
}

void log_joint_fault(const core::JointFaultEvent& event,
                     const std::vector<core::JointStack>& joints) {
  const core::JointStack& joint = joints[event.joint];
  if (event.cause == core::NonFinite::kNone) {
    spdlog::info("joint {}: every value finite again at {:.3f} s; it blends back into its motion",
                 joint.info.name, event.time);
    return;
  }
  spdlog::error("joint {}: its {} is not a number at {:.3f} s: {}, learning frozen until it is",
                joint.info.name, core::describe(event.cause), event.time,
                joint.velocity_stage ? "0 V to its motor" : "its servo holds its last target");
}

void log_supervisor_event(const core::SupervisorEvent& event,
                          const std::vector<std::string>& joint_names) {
  const std::string joint =
      event.joint < joint_names.size() ? joint_names[event.joint] : "every joint";
  spdlog::info("supervisor: {} at {:.3f} s (cycle {}): {}", joint, event.time, event.cycle,
               what_the_supervisor_did(event));
}

}  // namespace jointd::app
