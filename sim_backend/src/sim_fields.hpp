// The keys of `hal.sim`, declared once (settings/fields.hpp): their ranges, units and docs, for
// the reader (sim_config.cpp) and the reference (config_reference). The parameter structs are
// plain C++17 for the Simbody plant (sim_parameters.hpp), so their fields are declared here,
// beside them, as `declared_fields` overloads. Every physical parameter is required: the YAML is
// the one place it lives.
#pragma once

#include <jointd/settings/fields.hpp>

#include <array>
#include <cstdint>
#include <tuple>

#include "sim_parameters.hpp"

namespace jointd::sim {

inline constexpr double kHuge = 1e12;

// `hal.sim` itself: the model and the scenario.
struct SimSettings {
  int substeps = 0;
  double gravity = 0;
  bool fixed_base = false;
  double base_height = 0;
  std::uint64_t seed = 1;

  static constexpr auto fields() {
    using S = SimSettings;
    using settings::number;
    using settings::required;
    return std::tuple{
        required(number("substeps", &S::substeps, 1, 1000, "", "integration steps per period")),
        required(number("gravity", &S::gravity, 0, 100, "m/s²", "along -z")),
        settings::flag("fixed_base", &S::fixed_base,
                       "the pelvis pinned at base_height, level (a bench test)"),
        number("base_height", &S::base_height, -1e3, 1e3, "m",
               "the pinned pelvis above the floor; required with fixed_base: true, refused "
               "without"),
        number("seed", &S::seed, 0, 9e18, "",
               "of the encoder noise, the lost frames and the load cells' noise: same seed, same "
               "run"),
    };
  }
};

inline constexpr std::array kSimExtraKeys{
    settings::ExtraKey{"initial_posture", "map joint: rad", "each joint's 0 within its range",
                       "the joints' angles at the start"},
    settings::ExtraKey{"motor", "map", "", "every DC motor: `hal.sim.motor` below"},
    settings::ExtraKey{"servo", "map", "", "every position servo: `hal.sim.servo` below"},
    settings::ExtraKey{"joint_stop", "map", "", "the hard stops: `hal.sim.joint_stop` below"},
    settings::ExtraKey{"contact", "map", "", "feet against the floor: `hal.sim.contact` below"},
    settings::ExtraKey{"sensors", "map", "", "the boards' readings: `hal.sim.sensors` below"},
    settings::ExtraKey{"foot_sensors", "map", "ideal",
                       "the feet's load cells: `hal.sim.foot_sensors` below"},
    settings::ExtraKey{"can", "map", "", "the bus: `hal.sim.can` below"},
    settings::ExtraKey{"events", "list of maps", "[]",
                       "disturbances in time: `hal.sim.events[]` below"},
};

// `hal.sim.events[]`: each event's keys beside `type` and `at`, by type.
inline constexpr std::array kEventKeys{
    settings::ExtraKey{"type", "`payload`, `push`, `friction`", "required", "what happens"},
    settings::ExtraKey{"at", "s, ≥ 0", "required", "when, in simulated time"},
    settings::ExtraKey{"mass", "kg, 0 .. 10000", "required (payload)",
                       "payload: the mass, shared equally by the links; 0 removes it"},
    settings::ExtraKey{"links", "list of link names", "required (payload)",
                       "payload: the links that carry it"},
    settings::ExtraKey{"point", "[x, y, z] m, each -10 .. 10", "required (payload)",
                       "payload: where it sits in each link's frame"},
    settings::ExtraKey{"link", "a link name", "required (push)", "push: the link pushed"},
    settings::ExtraKey{"force", "[x, y, z] N, each -1e5 .. 1e5", "required (push)",
                       "push: world frame, at the link's centre of mass"},
    settings::ExtraKey{"duration", "s, > 0", "required (push)", "push: how long"},
    settings::ExtraKey{"static", "0 .. 10", "required (friction)",
                       "friction: the floor's new static coefficient"},
    settings::ExtraKey{"dynamic", "0 .. 10, at most static", "required (friction)",
                       "friction: the floor's new dynamic coefficient"},
};

constexpr auto declared_fields(const MotorParameters*) {
  using S = MotorParameters;
  using settings::number;
  using settings::positive;
  using settings::required;
  return std::tuple{
      required(
          positive("supply_voltage", &S::supply_voltage, 1000, "V", "the drive saturates here")),
      required(positive("torque_constant", &S::torque_constant, 10, "N·m/A",
                        "at the motor (equal to the back-EMF constant in V·s/rad)")),
      required(positive("resistance", &S::resistance, 1e4, "Ω", "armature")),
      required(positive("gear_ratio", &S::gear_ratio, 1e5, "", "motor turns per joint turn")),
      required(positive("gear_efficiency", &S::gear_efficiency, 1, "",
                        "output torque = efficiency · ratio · motor torque")),
      required(number("rotor_inertia", &S::rotor_inertia, 0, 1, "kg·m²",
                      "reflected to the joint as ratio² · this")),
      required(positive("current_limit", &S::current_limit, 1000, "A", "the board's driver")),
      required(
          number("viscous_friction", &S::viscous_friction, 0, 1e4, "N·m·s/rad", "at the joint")),
      required(number("coulomb_friction", &S::coulomb_friction, 0, 1e4, "N·m", "at the joint")),
      required(positive("coulomb_velocity", &S::coulomb_velocity, 1e3, "rad/s",
                        "the Coulomb term is smoothed as tanh(velocity / this)")),
  };
}

constexpr auto declared_fields(const ServoParameters*) {
  using S = ServoParameters;
  using settings::positive;
  using settings::required;
  return std::tuple{
      required(positive("stiffness", &S::stiffness, 1e6, "N·m/rad", "its internal loop's")),
      required(
          settings::number("damping", &S::damping, 0, 1e6, "N·m·s/rad", "its internal loop's")),
      required(positive("torque_limit", &S::torque_limit, 1e4, "N·m", "")),
      required(settings::number("reflected_inertia", &S::reflected_inertia, 0, 100, "kg·m²",
                                "its gear train seen at the joint")),
      required(
          positive("torque_per_amp", &S::torque_per_amp, 1e4, "N·m/A", "for the current reading")),
  };
}

constexpr auto declared_fields(const JointStopParameters*) {
  using S = JointStopParameters;
  using settings::required;
  return std::tuple{
      required(settings::number("stiffness", &S::stiffness, 0, kHuge, "N·m/rad", "")),
      required(settings::number("damping", &S::damping, 0, kHuge, "N·m·s/rad", "")),
  };
}

constexpr auto declared_fields(const ContactParameters*) {
  using S = ContactParameters;
  using settings::number;
  using settings::required;
  return std::tuple{
      required(number("floor_height", &S::floor_height, -1e3, 1e3, "m", "")),
      required(settings::positive("stiffness", &S::stiffness, kHuge, "Pa",
                                  "effective Hertz modulus of sphere and floor")),
      required(number("dissipation", &S::dissipation, 0, 1e3, "s/m", "Hunt–Crossley")),
      required(number("static_friction", &S::static_friction, 0, 10, "", "Stribeck")),
      required(number("dynamic_friction", &S::dynamic_friction, 0, 10, "",
                      "Stribeck; at most static_friction")),
      required(settings::positive("transition_velocity", &S::transition_velocity, 10, "m/s",
                                  "slip speed at which static friction is reached")),
  };
}

constexpr auto declared_fields(const SensorParameters*) {
  using S = SensorParameters;
  using settings::positive;
  using settings::required;
  return std::tuple{
      required(positive("encoder_lines", &S::encoder_lines, 1e7, "",
                        "per motor revolution; quadrature counts four edges per line")),
      required(positive("velocity_filter", &S::velocity_filter, 1, "",
                        "weight of the newest count difference in the velocity estimate")),
      required(positive("current_resolution", &S::current_resolution, 100, "A", "")),
      required(positive("servo_resolution", &S::servo_resolution, 1, "rad",
                        "the servo board's position reading")),
      settings::number("encoder_noise_deg", &S::encoder_noise, 0, 10, "°",
                       "σ of Gaussian noise on each encoder position reading",
                       settings::kRadiansPerDegree),
  };
}

constexpr auto declared_fields(const CanParameters*) {
  using S = CanParameters;
  using settings::number;
  using settings::required;
  return std::tuple{
      required(number("sensor_delay_ticks", &S::sensor_delay_ticks, 0, 1000, "ticks",
                      "a status frame reaches the daemon this many periods late")),
      required(number("command_latency_ticks", &S::command_latency_ticks, 0, 1000, "ticks",
                      "a command frame takes effect this many periods late")),
      required(number("frame_loss_probability", &S::frame_loss_probability, 0, 1, "",
                      "per frame, each direction")),
      required(number("stale_limit_ticks", &S::stale_limit_ticks, 0, 1000000, "ticks",
                      "a joint reads invalid after this many lost status frames")),
  };
}

}  // namespace jointd::sim
