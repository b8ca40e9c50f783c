// The actuator laws at one joint, with the derivatives the linearly implicit integrators need:
// one model of the motors, servos and stops that every plant (Simbody's, MuJoCo's) applies.
#pragma once

#include "sim_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace jointd::sim {

// What the boards drive a joint with over one period.
struct PlantDrive {
  double command = 0;    // V for a DC motor, rad target for a servo
  bool powered = false;  // false: the drive is off (open bridge, limp servo)
};

struct ActuatorOutput {
  double torque = 0;     // N·m at the joint
  double current = 0;    // A
  double damping = 0;    // -d torque / d velocity, >= 0
  double stiffness = 0;  // -d torque / d position, >= 0
};

// Reflected rotor inertia, the "armature" the joint carries: ratio² · rotor inertia.
inline double reflected_inertia(const MotorParameters& m) {
  return m.gear_ratio * m.gear_ratio * m.rotor_inertia;
}

// DC motor through its gearhead. Powered: the current follows the armature voltage through the
// resistance against the back-EMF (inductance is neglected: L/R is far below one period), limited
// by the driver; the output torque is efficiency · ratio · torque constant · current. Unpowered
// the bridge is open: no current, only friction. Friction is viscous plus tanh-smoothed Coulomb.
inline ActuatorOutput dc_motor(const MotorParameters& m, double volts, bool powered,
                               double velocity) {
  ActuatorOutput out;
  const double gain = m.gear_efficiency * m.gear_ratio * m.torque_constant;
  if (powered) {
    const double drive = std::clamp(volts, -m.supply_voltage, m.supply_voltage);
    const double back_emf = m.torque_constant * m.gear_ratio * velocity;
    const double current = (drive - back_emf) / m.resistance;
    out.current = std::clamp(current, -m.current_limit, m.current_limit);
    if (out.current == current)
      out.damping = gain * m.torque_constant * m.gear_ratio / m.resistance;
  }
  const double slip = std::tanh(velocity / m.coulomb_velocity);
  out.torque = gain * out.current - m.viscous_friction * velocity - m.coulomb_friction * slip;
  out.damping += m.viscous_friction + m.coulomb_friction / m.coulomb_velocity * (1 - slip * slip);
  return out;
}

// Position servo: a saturated PD toward its target; unpowered it is limp.
inline ActuatorOutput servo(const ServoParameters& s, double target, bool powered, double position,
                            double velocity) {
  ActuatorOutput out;
  if (!powered) return out;
  const double torque = s.stiffness * (target - position) - s.damping * velocity;
  out.torque = std::clamp(torque, -s.torque_limit, s.torque_limit);
  if (out.torque == torque) {
    out.damping = s.damping;
    out.stiffness = s.stiffness;
  }
  out.current = out.torque / s.torque_per_amp;
  return out;
}

// The hard stop beyond a joint limit: a stiff spring-damper that acts only past the limit.
inline ActuatorOutput joint_stop(const JointStopParameters& p, double lower, double upper,
                                 double position, double velocity) {
  ActuatorOutput out;
  const double past =
      position > upper ? position - upper : (position < lower ? position - lower : 0);
  if (past == 0) return out;
  out.torque = -p.stiffness * past - p.damping * velocity;
  out.damping = p.damping;
  out.stiffness = p.stiffness;
  return out;
}

// The joint's inertia beyond its links: the motor's reflected rotor or the servo's gear train.
inline double joint_armature(const SimConfig& config, std::size_t joint) {
  return config.drives[joint].motor ? reflected_inertia(config.motor)
                                    : config.servo.reflected_inertia;
}

// A joint's actuator and its hard stop together, as every plant applies them.
struct JointActuation {
  ActuatorOutput drive;  // the motor's or servo's own: the torque and current the plant reports
  double torque = 0;     // N·m, drive and stop
  double damping = 0;    // -d torque / d velocity
  double stiffness = 0;  // -d torque / d position
};

inline JointActuation actuate(const SimConfig& config, std::size_t joint, const PlantDrive& in,
                              double position, double velocity) {
  const JointDrive& drive = config.drives[joint];
  const LinkDescription& link = config.robot.links[drive.link];
  JointActuation out;
  out.drive = drive.motor ? dc_motor(config.motor, in.command, in.powered, velocity)
                          : servo(config.servo, in.command, in.powered, position, velocity);
  const ActuatorOutput stop =
      link.limited ? joint_stop(config.joint_stop, link.lower, link.upper, position, velocity)
                   : ActuatorOutput{};
  out.torque = out.drive.torque + stop.torque;
  out.damping = out.drive.damping + stop.damping;
  out.stiffness = out.drive.stiffness + stop.stiffness;
  return out;
}

}  // namespace jointd::sim
