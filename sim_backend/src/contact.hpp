// A contact sphere against the floor: Hunt–Crossley normal force on a Hertz spring and Stribeck
// friction regularised near zero slip (the law of Simbody's HuntCrossleyForce), with the
// derivatives the linearly implicit integrator needs.
#pragma once

#include "sim_parameters.hpp"

#include <algorithm>
#include <cmath>

namespace jointd::sim {

struct ContactForce {
  Vec3 force{};                 // N, world frame, at the contact point
  double normal_damping = 0;    // -d normal force / d normal velocity
  double normal_stiffness = 0;  // -d normal force / d height
  double slip_damping = 0;      // friction force / slip speed (a secant, >= 0)
};

// `penetration` > 0 is the overlap of sphere and floor (m); `velocity` is the world velocity of
// the body point at the contact.
inline ContactForce sphere_on_floor(const ContactParameters& p, double radius, double penetration,
                                    const Vec3& velocity) {
  ContactForce out;
  if (penetration <= 0) return out;
  const double hertz = 4.0 / 3.0 * p.stiffness * std::sqrt(radius);
  const double spring = hertz * penetration * std::sqrt(penetration);
  const double closing = -velocity[2];
  const double normal = spring * (1 + 1.5 * p.dissipation * closing);
  if (normal <= 0) return out;  // the floor pulls nothing
  out.normal_damping = 1.5 * p.dissipation * spring;
  out.normal_stiffness = 1.5 * hertz * std::sqrt(penetration) * (1 + 1.5 * p.dissipation * closing);

  const double slip = std::hypot(velocity[0], velocity[1]);
  const double ratio = slip / p.transition_velocity;
  // mu(slip) = min(ratio, 1) · (mu_d + 2 (mu_s - mu_d) / (1 + ratio²)): 0 at rest, mu_s at the
  // transition velocity, falling to mu_d beyond it.
  const double shape =
      p.dynamic_friction + 2 * (p.static_friction - p.dynamic_friction) / (1 + ratio * ratio);
  out.slip_damping =
      slip > 0 ? normal * std::min(ratio, 1.0) * shape / slip
               : normal * (2 * p.static_friction - p.dynamic_friction) / p.transition_velocity;
  out.force = {-out.slip_damping * velocity[0], -out.slip_damping * velocity[1], normal};
  return out;
}

}  // namespace jointd::sim
