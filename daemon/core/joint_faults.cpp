#include "core/joint_faults.hpp"

namespace jointd::core {

const char* describe(NonFinite cause) noexcept {
  switch (cause) {
    case NonFinite::kNone:
      return "nothing";
    case NonFinite::kMeasurement:
      return "measured state";
    case NonFinite::kDesired:
      return "desired state";
    case NonFinite::kCorrection:
      return "learned correction";
    case NonFinite::kMotorCommand:
      return "velocity loop's output";
  }
  return "value";
}

JointFaults::JointFaults(std::size_t joints)
    : trajectory_(joints, NonFinite::kNone),
      joint_loop_(joints, NonFinite::kNone),
      reported_(joints, NonFinite::kNone),
      events_(std::make_unique<rt::SpscRing<JointFaultEvent, 256>>()) {}

}  // namespace jointd::core
