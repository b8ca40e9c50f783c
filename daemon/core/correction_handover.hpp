// The hand-over of the learned correction at a switch of motion: the learners take the new
// motion's tables (core/motion_tables.hpp) between two trajectory ticks, so each joint's
// correction c would step from the old table's value to the new one's. Instead the difference
// at the first tick on the new table is carried and faded out along a quintic (zero slope at both
// ends) over the switch blend, so q_des + c never steps; from the new motion's cycle 0 on, c is
// the new table's alone. Nothing learns during the blend, so what the learners see is untouched.
// Preallocated at construction; the rest is [RT].
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <jointd/controller_abi.h>

namespace jointd::core {

class CorrectionHandover {
 public:
  // `ticks`: trajectory ticks of the fade, the switch blend's.
  CorrectionHandover(std::size_t joints, std::uint32_t ticks);

  // [RT] The tables were just switched; `signals` hold the corrections applied this tick.
  void start(std::span<const jointd_joint_signals> signals) noexcept;
  // [RT] Joint `joint`'s correction this tick, from its stages' `correction`.
  double apply(std::size_t joint, double correction) noexcept;
  // [RT] After every joint's tick.
  void advance() noexcept {
    if (tick_ < ticks_) ++tick_;
  }

 private:
  std::vector<double> from_;    // the correction applied at the switch
  std::vector<double> offset_;  // from_ - the new table's first correction
  std::vector<bool> measured_;  // offset_ known
  std::uint32_t ticks_;
  std::uint32_t tick_;  // of the fade; ticks_ when none
};

}  // namespace jointd::core
