#include "mujoco_plant.hpp"

#include "mujoco_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace jointd::sim::mujoco {

namespace {

struct DataDeleter {
  void operator()(mjData* data) const noexcept { mj_deleteData(data); }
};
using DataPointer = std::unique_ptr<mjData, DataDeleter>;

BasePose pose_of(const mjtNum position[3], const mjtNum quaternion[4]) {
  mjtNum r[9];
  mju_quat2Mat(r, quaternion);
  BasePose pose;
  pose.position = {position[0], position[1], position[2]};
  pose.roll = std::atan2(r[7], r[8]);
  pose.pitch = std::asin(std::clamp(-r[6], -1.0, 1.0));
  pose.yaw = std::atan2(r[3], r[0]);
  return pose;
}

class MujocoPlant final : public Plant {
 public:
  explicit MujocoPlant(const SimConfig& config)
      : config_(config), robot_(compile_robot(config)), model_(*robot_.model) {
    data_.reset(mj_makeData(&model_));
    scratch_.reset(mj_makeData(&model_));
    for (const JointDrive& drive : config_.drives) {
      const int joint =
          mj_name2id(&model_, mjOBJ_JOINT, config_.robot.links[drive.link].joint.c_str());
      qpos_.push_back(model_.jnt_qposadr[joint]);
      dof_.push_back(model_.jnt_dofadr[joint]);
    }
    for (std::size_t link = 0; link < config_.robot.links.size(); ++link) {
      if (config_.robot.links[link].spheres.empty()) continue;
      feet_.push_back(robot_.sphere_geom[link]);
      sphere_normal_.emplace_back(robot_.sphere_geom[link].size(), 0.0);
    }
    geom_foot_.assign(static_cast<std::size_t>(model_.ngeom), {-1, -1});
    for (std::size_t f = 0; f < feet_.size(); ++f) {
      for (std::size_t k = 0; k < feet_[f].size(); ++k) {
        geom_foot_[static_cast<std::size_t>(feet_[f][k])] = {static_cast<int>(f),
                                                             static_cast<int>(k)};
      }
    }
    outputs_.resize(config_.drives.size());
  }

  void place(const std::vector<double>& joint_positions) override {
    mjData& d = *data_;
    mj_resetData(&model_, &d);
    for (std::size_t j = 0; j < qpos_.size(); ++j) d.qpos[qpos_[j]] = joint_positions[j];
    if (!config_.fixed_base && !feet_.empty()) {
      // Level the first foot, then lower the robot until its lowest sphere touches the floor.
      const int base = model_.jnt_qposadr[model_.body_jntadr[robot_.link_body.front()]];
      mju_zero(d.qpos + base, 3);
      mju_zero(d.qpos + base + 4, 3);
      d.qpos[base + 3] = 1;
      mj_kinematics(&model_, &d);
      const int foot = model_.geom_bodyid[feet_.front().front()];
      mjtNum level[9];
      mju_transpose(level, d.xmat + 9 * foot, 3, 3);
      mju_mat2Quat(d.qpos + base + 3, level);
      mj_kinematics(&model_, &d);
      double lowest = INFINITY;
      for (const std::vector<int>& geoms : feet_) {
        for (int g : geoms)
          lowest = std::min(lowest, d.geom_xpos[3 * g + 2] - model_.geom_size[3 * g]);
      }
      d.qpos[base + 2] = config_.contact.floor_height - lowest;
    }
    const std::vector<PlantDrive> off(config_.drives.size());
    actuate_all(off);
    mj_forward(&model_, &d);
    sample_outputs(off);
  }

  bool step(double dt, const std::vector<PlantDrive>& drives) noexcept override {
    mjData& d = *data_;
    model_.opt.timestep = dt / config_.substeps;
    const double start = d.time;
    for (int i = 0; i < config_.substeps; ++i) {
      actuate_all(drives);
      mj_step(&model_, &d);
      if (d.warning[mjWARN_BADQACC].number > 0 || d.warning[mjWARN_BADQPOS].number > 0 ||
          d.warning[mjWARN_BADQVEL].number > 0) {
        return false;
      }
      d.time = start + dt * (i + 1) / config_.substeps;
    }
    for (int k = 0; k < model_.nq; ++k) {
      if (!std::isfinite(d.qpos[k])) return false;
    }
    sample_outputs(drives);
    return true;
  }

  void carry_payload(std::size_t variant) noexcept override {
    for (std::size_t e = 0; e < robot_.payload_bodies.size(); ++e) {
      for (int body : robot_.payload_bodies[e]) {
        model_.body_mass[body] = e + 1 == variant ? robot_.payload_mass[e] : 0.0;
      }
    }
    mj_setConst(&model_, scratch_.get());  // as if compiled with the payload
  }

  void set_friction(double static_friction, double) noexcept override {
    for (int g = 0; g < model_.ngeom; ++g) model_.geom_friction[3 * g] = static_friction;
  }

  void set_push(std::size_t link, const Vec3& force) noexcept override {
    mjtNum* applied = data_->xfrc_applied + 6 * robot_.link_body[link];
    mju_zero(data_->xfrc_applied, 6 * model_.nbody);
    for (int a = 0; a < 3; ++a) applied[a] = force[static_cast<std::size_t>(a)];
  }

  double time() const noexcept override { return data_->time; }
  double joint_position(std::size_t joint) const noexcept override {
    return data_->qpos[qpos_[joint]];
  }
  double joint_velocity(std::size_t joint) const noexcept override {
    return data_->qvel[dof_[joint]];
  }
  double actuator_torque(std::size_t joint) const noexcept override {
    return outputs_[joint].torque;
  }
  double actuator_current(std::size_t joint) const noexcept override {
    return outputs_[joint].current;
  }

  // From the coordinates: the body poses MuJoCo holds are those of the last step's start.
  BasePose base() const noexcept override {
    const int body = robot_.link_body.front();
    if (config_.fixed_base) return pose_of(model_.body_pos + 3 * body, model_.body_quat + 4 * body);
    const int q = model_.jnt_qposadr[model_.body_jntadr[body]];
    return pose_of(data_->qpos + q, data_->qpos + q + 3);
  }

  double sphere_normal_force(std::size_t foot, std::size_t sphere) const noexcept override {
    return sphere_normal_[foot][sphere];
  }

  double total_mass() const noexcept override {
    double mass = 0;
    for (int b = 1; b < model_.nbody; ++b) mass += model_.body_mass[b];
    return mass;
  }

  std::array<double, 2> kinetic_and_potential_energy() const override {
    mjData& s = *scratch_;
    mju_copy(s.qpos, data_->qpos, model_.nq);
    mju_copy(s.qvel, data_->qvel, model_.nv);
    mj_fwdPosition(&model_, &s);
    mj_energyPos(&model_, &s);
    mj_energyVel(&model_, &s);
    return {s.energy[1], s.energy[0]};
  }

 private:
  // The shared laws at the present state: the torque through the joint's motor, and the law's
  // damping handed to MuJoCo, whose Euler step treats joint damping implicitly — the linearly
  // implicit step of the Simbody plant, in velocity. The motor carries the torque at the present
  // speed plus that damping's, so the net force is the law's.
  void actuate_all(const std::vector<PlantDrive>& drives) noexcept {
    mjData& d = *data_;
    for (std::size_t j = 0; j < qpos_.size(); ++j) {
      const double velocity = d.qvel[dof_[j]];
      const JointActuation act = actuate(config_, j, drives[j], d.qpos[qpos_[j]], velocity);
      model_.dof_damping[dof_[j]] = act.damping;
      d.ctrl[robot_.joint_actuator[j]] = act.torque + act.damping * velocity;
    }
  }

  // The actuators at the new state; the feet's normal forces from MuJoCo's contacts of the last
  // step (the solver's forces belong to a step: the state it started from, one substep back).
  void sample_outputs(const std::vector<PlantDrive>& drives) noexcept {
    const mjData& d = *data_;
    for (std::size_t j = 0; j < qpos_.size(); ++j) {
      outputs_[j] = actuate(config_, j, drives[j], d.qpos[qpos_[j]], d.qvel[dof_[j]]).drive;
    }
    for (std::vector<double>& foot : sphere_normal_) std::fill(foot.begin(), foot.end(), 0.0);
    for (int c = 0; c < d.ncon; ++c) {
      const mjContact& contact = d.contact[c];
      const int geom = contact.geom1 == robot_.floor_geom ? contact.geom2 : contact.geom1;
      const auto [foot, sphere] = geom_foot_[static_cast<std::size_t>(geom)];
      if (foot < 0) continue;
      mjtNum force[6];
      mj_contactForce(&model_, &d, c, force);
      sphere_normal_[static_cast<std::size_t>(foot)][static_cast<std::size_t>(sphere)] +=
          std::max(0.0, force[0]);
    }
  }

  const SimConfig config_;
  CompiledRobot robot_;
  mjModel& model_;
  DataPointer data_;
  DataPointer scratch_;                 // energies and payload constants, off the state's data
  std::vector<int> qpos_, dof_;         // per HAL joint
  std::vector<std::vector<int>> feet_;  // per foot (a link with spheres), its spheres' geoms
  std::vector<std::pair<int, int>> geom_foot_;  // per geom: foot and sphere, or -1
  std::vector<std::vector<double>> sphere_normal_;
  std::vector<ActuatorOutput> outputs_;
};

}  // namespace

std::unique_ptr<Plant> make_mujoco_plant(const SimConfig& config) {
  return std::make_unique<MujocoPlant>(config);
}

}  // namespace jointd::sim::mujoco
