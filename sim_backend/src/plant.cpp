// Why our own step rather than a Simbody Integrator:
//  - Reflected rotor inertia (N²·J ≈ 0.16 kg·m² per DC joint, far above a foot's own inertia)
//    belongs on the diagonal of the joint-space mass matrix. Simbody has no joint armature; lumping
//    it into the child body adds spurious inertia whenever the parent turns. Here it is exact.
//  - The stiff forces (back-EMF damping, contact springs and dampers, Coulomb and friction
//    regularisation, servo gains, joint stops) enter a linearly implicit Euler step: their
//    derivatives join the mass matrix, so a 2 ms step is stable where explicit methods need far
//    smaller, error-controlled ones.
//  - Fixed steps make runs bit-identical and their cost predictable.
// Simbody supplies the model, its position kinematics (realize to Position) and N(q) for the
// quaternion. The mass matrix (composite rigid bodies) and the transposed Jacobian products are
// ours, so a step allocates nothing; so is the velocity pass (body velocities, velocity-dependent
// inertial forces), which is Simbody's arithmetic done here, without realize(Velocity)'s generic
// per-body overhead, twice a substep. The constructor checks all three against Simbody's own.
#include "simbody_plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace jointd::sim::simbody {

namespace {

double power(const SpatialVec& motion, const SpatialVec& force) {
  return SimTK::dot(motion[0], force[0]) + SimTK::dot(motion[1], force[1]);
}

// A small dense Cholesky factorisation in place, for the system matrix of one step.
bool cholesky(std::vector<double>& a, int n) noexcept {
  for (int j = 0; j < n; ++j) {
    double d = a[j * n + j];
    for (int k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    a[j * n + j] = d;
    for (int i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (int k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / d;
    }
  }
  return true;
}

void cholesky_solve(const std::vector<double>& l, int n, std::vector<double>& x) noexcept {
  for (int i = 0; i < n; ++i) {
    double s = x[i];
    for (int k = 0; k < i; ++k) s -= l[i * n + k] * x[k];
    x[i] = s / l[i * n + i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (int k = i + 1; k < n; ++k) s -= l[k * n + i] * x[k];
    x[i] = s / l[i * n + i];
  }
}

// Simbody's gyroscopic force b on a body turning at w
// (RigidBodyNode::calcJointIndependentKinematicsVel).
SpatialVec gyroscopic_force(const SimTK::SpatialInertia& inertia, const SimTK::Vec3& w) {
  return inertia.getMass() *
         SpatialVec(w % (inertia.getUnitInertia() * w), w % (w % inertia.getMassCenter()));
}

}  // namespace

void SimbodyPlant::Impl::kinematics(const Model& m) noexcept {
  const SimTK::State& s = m.state;
  const std::size_t links = pose.size();
  for (std::size_t i = 0; i < links; ++i) {
    pose[i] = m.bodies[i].getBodyTransform(s);
    const SimTK::Rotation& r = pose[i].R();
    const LinkMass& mass = m.links[i];
    const SimTK::Vec3 com = pose[i].p() + r * mass.com;
    composite[i].mass = mass.mass;
    composite[i].first_moment = mass.mass * com;
    composite[i].rotational = r * mass.inertia_com * ~r + mass.mass * point_inertia(com);
  }
  for (std::size_t i = links; i-- > 1;) {
    composite[static_cast<std::size_t>(parent[i])] += composite[i];
  }
  for (std::size_t i = 0; i < links; ++i) {
    const int u0 = first_u[i];
    const SimTK::Vec3& origin = pose[i].p();
    if (count_u[i] == 6) {  // Free: angular velocity, then origin velocity, both in the world
      for (int k = 0; k < 3; ++k) {
        SimTK::Vec3 unit(0);
        unit[k] = 1;
        motion[static_cast<std::size_t>(u0 + k)] = SpatialVec(unit, origin % unit);
        motion[static_cast<std::size_t>(u0 + 3 + k)] = SpatialVec(SimTK::Vec3(0), unit);
      }
    } else if (count_u[i] == 1) {
      const SimTK::Vec3 axis = pose[i].R() * to_simtk(config.robot.links[i].axis);
      motion[static_cast<std::size_t>(u0)] = SpatialVec(axis, origin % axis);
    }
  }
  // Simbody's position-stage terms of its velocity pass: the shift from the parent's origin
  // R_GP·p_PB and a Pin's axis H_PB_G = R_GP·R_PF·z, each as Simbody forms them (X_FM and X_MB
  // add no translation to p_PB = p_PF here, exact zeros).
  for (std::size_t i = 0; i < links; ++i) {
    inertia_in_ground[i] = m.bodies[i].getBodySpatialInertiaInGround(s);
    if (parent[i] < 0) continue;
    const SimTK::Rotation& parent_rotation = pose[static_cast<std::size_t>(parent[i])].R();
    inboard_shift[i] = parent_rotation * inboard_origin[i];
    joint_axis[i] = parent_rotation * inboard_z[i];
  }
}

// Simbody's expressions term for term, less the terms that are exact zeros for a Pin, a Weld and a
// Free base (a Pin's H_FM and H_MB_F translations, every HDot_FM; a Free's HDot and a Ground
// parent's motion): adding an exact zero changes no bit, which check_velocity_kinematics() tests.
void SimbodyPlant::Impl::velocity_kinematics(const Model& m) noexcept {
  const SimTK::Vector& u = m.state.getU();
  const SpatialVec rest(SimTK::Vec3(0), SimTK::Vec3(0));
  for (std::size_t i = 0; i < pose.size(); ++i) {
    const bool rooted = parent[i] < 0;
    const SpatialVec& parent_velocity =
        rooted ? rest : body_velocity[static_cast<std::size_t>(parent[i])];
    const SpatialVec& parent_coriolis =
        rooted ? rest : coriolis[static_cast<std::size_t>(parent[i])];
    const SimTK::Vec3& w_parent = parent_velocity[0];
    const SimTK::Vec3& v_parent = parent_velocity[1];
    const int u0 = first_u[i];
    if (count_u[i] == 6) {
      free_base_velocity(m, i);
      continue;
    }
    SpatialVec velocity = rest;      // a Weld on Ground
    SimTK::Vec3 across_rate_dot(0);  // VD_PB_G's angular part; its linear part is zero
    if (!rooted) {
      velocity = SpatialVec(w_parent, v_parent + w_parent % inboard_shift[i]);  // ~Phi · V_GP
      if (count_u[i] == 1) {
        const double rate = u[u0];
        velocity[0] += joint_axis[i] * rate;  // + H·u
        across_rate_dot = (w_parent % joint_axis[i]) * rate;
      }
    }
    body_velocity[i] = velocity;
    const SimTK::SpatialInertia& inertia = inertia_in_ground[i];
    const SpatialVec gyroscopic = gyroscopic_force(inertia, velocity[0]);
    if (rooted) {
      coriolis[i] = rest;
      centrifugal[i] = gyroscopic;
      continue;
    }
    const SpatialVec mobilizer(across_rate_dot, w_parent % (velocity[1] - v_parent));
    coriolis[i] =
        SpatialVec(parent_coriolis[0], parent_coriolis[1] + parent_coriolis[0] % inboard_shift[i]) +
        mobilizer;
    centrifugal[i] = inertia * coriolis[i] + gyroscopic;
  }
}

// A Free base on Ground, whose terms are all but exact zeros: Simbody's expressions literally
// (RigidBodyNodeSpec<6, false, true, true>), so even a zero's sign is Simbody's. With Ground's
// rotation the identity and its velocity zero, H_PB_G is H_FM bit for bit and HDot_PB_G is zero.
void SimbodyPlant::Impl::free_base_velocity(const Model& m, std::size_t i) noexcept {
  using HType = SimTK::Mat<2, 6, SimTK::Vec3>;
  const SpatialVec ground(SimTK::Vec3(0), SimTK::Vec3(0));  // V_GP and the Coriolis term of Ground
  const SimTK::Vec6 speeds = SimTK::Vec6::getAs(&m.state.getU()[first_u[i]]);
  HType across(SimTK::Vec3(0));  // H_FM
  for (int k = 0; k < 3; ++k) {
    across(k)[0][k] = 1;
    across(3 + k)[1][k] = 1;
  }
  const SimTK::Rotation& ground_rotation = m.matter.getGround().getBodyTransform(m.state).R();
  const Transform& x_fm = m.bodies[i].getMobilizerTransform(m.state);
  const SimTK::PhiMatrix shift(ground_rotation * (inboard_origin[i] + x_fm.p()));
  const SpatialVec velocity = ~shift * ground + across * speeds;
  body_velocity[i] = velocity;
  const SimTK::SpatialInertia& inertia = inertia_in_ground[i];
  const SpatialVec gyroscopic = gyroscopic_force(inertia, velocity[0]);
  const SpatialVec across_dot = HType(SimTK::Vec3(0)) * speeds;  // VD_PB_G
  const SpatialVec mobilizer(across_dot[0], across_dot[1] + ground[0] % (velocity[1] - ground[1]));
  coriolis[i] = ~shift * ground + mobilizer;
  centrifugal[i] = inertia * coriolis[i] + gyroscopic;
}

void SimbodyPlant::Impl::realize_kinematics(Model& m) noexcept {
  m.system.realize(m.state, SimTK::Stage::Position);
  kinematics(m);
  velocity_kinematics(m);
}

void SimbodyPlant::Impl::mass_matrix(std::vector<double>& out) const noexcept {
  std::fill(out.begin(), out.end(), 0.0);
  for (std::size_t i = 0; i < pose.size(); ++i) {
    for (int k = first_u[i]; k < first_u[i] + count_u[i]; ++k) {
      const SpatialVec h = composite[i].momentum(motion[static_cast<std::size_t>(k)]);
      for (int j : chain[i]) {
        const double value = power(motion[static_cast<std::size_t>(j)], h);
        out[static_cast<std::size_t>(j * nu + k)] = value;
        out[static_cast<std::size_t>(k * nu + j)] = value;
      }
    }
  }
}

void SimbodyPlant::Impl::generalized_forces(std::vector<double>& out) noexcept {
  for (std::size_t i = pose.size(); i-- > 1;) {
    subtree_force[static_cast<std::size_t>(parent[i])] += subtree_force[i];
  }
  for (std::size_t i = 0; i < pose.size(); ++i) {
    for (int k = first_u[i]; k < first_u[i] + count_u[i]; ++k) {
      out[static_cast<std::size_t>(k)] =
          power(motion[static_cast<std::size_t>(k)], subtree_force[i]);
    }
  }
}

void SimbodyPlant::Impl::body_forces(const Model& m) noexcept {
  const SimTK::Vec3 gravity(0, 0, -config.gravity);
  for (std::size_t i = 0; i < pose.size(); ++i) {
    const LinkMass& mass = m.links[i];
    const SimTK::Vec3 com = pose[i].p() + pose[i].R() * mass.com;
    const SimTK::Vec3 weight = mass.mass * gravity;
    const SpatialVec& inertial = centrifugal[i];
    subtree_force[i] =
        SpatialVec(com % weight - (inertial[0] + pose[i].p() % inertial[1]), weight - inertial[1]);
  }
  if (push_force != SimTK::Vec3(0)) {
    const SimTK::Vec3 com = pose[push_link].p() + pose[push_link].R() * m.links[push_link].com;
    subtree_force[push_link] += SpatialVec(com % push_force, push_force);
  }
}

SimbodyPlant::Impl::Touch SimbodyPlant::Impl::touch(const Transform& link_pose,
                                                    const ContactSphere& sphere) const noexcept {
  const SimTK::Vec3 center = link_pose * to_simtk(sphere.center);
  const double penetration = sphere.radius - (center[2] - contact.floor_height);
  return {penetration, SimTK::Vec3(center[0], center[1], contact.floor_height - 0.5 * penetration)};
}

void SimbodyPlant::Impl::contacts(const Model& m, double h) noexcept {
  const SimTK::Vector& u = m.state.getU();
  for (std::size_t link : foot_links) {
    const std::vector<int>& dofs = chain[link];
    for (const ContactSphere& sphere : config.robot.links[link].spheres) {
      const auto [penetration, point] = touch(pose[link], sphere);
      if (penetration <= 0) continue;
      SimTK::Vec3 velocity(0);
      for (std::size_t a = 0; a < dofs.size(); ++a) {
        const SpatialVec& unit = motion[static_cast<std::size_t>(dofs[a])];
        jacobian[a] = unit[1] + unit[0] % point;
        velocity += jacobian[a] * u[dofs[a]];
      }
      const ContactForce f = sphere_on_floor(contact, sphere.radius, penetration,
                                             {velocity[0], velocity[1], velocity[2]});
      if (f.force[2] <= 0) continue;
      const SimTK::Vec3 force = to_simtk(f.force);
      subtree_force[link] += SpatialVec(point % force, force);
      const double tangential = h * f.slip_damping;
      const double normal = h * f.normal_damping + h * h * f.normal_stiffness;
      const double stiffness_rate = h * h * f.normal_stiffness * velocity[2];
      for (std::size_t a = 0; a < dofs.size(); ++a) {
        const SimTK::Vec3 weighted(tangential * jacobian[a][0], tangential * jacobian[a][1],
                                   normal * jacobian[a][2]);
        const std::size_t row = static_cast<std::size_t>(dofs[a] * nu);
        for (std::size_t b = 0; b < dofs.size(); ++b) {
          system_matrix[row + static_cast<std::size_t>(dofs[b])] +=
              SimTK::dot(jacobian[b], weighted);
        }
        rhs[static_cast<std::size_t>(dofs[a])] -= stiffness_rate * jacobian[a][2];
      }
    }
  }
}

void SimbodyPlant::Impl::inertial_forces(std::vector<double>& out) noexcept {
  for (std::size_t i = 0; i < pose.size(); ++i) {
    const SpatialVec& inertial = centrifugal[i];
    subtree_force[i] = -SpatialVec(inertial[0] + pose[i].p() % inertial[1], inertial[1]);
  }
  generalized_forces(out);
}

bool SimbodyPlant::Impl::substep(double h, const std::vector<PlantDrive>& in) noexcept {
  Model& m = model();
  SimTK::State& s = m.state;
  if (!kinematics_current) realize_kinematics(m);
  kinematics_current = false;
  mass_matrix(system_matrix);
  body_forces(m);
  std::fill(rhs.begin(), rhs.end(), 0.0);
  contacts(m, h);
  generalized_forces(generalized);
  for (int k = 0; k < nu; ++k)
    rhs[static_cast<std::size_t>(k)] += h * generalized[static_cast<std::size_t>(k)];

  const SimTK::Vector& u = s.getU();
  const SimTK::Vector& q = s.getQ();
  for (std::size_t j = 0; j < drives.size(); ++j) {
    const Drive& d = drives[j];
    const double angle = q[d.q];
    const double rate = u[d.u];
    const JointActuation act = actuate(config, j, in[j], angle, rate);
    rhs[static_cast<std::size_t>(d.u)] += h * act.torque - h * h * act.stiffness * rate;
    system_matrix[static_cast<std::size_t>(d.u * nu + d.u)] +=
        d.armature + h * act.damping + h * h * act.stiffness;
  }

  if (!cholesky(system_matrix, nu)) return false;
  predictor_rhs = rhs;
  cholesky_solve(system_matrix, nu, rhs);

  // The inertial forces are quadratic in the speeds; taken at the start of the step they pump
  // energy into fast light limbs. Evaluate them again at the predicted mid-step speeds and
  // solve once more with the same factorisation.
  start_speeds = s.getU();
  inertial_forces(inertial_start);
  SimTK::Vector& midpoint = s.updU();
  for (int k = 0; k < nu; ++k) midpoint[k] += 0.5 * rhs[static_cast<std::size_t>(k)];
  velocity_kinematics(m);
  inertial_forces(generalized);
  for (std::size_t k = 0; k < rhs.size(); ++k) {
    rhs[k] = predictor_rhs[k] + h * (generalized[k] - inertial_start[k]);
  }
  cholesky_solve(system_matrix, nu, rhs);
  for (double du : rhs) {
    if (!std::isfinite(du)) return false;
  }
  SimTK::Vector& speeds = s.updU();
  speeds = start_speeds;
  for (int k = 0; k < nu; ++k) speeds[k] += rhs[static_cast<std::size_t>(k)];
  m.matter.multiplyByN(s, false, s.getU(), qdot);
  SimTK::Vector& coordinates = s.updQ();
  for (int k = 0; k < nq; ++k) coordinates[k] += h * qdot[k];
  if (base_first_q >= 0) {
    double norm = 0;
    for (int k = 0; k < 4; ++k)
      norm += coordinates[base_first_q + k] * coordinates[base_first_q + k];
    norm = std::sqrt(norm);
    for (int k = 0; k < 4; ++k) coordinates[base_first_q + k] /= norm;
  }
  return true;
}

void SimbodyPlant::Impl::sample_outputs(const std::vector<PlantDrive>& in) noexcept {
  const Model& m = model();
  const SimTK::State& s = m.state;
  for (std::size_t j = 0; j < drives.size(); ++j) {
    outputs[j] = actuate(config, j, in[j], s.getQ()[drives[j].q], s.getU()[drives[j].u]).drive;
  }
  // The contact law at the realized state, from the body velocities (Simbody's, bit for bit): only
  // read, so the motion is the same with or without anyone looking at the feet.
  for (std::size_t f = 0; f < foot_links.size(); ++f) {
    const Transform& x = pose[foot_links[f]];
    const SpatialVec& v = body_velocity[foot_links[f]];
    const std::vector<ContactSphere>& spheres = config.robot.links[foot_links[f]].spheres;
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const auto [penetration, point] = touch(x, spheres[k]);
      const SimTK::Vec3 velocity = v[1] + v[0] % (point - x.p());
      sphere_normal[f][k] = sphere_on_floor(contact, spheres[k].radius, penetration,
                                            {velocity[0], velocity[1], velocity[2]})
                                .force[2];
    }
  }
}

SimbodyPlant::SimbodyPlant(const SimConfig& config) : impl_(std::make_unique<Impl>(config)) {}

SimbodyPlant::~SimbodyPlant() = default;

void SimbodyPlant::place(const std::vector<double>& joint_positions) {
  Impl& p = *impl_;
  Model& m = p.model();
  SimTK::State& s = m.state;
  s.updU() = 0;
  s.setTime(0);
  for (std::size_t j = 0; j < p.drives.size(); ++j) s.updQ()[p.drives[j].q] = joint_positions[j];
  if (p.base_first_q >= 0) {
    const SimTK::MobilizedBody& base = m.bodies.front();
    base.setQToFitTransform(s, Transform());
    m.system.realize(s, SimTK::Stage::Position);
    if (!p.foot_links.empty()) {
      // Level the first foot, then lower the robot until its lowest sphere touches the floor.
      base.setQToFitRotation(s, ~m.bodies[p.foot_links.front()].getBodyRotation(s));
      m.system.realize(s, SimTK::Stage::Position);
      double lowest = std::numeric_limits<double>::infinity();
      for (std::size_t link : p.foot_links) {
        for (const ContactSphere& sphere : p.config.robot.links[link].spheres) {
          const SimTK::Vec3 center =
              m.bodies[link].findStationLocationInGround(s, to_simtk(sphere.center));
          lowest = std::min(lowest, center[2] - sphere.radius);
        }
      }
      base.setQToFitTranslation(s, SimTK::Vec3(0, 0, p.contact.floor_height - lowest));
    }
  }
  p.realize_kinematics(m);
  p.kinematics_current = true;
  const std::vector<PlantDrive> off(p.drives.size());
  p.sample_outputs(off);
}

bool SimbodyPlant::step(double dt, const std::vector<PlantDrive>& drives) noexcept {
  Impl& p = *impl_;
  SimTK::State& s = p.model().state;
  const double start = s.getTime();
  const double h = dt / p.config.substeps;
  for (int i = 0; i < p.config.substeps; ++i) {
    if (!p.substep(h, drives)) return false;
    s.setTime(start + dt * (i + 1) / p.config.substeps);
  }
  p.realize_kinematics(p.model());
  p.kinematics_current = true;
  p.sample_outputs(drives);
  return true;
}

void SimbodyPlant::carry_payload(std::size_t variant) noexcept {
  Impl& p = *impl_;
  const SimTK::State& from = p.model().state;
  Model& to = *p.models[variant];
  to.state.updQ() = from.getQ();
  to.state.updU() = from.getU();
  to.state.setTime(from.getTime());
  p.active = variant;
  p.realize_kinematics(to);
  p.kinematics_current = true;
}

void SimbodyPlant::set_friction(double static_friction, double dynamic_friction) noexcept {
  impl_->contact.static_friction = static_friction;
  impl_->contact.dynamic_friction = dynamic_friction;
}

void SimbodyPlant::set_push(std::size_t link, const Vec3& force) noexcept {
  impl_->push_link = link;
  impl_->push_force = to_simtk(force);
}

double SimbodyPlant::time() const noexcept {
  return impl_->model().state.getTime();
}

double SimbodyPlant::joint_position(std::size_t joint) const noexcept {
  return impl_->model().state.getQ()[impl_->drives[joint].q];
}

double SimbodyPlant::joint_velocity(std::size_t joint) const noexcept {
  return impl_->model().state.getU()[impl_->drives[joint].u];
}

double SimbodyPlant::actuator_torque(std::size_t joint) const noexcept {
  return impl_->outputs[joint].torque;
}

double SimbodyPlant::actuator_current(std::size_t joint) const noexcept {
  return impl_->outputs[joint].current;
}

BasePose SimbodyPlant::base() const noexcept {
  const Model& m = impl_->model();
  const Transform& x = m.bodies.front().getBodyTransform(m.state);
  const Mat33& r = x.R().asMat33();
  BasePose pose;
  pose.position = {x.p()[0], x.p()[1], x.p()[2]};
  pose.roll = std::atan2(r(2, 1), r(2, 2));
  pose.pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  pose.yaw = std::atan2(r(1, 0), r(0, 0));
  return pose;
}

double SimbodyPlant::sphere_normal_force(std::size_t foot, std::size_t sphere) const noexcept {
  return impl_->sphere_normal[foot][sphere];
}

double SimbodyPlant::total_mass() const noexcept {
  double mass = 0;
  for (const LinkMass& link : impl_->model().links) mass += link.mass;
  return mass;
}

std::array<double, 2> SimbodyPlant::kinetic_and_potential_energy() const {
  Impl& p = *impl_;
  const Model& m = p.model();
  p.kinematics(m);
  std::vector<double> mass(static_cast<std::size_t>(p.nu * p.nu));
  p.mass_matrix(mass);
  for (const Impl::Drive& d : p.drives)
    mass[static_cast<std::size_t>(d.u * p.nu + d.u)] += d.armature;
  const SimTK::Vector& u = m.state.getU();
  double kinetic = 0;
  for (int i = 0; i < p.nu; ++i) {
    for (int j = 0; j < p.nu; ++j)
      kinetic += 0.5 * u[i] * mass[static_cast<std::size_t>(i * p.nu + j)] * u[j];
  }
  double potential = 0;
  for (std::size_t i = 0; i < p.pose.size(); ++i) {
    const SimTK::Vec3 com = p.pose[i].p() + p.pose[i].R() * m.links[i].com;
    potential += m.links[i].mass * p.config.gravity * com[2];
  }
  return {kinetic, potential};
}

}  // namespace jointd::sim::simbody

namespace jointd::sim {

std::unique_ptr<Plant> make_simbody_plant(const SimConfig& config) {
  return std::make_unique<simbody::SimbodyPlant>(config);
}

}  // namespace jointd::sim
