#include <jointd/hal/joint_map.hpp>
#include <jointd/hal/mock_backend.hpp>
#include <jointd/settings/read_fields.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace jointd::hal {

namespace {

class MockBackend final : public Backend {
 public:
  void configure(const settings::ConfigSource& source) override {
    HalConfig config = parse_hal_config(source);
    const settings::ConfigReader mock = settings::ConfigReader(source)["mock"];
    MockSettings settings;
    settings::read_fields(mock, settings, kMockExtraKeys);
    speed_per_volt_ = settings.speed_per_volt;
    amps_per_volt_ = settings.amps_per_volt;
    period_ = config.period_s;
    lag_ = 1.0 - std::exp(-period_ / settings.time_constant_s);
    joints_ = std::move(config.joints);
    boards_ = config.boards;
    position_.assign(joints_.size(), 0.0);
    velocity_.assign(joints_.size(), 0.0);
    current_.assign(joints_.size(), 0.0);
    command_.assign(joints_.size(), 0.0);
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      position_[j] = std::clamp(0.0, joints_[j].position_min, joints_[j].position_max);
    }
    configure_feet(mock, settings);
    hold_servos();
    ticks_ = 0;
    configured_ = true;
  }

  std::span<const JointInfo> joints() const override { return joints_; }
  std::size_t board_count() const override { return boards_; }
  std::span<const FootInfo> feet() const override { return feet_; }
  double period() const override { return period_; }

  void request_arm() noexcept override {
    if (!configured_ || armed_) return;
    hold_servos();
    armed_ = true;
  }
  void request_disarm() noexcept override {
    armed_ = false;
    hold_servos();
  }
  std::string arming_refusal() const override {
    return configured_ ? "" : "mock backend not configured";
  }
  Drives drives() const noexcept override { return armed_ ? Drives::kArmed : Drives::kDisarmed; }

  void read(StateFrame& out) noexcept override {
    out.time = static_cast<double>(ticks_) * period_;
    const std::size_t joints = std::min(out.joints.size(), joints_.size());
    for (std::size_t j = 0; j < joints; ++j) {
      out.joints[j] = JointState{position_[j], velocity_[j], current_[j], true};
    }
    for (BoardHealth& board : out.boards) board = BoardHealth{true, armed_, 0, 0, 0};
    for (FootState& foot : out.feet) foot = standing_;
    out.base = BaseState{};
  }

  void write(const CommandFrame& commands) noexcept override {
    if (!armed_) return;
    const std::size_t joints = std::min(commands.commands.size(), joints_.size());
    for (std::size_t j = 0; j < joints; ++j) {
      const double limit = joints_[j].command_limit;
      command_[j] = std::clamp(commands.commands[j], -limit, limit);
    }
  }

  void advance() noexcept override {
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const JointInfo& joint = joints_[j];
      const double before = position_[j];
      double moved = 0;
      if (joint.actuator == ActuatorKind::kDcMotor) {
        const double volts = armed_ ? command_[j] : 0.0;  // disarmed: the bridge is open
        velocity_[j] += lag_ * (speed_per_volt_ * volts - velocity_[j]);
        current_[j] = armed_ ? amps_per_volt_ * (volts - velocity_[j] / speed_per_volt_) : 0.0;
        moved = before + velocity_[j] * period_;
      } else {
        const double target = std::clamp(command_[j], joint.position_min, joint.position_max);
        moved = before + lag_ * (target - before);
        velocity_[j] = (moved - before) / period_;
      }
      position_[j] = std::clamp(moved, joint.position_min, joint.position_max);
      if (position_[j] != moved) velocity_[j] = (position_[j] - before) / period_;
    }
    ++ticks_;
  }

 private:
  // No geometry, no contact: every cell of every foot carries an equal share of the weight.
  void configure_feet(const settings::ConfigReader& mock, const MockSettings& settings) {
    feet_.clear();
    standing_ = FootState{};
    const settings::ConfigReader names = mock["feet"];
    if (!names.defined()) return;
    const std::vector<std::string> declared = names.text_list();
    const std::size_t cells = settings.foot_cells;
    const double weight = settings.weight_n;
    for (const std::string& name : declared) {
      FootInfo foot;
      foot.name = foot.link = name;
      foot.cells = cells;
      foot.cell_limit = weight;
      feet_.push_back(std::move(foot));
    }
    standing_.valid = true;
    const double share =
        declared.empty() ? 0.0 : weight / static_cast<double>(declared.size() * cells);
    for (std::size_t c = 0; c < cells; ++c) standing_.force[c] = share;
  }

  // A servo's target starts where the servo is, so arming does not make it jump.
  void hold_servos() {
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      command_[j] = joints_[j].actuator == ActuatorKind::kServo ? position_[j] : 0.0;
    }
  }

  std::vector<JointInfo> joints_;
  std::vector<FootInfo> feet_;
  FootState standing_;  // every foot's reading
  std::size_t boards_ = 0;
  double period_ = 0;
  double lag_ = 0;
  double speed_per_volt_ = 0;
  double amps_per_volt_ = 0;
  std::vector<double> position_, velocity_, current_, command_;
  std::uint64_t ticks_ = 0;
  bool configured_ = false;
  bool armed_ = false;
};

}  // namespace

std::unique_ptr<Backend> make_mock_backend() {
  return std::make_unique<MockBackend>();
}

}  // namespace jointd::hal
