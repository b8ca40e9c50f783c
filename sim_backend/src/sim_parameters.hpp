// The parameters of the simulated GuRoo, as parsed from `hal.sim` (sim_config.hpp). Plain C++17:
// the Simbody plant includes it, and Simbody 3.7's headers do not compile as C++20.
#pragma once

#include "robot_description.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace jointd::sim {

struct MotorParameters {       // every dc_motor joint: a Maxon RE32-class motor with a planetary
                               // gearhead
  double supply_voltage = 0;   // V, the drive saturates here
  double torque_constant = 0;  // N·m/A at the motor (equal to the back-EMF constant in V·s/rad)
  double resistance = 0;       // Ω, armature
  double gear_ratio = 0;
  double gear_efficiency = 0;   // output torque = efficiency · ratio · motor torque
  double rotor_inertia = 0;     // kg·m², reflected to the joint as ratio² · this
  double current_limit = 0;     // A, the board's driver
  double viscous_friction = 0;  // N·m·s/rad at the joint
  double coulomb_friction = 0;  // N·m at the joint
  double coulomb_velocity = 0;  // rad/s: the Coulomb term is smoothed as tanh(velocity / this)
};

struct ServoParameters {         // every servo joint: a position servo with its own internal loop
  double stiffness = 0;          // N·m/rad
  double damping = 0;            // N·m·s/rad
  double torque_limit = 0;       // N·m
  double reflected_inertia = 0;  // kg·m², its gear train seen at the joint
  double torque_per_amp = 0;     // N·m/A, for the current reading
};

struct JointStopParameters {  // the hard stops at the model's joint limits
  double stiffness = 0;       // N·m/rad
  double damping = 0;         // N·m·s/rad
};

struct ContactParameters {  // foot spheres against the floor: Hunt–Crossley with Stribeck friction
  double floor_height = 0;  // m
  double stiffness = 0;     // Pa, effective Hertz modulus of sphere and floor
  double dissipation = 0;   // s/m, Hunt–Crossley
  double static_friction = 0;
  double dynamic_friction = 0;
  double transition_velocity = 0;  // m/s, slip speed at which static friction is reached
};

struct SensorParameters {         // what the board firmware measures
  double encoder_lines = 0;       // per motor revolution; quadrature counts four edges per line
  double velocity_filter = 0;     // weight of the newest count difference in the velocity estimate
  double current_resolution = 0;  // A
  double servo_resolution = 0;    // rad, the servo board's position reading
  double encoder_noise = 0;       // rad, σ of Gaussian noise on each encoder position reading
};

struct CanParameters {                // the bus between daemon and boards
  int sensor_delay_ticks = 0;         // a status frame reaches the daemon this many periods late
  int command_latency_ticks = 0;      // a command frame takes effect this many periods late
  double frame_loss_probability = 0;  // per frame, each direction
  int stale_limit_ticks = 0;          // a joint reads invalid after this many lost status frames
};

struct PayloadEvent {
  double mass = 0;                 // kg in total, shared equally by the links; 0 removes it
  std::vector<std::size_t> links;  // model link indices
  Vec3 point{};                    // m, where it sits in each link's frame
};

struct PushEvent {
  std::size_t link = 0;  // model link index
  Vec3 force{};          // N, world frame, at the link's centre of mass
  double duration = 0;   // s
};

struct FrictionEvent {
  double static_friction = 0;
  double dynamic_friction = 0;
};

enum class EventKind : std::uint8_t { kPayload, kPush, kFriction };

struct SimEvent {
  EventKind kind = EventKind::kPayload;
  double at = 0;  // s
  PayloadEvent payload;
  PushEvent push;
  FrictionEvent friction;
};

struct JointDrive {      // one HAL joint as the plant sees it
  std::size_t link = 0;  // the model link its joint moves
  bool motor = true;     // DC motor (volts) or servo (position target)
};

struct SimConfig {
  RobotDescription robot;
  std::vector<JointDrive> drives;       // per HAL joint, in the joint map's order
  int substeps = 0;                     // integration steps per period
  double gravity = 0;                   // m/s², along -z
  bool fixed_base = false;              // pelvis pinned at base_height, level
  double base_height = 0;               // m above the floor
  std::vector<double> initial_posture;  // per HAL joint, rad
  MotorParameters motor;
  ServoParameters servo;
  JointStopParameters joint_stop;
  ContactParameters contact;
  SensorParameters sensors;
  CanParameters can;
  std::vector<SimEvent> events;  // sorted by time
  std::uint64_t seed = 1;
};

}  // namespace jointd::sim
