// The shipped GuRoo HAL config with a test's changes, a configured sim backend, and the daemon's
// read-write-advance cycle. The PD hold is the tests' own (volts from position error): the real
// controllers live in plugins and are tested there.
#pragma once

#include <yaml-cpp/yaml.h>
#include <jointd/sim/sim_backend.hpp>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace jointd::sim::test {

inline const std::string kGurooConfig = JOINTD_SOURCE_DIR "/config/hal/guroo.yaml";

constexpr double kDegree = std::numbers::pi / 180;

class SimRig {
 public:
  // `edit` changes the `hal` node before the backend reads it; `backend` is the engine's.
  explicit SimRig(const std::function<void(YAML::Node& hal)>& edit = {},
                  std::unique_ptr<SimBackend> backend = make_sim_backend())
      : root_(YAML::LoadFile(kGurooConfig)), backend_(std::move(backend)) {
    YAML::Node hal = root_["hal"];
    if (edit) edit(hal);
    backend_->configure({root_["hal"], kGurooConfig});
    joints_.resize(backend_->joints().size());
    boards_.resize(backend_->board_count());
    feet_.resize(backend_->feet().size());
    frame_ = hal::StateFrame{0, joints_, boards_, {}, feet_};
    commands_.assign(joints_.size(), 0.0);
    backend_->read(frame_);
  }

  SimBackend& backend() { return *backend_; }
  const hal::StateFrame& frame() const { return frame_; }
  std::vector<double>& commands() { return commands_; }

  std::size_t joint(const std::string& name) const {
    const auto joints = backend_->joints();
    for (std::size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].name == name) return j;
    }
    throw std::out_of_range("no joint " + name);
  }

  void arm() {
    std::string why;
    if (!jointd::hal::arm_now(*backend_, why)) throw std::runtime_error(why);
  }

  // One period: write the commands, advance, read.
  void tick() {
    backend_->write({commands_});
    backend_->advance();
    backend_->read(frame_);
  }

  // Commands for a PD hold of `targets` (rad per joint): volts for DC motors from the measured
  // position and velocity, the target itself for servos.
  void hold(const std::vector<double>& targets, double volts_per_rad = 300,
            double volts_per_rad_per_s = 3) {
    const auto joints = backend_->joints();
    for (std::size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].actuator == hal::ActuatorKind::kServo) {
        commands_[j] = targets[j];
      } else {
        commands_[j] = volts_per_rad * (targets[j] - joints_[j].position) -
                       volts_per_rad_per_s * joints_[j].velocity;
      }
    }
  }

  // The paper's crouch (hip 22°, knee 35°, ankle 16° on the pitch axes), arms as configured.
  std::vector<double> crouch() const {
    std::vector<double> targets(joints_.size(), 0.0);
    for (std::size_t j = 0; j < joints_.size(); ++j) targets[j] = backend_->joint_angle(j);
    for (const char* side : {"l_", "r_"}) {
      targets[joint(std::string(side) + "hip_pitch")] = 22 * kDegree;
      targets[joint(std::string(side) + "knee_pitch")] = 35 * kDegree;
      targets[joint(std::string(side) + "ankle_pitch")] = 16 * kDegree;
    }
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const std::string& name = backend_->joints()[j].name;
      if (name.find("hip_yaw") != std::string::npos || name.find("roll") != std::string::npos ||
          name.find("spine") != std::string::npos) {
        targets[j] = 0;
      }
    }
    return targets;
  }

  double tilt() const { return std::hypot(frame_.base.roll, frame_.base.pitch); }

 private:
  YAML::Node root_;
  std::unique_ptr<SimBackend> backend_;
  std::vector<hal::JointState> joints_;
  std::vector<hal::BoardHealth> boards_;
  std::vector<hal::FootState> feet_;
  hal::StateFrame frame_;
  std::vector<double> commands_;
};

}  // namespace jointd::sim::test
