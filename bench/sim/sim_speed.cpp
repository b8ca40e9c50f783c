// sim_speed: how fast the simulated GuRoo runs. Simulated seconds per CPU second of the robot
// standing and crouching in jointd's sim backend (Simbody) and its mujoco backend (MuJoCo), both
// through the HAL as the daemon drives them, and of the same URDF in raw MuJoCo 2.2.2 (no boards,
// no load cells) at the same 250 Hz control rate with the same motor laws and PD, side by side,
// with each one's speed as a ratio of Simbody's, measured in the same run. --accuracy adds the
// step-size study: the crouch at 1, 2, 4 and 8 substeps against 32.
//
// Speeds are simulated seconds per second of this thread's CPU time, which is what wall time would
// be on an idle core: the project's machines are shared and a wall clock there mostly measures the
// neighbours. The wall-clock figure is printed beside it.
//
//   sim_speed [--accuracy] [--seconds S] [config/hal/guroo.yaml]
#include <mujoco/mujoco.h>
#include <yaml-cpp/yaml.h>
#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/sim/mujoco_backend.hpp>
#include <jointd/sim/sim_backend.hpp>

#include "actuators.hpp"
#include "mujoco_model.hpp"
#include "sim_config.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <time.h>

namespace {

using namespace jointd;
using Clock = std::chrono::steady_clock;

double cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// Simulated seconds per CPU second and per wall second since `cpu` and `wall` were taken.
struct Stopwatch {
  double cpu = cpu_seconds();
  Clock::time_point wall = Clock::now();
  std::pair<double, double> speeds(double simulated) const {
    return {simulated / (cpu_seconds() - cpu),
            simulated / std::chrono::duration<double>(Clock::now() - wall).count()};
  }
};

constexpr double kDegree = std::numbers::pi / 180;
constexpr double kVoltsPerRad = 300;  // the PD hold of the tests
constexpr double kVoltsPerRadPerS = 3;
constexpr int kRepeats = 3;  // each figure is the median of three runs
// MuJoCo's Euler step: 1 ms as in the MuJoCo probe of issue 3, and 2 ms, the sim backend's step.
constexpr double kMujocoSteps[] = {0.001, 0.002};

enum class Task { kStand, kCrouch };

const char* name_of(Task task) {
  return task == Task::kStand ? "stand" : "crouch 1 Hz";
}

// Joint targets over time: the configured rest posture, or a 1 Hz cycle from it down to the
// paper's crouch (hip 22°, knee 35°, ankle 16°) and back.
class Targets {
 public:
  Targets(std::span<const hal::JointInfo> joints, const std::vector<double>& rest) : rest_(rest) {
    crouch_ = rest;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const std::string& name = joints[j].name;
      if (name.ends_with("hip_pitch")) crouch_[j] = 22 * kDegree;
      if (name.ends_with("knee_pitch")) crouch_[j] = 35 * kDegree;
      if (name.ends_with("ankle_pitch")) crouch_[j] = 16 * kDegree;
    }
  }
  double at(Task task, std::size_t joint, double t) const {
    if (task == Task::kStand) return rest_[joint];
    const double depth = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * t);
    return rest_[joint] + depth * (crouch_[joint] - rest_[joint]);
  }

 private:
  std::vector<double> rest_, crouch_;
};

struct Run {
  double speed = 0;                  // simulated s per CPU s
  double wall_speed = 0;             // simulated s per wall s
  double lowest = 0, highest = 0;    // pelvis height, m
  std::vector<double> knee, height;  // per period, for the accuracy study
};

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

// --- jointd's sim and mujoco backends, driven through the HAL --------------------------------

enum class Engine { kSimbody, kMujoco };

class BackendRig {
 public:
  BackendRig(const std::string& file, int substeps, Engine engine = Engine::kSimbody)
      : root_(YAML::LoadFile(file)), file_(file), engine_(engine) {
    root_["hal"]["backend"] = engine == Engine::kSimbody ? "sim" : "mujoco";
    if (substeps > 0) root_["hal"]["sim"]["substeps"] = substeps;
  }

  Run run(Task task, double seconds, bool trace) {
    const auto backend =
        engine_ == Engine::kSimbody ? sim::make_sim_backend() : sim::make_mujoco_backend();
    backend->configure({root_["hal"], file_});
    const auto joints = backend->joints();
    std::vector<hal::JointState> states(joints.size());
    std::vector<hal::BoardHealth> boards(backend->board_count());
    hal::StateFrame frame{0, states, boards, {}, {}};
    std::vector<double> rest(joints.size()), commands(joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j) rest[j] = backend->joint_angle(j);
    const Targets targets(joints, rest);
    const std::size_t knee = index_of(joints, "l_knee_pitch");
    std::string why;
    if (!jointd::hal::arm_now(*backend, why)) throw std::runtime_error(why);
    backend->read(frame);
    Run result;
    result.lowest = result.highest = frame.base.height;
    const long periods = std::lround(seconds / backend->period());
    const Stopwatch stopwatch;
    for (long k = 0; k < periods; ++k) {
      for (std::size_t j = 0; j < joints.size(); ++j) {
        const double target = targets.at(task, j, frame.time);
        commands[j] = joints[j].actuator == hal::ActuatorKind::kServo
                          ? target
                          : kVoltsPerRad * (target - states[j].position) -
                                kVoltsPerRadPerS * states[j].velocity;
      }
      backend->write({commands});
      backend->advance();
      backend->read(frame);
      result.lowest = std::min(result.lowest, frame.base.height);
      result.highest = std::max(result.highest, frame.base.height);
      if (trace) {
        result.knee.push_back(backend->joint_angle(knee));
        result.height.push_back(frame.base.height);
      }
    }
    std::tie(result.speed, result.wall_speed) = stopwatch.speeds(seconds);
    return result;
  }

  static std::size_t index_of(std::span<const hal::JointInfo> joints, std::string_view name) {
    for (std::size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].name == name) return j;
    }
    throw std::runtime_error("no joint " + std::string(name));
  }

 private:
  YAML::Node root_;
  std::string file_;
  Engine engine_;
};

// --- the same URDF in MuJoCo ------------------------------------------------------------------

class MujocoRig {
 public:
  MujocoRig(const std::string& file, double step) : step_(step) {
    const YAML::Node root = YAML::LoadFile(file);
    const settings::ConfigSource source{root["hal"], file};
    hal_ = hal::parse_hal_config(source);
    config_ = sim::parse_sim_config(settings::ConfigReader(source), hal_);
    // The model the mujoco backend steps, without its boards, load cells and laws' damping.
    model_ = sim::mujoco::compile_robot(config_).model.release();
    for (const hal::JointInfo& joint : hal_.joints) {
      const int id = mj_name2id(model_, mjOBJ_JOINT, joint.name.c_str());
      if (id < 0) throw std::runtime_error("MuJoCo has no joint " + joint.name);
      qpos_.push_back(model_->jnt_qposadr[id]);
      dof_.push_back(model_->jnt_dofadr[id]);
      const bool motor = joint.actuator == hal::ActuatorKind::kDcMotor;
      model_->dof_armature[dof_.back()] =
          motor ? sim::reflected_inertia(config_.motor) : config_.servo.reflected_inertia;
    }
    model_->opt.timestep = step;
    model_->opt.integrator = mjINT_EULER;
    model_->opt.gravity[2] = -config_.gravity;
  }
  ~MujocoRig() { mj_deleteModel(model_); }
  MujocoRig(const MujocoRig&) = delete;
  MujocoRig& operator=(const MujocoRig&) = delete;

  Run run(Task task, double seconds) {
    mjData* data = mj_makeData(model_);
    place(data);
    const Targets targets(hal_.joints, config_.initial_posture);
    const int substeps = static_cast<int>(std::lround(hal_.period_s / step_));
    const long periods = std::lround(seconds / hal_.period_s);
    std::vector<double> commands(hal_.joints.size());
    Run result;
    result.lowest = result.highest = data->qpos[2];
    const Stopwatch stopwatch;
    for (long k = 0; k < periods; ++k) {
      const double t = static_cast<double>(k) * hal_.period_s;
      for (std::size_t j = 0; j < commands.size(); ++j) {
        const double target = targets.at(task, j, t);
        commands[j] = hal_.joints[j].actuator == hal::ActuatorKind::kServo
                          ? target
                          : std::clamp(kVoltsPerRad * (target - data->qpos[qpos_[j]]) -
                                           kVoltsPerRadPerS * data->qvel[dof_[j]],
                                       -hal_.joints[j].command_limit, hal_.joints[j].command_limit);
      }
      for (int s = 0; s < substeps; ++s) {
        for (std::size_t j = 0; j < commands.size(); ++j) {
          const double q = data->qpos[qpos_[j]], v = data->qvel[dof_[j]];
          data->qfrc_applied[dof_[j]] =
              hal_.joints[j].actuator == hal::ActuatorKind::kDcMotor
                  ? sim::dc_motor(config_.motor, commands[j], true, v).torque
                  : sim::servo(config_.servo, commands[j], true, q, v).torque;
        }
        mj_step(model_, data);
      }
      const double height = data->qpos[2] - config_.contact.floor_height;
      result.lowest = std::min(result.lowest, height);
      result.highest = std::max(result.highest, height);
    }
    std::tie(result.speed, result.wall_speed) = stopwatch.speeds(seconds);
    mj_deleteData(data);
    return result;
  }

 private:
  // As the sim backend does: the rest posture, the left foot level, the lowest sphere on the floor.
  void place(mjData* data) const {
    for (std::size_t j = 0; j < qpos_.size(); ++j)
      data->qpos[qpos_[j]] = config_.initial_posture[j];
    mj_kinematics(model_, data);
    const int foot = mj_name2id(model_, mjOBJ_BODY, "l_foot");
    double level[9], quat[4];
    mju_transpose(level, data->xmat + 9 * foot, 3, 3);
    mju_mat2Quat(quat, level);
    mju_copy(data->qpos + 3, quat, 4);
    mj_kinematics(model_, data);
    double lowest = 1e9;
    for (int g = 0; g < model_->ngeom; ++g) {
      if (model_->geom_type[g] != mjGEOM_SPHERE) continue;
      lowest = std::min(lowest, data->geom_xpos[3 * g + 2] - model_->geom_size[3 * g]);
    }
    data->qpos[2] += config_.contact.floor_height - lowest;
    mj_forward(model_, data);
  }

  double step_;
  hal::HalConfig hal_;
  sim::SimConfig config_;
  mjModel* model_ = nullptr;
  std::vector<int> qpos_, dof_;
};

template <class Measure>
Run median_of(Measure measure) {
  std::vector<Run> runs;
  std::vector<double> speeds, wall_speeds;
  for (int r = 0; r < kRepeats; ++r) {
    runs.push_back(measure());
    speeds.push_back(runs.back().speed);
    wall_speeds.push_back(runs.back().wall_speed);
  }
  Run result = runs.front();
  result.speed = median(speeds);
  result.wall_speed = median(wall_speeds);
  return result;
}

void accuracy_study(const std::string& file, double seconds) {
  std::printf("\nstep-size study: %s, %.0f s, against 32 substeps (0.125 ms)\n",
              name_of(Task::kCrouch), seconds);
  std::printf("%-10s %-9s %-22s %-24s\n", "substeps", "step", "max knee error (deg)",
              "max pelvis error (mm)");
  const Run reference = BackendRig(file, 32).run(Task::kCrouch, seconds, true);
  for (int substeps : {1, 2, 4, 8}) {
    const Run run = BackendRig(file, substeps).run(Task::kCrouch, seconds, true);
    double knee = 0, height = 0;
    for (std::size_t k = 0; k < run.knee.size(); ++k) {
      knee = std::max(knee, std::abs(run.knee[k] - reference.knee[k]));
      height = std::max(height, std::abs(run.height[k] - reference.height[k]));
    }
    std::printf("%-10d %-9s %-22.4f %-24.4f\n", substeps,
                (std::to_string(4.0 / substeps).substr(0, 4) + " ms").c_str(), knee / kDegree,
                height * 1000);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string file = JOINTD_SOURCE_DIR "/config/hal/guroo.yaml";
  double seconds = 10;
  bool accuracy = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--accuracy") {
      accuracy = true;
    } else if (arg == "--seconds" && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else {
      file = arg;
    }
  }
  try {
    std::printf(
        "GuRoo, 21 joints and a free base, foot contact, PD at 250 Hz; %.0f s per run, "
        "median of %d runs\n",
        seconds, kRepeats);
    std::printf("simulated s per CPU s (per wall s in brackets); pelvis height range\n");
    std::printf("%-12s | %-30s | %-7s | %-38s | %s\n", "task", "engine", "step",
                "speed (wall)   pelvis height", "speed / Simbody's");
    auto row = [](const char* task, const char* engine, const char* step, const Run& run,
                  double reference) {
      std::printf("%-12s | %-30s | %-7s | %6.1fx (%5.1fx)  %.3f..%.3f m | %.2f\n", task, engine,
                  step, run.speed, run.wall_speed, run.lowest, run.highest, run.speed / reference);
    };
    for (Task task : {Task::kStand, Task::kCrouch}) {
      const Run simbody = median_of([&] { return BackendRig(file, 0).run(task, seconds, false); });
      row(name_of(task), "jointd sim (Simbody 3.7)", "2 ms", simbody, simbody.speed);
      const Run through_hal =
          median_of([&] { return BackendRig(file, 0, Engine::kMujoco).run(task, seconds, false); });
      row("", "jointd mujoco (MuJoCo 2.2.2)", "2 ms", through_hal, simbody.speed);
      for (double step : kMujocoSteps) {
        MujocoRig mujoco(file, step);
        const Run other = median_of([&] { return mujoco.run(task, seconds); });
        row("", "MuJoCo 2.2.2 raw (Euler)",
            (std::to_string(std::lround(step * 1000)) + " ms").c_str(), other, simbody.speed);
      }
    }
    if (accuracy) accuracy_study(file, seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_speed: %s\n", e.what());
    return 1;
  }
  return 0;
}
