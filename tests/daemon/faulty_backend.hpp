// The mock backend with faults on demand, for tests that drive the control loop tick by tick:
// while `failing`, the `faulty` joint's samples are invalid and its commands do not reach the
// motor (a silent board); while `not_a_number`, its sample is valid but its velocity is NaN (a
// duplicated status gives Δt = 0); `pushed` moves its reading by that much (rad: someone moved the
// joint while the drives were off). Records the loop's last commands. Given feet, it has load
// cells too, level on the ground: each foot carries `foot_load` N, `toe_share` of it on its toes;
// without, the inner backend's feet are its.
#pragma once

#include <jointd/hal/backend.hpp>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace jointd::test {

class FaultyBackend final : public hal::Backend {
 public:
  // `inner` configured already: the command buffers are sized here, off the RT thread.
  FaultyBackend(hal::Backend& inner, std::size_t faulty, std::vector<hal::FootInfo> feet = {})
      : sent(inner.joints().size(), 0.0),
        inner_(inner),
        faulty_(faulty),
        commands_(sent),
        feet_(std::move(feet)) {}
  void configure(const settings::ConfigSource& config) override { inner_.configure(config); }
  std::span<const hal::JointInfo> joints() const override { return inner_.joints(); }
  std::size_t board_count() const override { return inner_.board_count(); }
  std::span<const hal::FootInfo> feet() const override {
    return feet_.empty() ? inner_.feet() : std::span<const hal::FootInfo>(feet_);
  }
  double period() const override { return inner_.period(); }
  void read(hal::StateFrame& out) noexcept override {
    inner_.read(out);
    hal::JointState& joint = out.joints[faulty_];
    if (failing) joint.valid = false;
    if (not_a_number) joint.velocity = std::numeric_limits<double>::quiet_NaN();
    joint.position += pushed;
    base_read = out.base;
    if (feet_.empty()) return;
    out.base.valid = true;
    for (std::size_t f = 0; f < feet_.size(); ++f) {
      hal::FootState& foot = out.feet[f];
      foot.valid = true;
      for (std::size_t c = 0; c < feet_[f].cells; ++c) {
        const bool toe = feet_[f].cell_position[c][0] > 0;
        foot.force[c] = foot_load / 2 * (toe ? toe_share : 1 - toe_share);
      }
    }
  }
  void write(const hal::CommandFrame& commands) noexcept override {
    std::copy(commands.commands.begin(), commands.commands.end(), sent.begin());
    std::copy(sent.begin(), sent.end(), commands_.begin());
    if (failing) commands_[faulty_] = 0;  // the silent board drives nothing
    faulty_command = commands_[faulty_];
    inner_.write(hal::CommandFrame{commands_});
  }
  void advance() noexcept override { inner_.advance(); }
  void request_arm() noexcept override { inner_.request_arm(); }
  void request_disarm() noexcept override { inner_.request_disarm(); }
  std::string arming_refusal() const override { return inner_.arming_refusal(); }
  hal::Drives drives() const noexcept override { return inner_.drives(); }

  bool failing = false;
  bool not_a_number = false;
  double pushed = 0;
  double faulty_command = 0;
  hal::BaseState base_read;  // the body's attitude as last read
  double foot_load = 150;    // N a foot
  double toe_share = 0.5;
  std::vector<double> sent;  // the loop's last commands

 private:
  hal::Backend& inner_;
  std::size_t faulty_;
  std::vector<double> commands_;
  std::vector<hal::FootInfo> feet_;
};

}  // namespace jointd::test
