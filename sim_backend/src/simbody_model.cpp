// The Simbody models of the plant (simbody_plant.hpp): one system per payload the events will
// attach, built from the robot's description, their topology indexed for our own step, and our
// dynamics operators checked against Simbody's once, at construction.
#include "simbody_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace jointd::sim::simbody {

namespace {

LinkMass with_point_mass(const LinkMass& link, double mass, const SimTK::Vec3& point) {
  LinkMass out;
  out.mass = link.mass + mass;
  out.com = (link.mass * link.com + mass * point) / out.mass;
  out.inertia_com = link.inertia_com + link.mass * point_inertia(link.com - out.com) +
                    mass * point_inertia(point - out.com);
  return out;
}

}  // namespace

SimbodyPlant::Impl::Impl(const SimConfig& c) : config(c), contact(c.contact) {
  std::vector<std::vector<PointMass>> variants(1);
  for (const SimEvent& event : config.events) {
    if (event.kind != EventKind::kPayload) continue;
    std::vector<PointMass> payload;
    const double share = event.payload.mass / static_cast<double>(event.payload.links.size());
    for (std::size_t link : event.payload.links) {
      payload.push_back({link, share, to_simtk(event.payload.point)});
    }
    variants.push_back(std::move(payload));
  }
  for (const auto& variant : variants) models.push_back(build(variant));
  index_topology();
  size_scratch();
  check_against_simbody();
}

std::unique_ptr<Model> SimbodyPlant::Impl::build(const std::vector<PointMass>& payload) const {
  auto model = std::make_unique<Model>();
  const RobotDescription& robot = config.robot;
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    const LinkDescription& link = robot.links[i];
    LinkMass mass{link.mass, to_simtk(link.com), to_simtk(link.inertia)};
    for (const PointMass& extra : payload) {
      if (extra.link == i) mass = with_point_mass(mass, extra.mass, extra.point);
    }
    model->links.push_back(mass);
    const SimTK::Body::Rigid body(SimTK::MassProperties(
        mass.mass, mass.com,
        SimTK::Inertia(mass.inertia_com).shiftFromMassCenter(mass.com, mass.mass)));
    if (link.parent < 0) {
      if (config.fixed_base) {
        const Transform pinned(SimTK::Vec3(0, 0, config.contact.floor_height + config.base_height));
        model->bodies.push_back(
            SimTK::MobilizedBody::Weld(model->matter.updGround(), pinned, body, Transform()));
      } else {
        model->bodies.push_back(
            SimTK::MobilizedBody::Free(model->matter.updGround(), Transform(), body, Transform()));
      }
      continue;
    }
    SimTK::MobilizedBody& parent_body = model->bodies[static_cast<std::size_t>(link.parent)];
    const Transform joint_frame(SimTK::Rotation(to_simtk(link.joint_rotation)),
                                to_simtk(link.joint_xyz));
    if (link.joint_type == JointType::kRevolute) {
      // A Pin turns about its frames' common z: align z with the joint axis.
      const SimTK::Rotation z_along_axis(SimTK::UnitVec3(to_simtk(link.axis)), SimTK::ZAxis);
      model->bodies.push_back(SimTK::MobilizedBody::Pin(
          parent_body, joint_frame * Transform(z_along_axis), body, Transform(z_along_axis)));
    } else {
      model->bodies.push_back(
          SimTK::MobilizedBody::Weld(parent_body, joint_frame, body, Transform()));
    }
  }
  model->system.realizeTopology();
  model->state = model->system.getDefaultState();
  model->system.realize(model->state, SimTK::Stage::Velocity);
  return model;
}

void SimbodyPlant::Impl::index_topology() {
  const Model& model = *models.front();
  const SimTK::State& s = model.state;
  nq = s.getNQ();
  nu = s.getNU();
  const std::size_t links = config.robot.links.size();
  for (std::size_t i = 0; i < links; ++i) {
    const SimTK::MobilizedBody& body = model.bodies[i];
    parent.push_back(config.robot.links[i].parent);
    first_u.push_back(body.getFirstUIndex(s));
    count_u.push_back(body.getNumU(s));
    std::vector<int> own;
    if (parent.back() >= 0) own = chain[static_cast<std::size_t>(parent.back())];
    for (int k = 0; k < count_u.back(); ++k) own.push_back(first_u.back() + k);
    chain.push_back(std::move(own));
    if (!config.robot.links[i].spheres.empty()) foot_links.push_back(i);
    const Transform& inboard = body.getDefaultInboardFrame();
    inboard_origin.push_back(inboard.p());
    inboard_z.push_back(inboard.R().z());
  }
  if (!config.fixed_base) base_first_q = model.bodies.front().getFirstQIndex(s);
  for (std::size_t j = 0; j < config.drives.size(); ++j) {
    const std::size_t link = config.drives[j].link;
    drives.push_back(
        {model.bodies[link].getFirstQIndex(s), first_u[link], joint_armature(config, j)});
  }
}

void SimbodyPlant::Impl::size_scratch() {
  const std::size_t links = config.robot.links.size();
  pose.resize(links);
  composite.resize(links);
  subtree_force.resize(links);
  motion.resize(static_cast<std::size_t>(nu));
  inboard_shift.assign(links, SimTK::Vec3(0));
  joint_axis.assign(links, SimTK::Vec3(0));
  body_velocity.assign(links, SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  coriolis = body_velocity;
  centrifugal = body_velocity;
  inertia_in_ground.resize(links);
  system_matrix.resize(static_cast<std::size_t>(nu * nu));
  rhs.resize(static_cast<std::size_t>(nu));
  generalized.resize(static_cast<std::size_t>(nu));
  predictor_rhs.resize(static_cast<std::size_t>(nu));
  inertial_start.resize(static_cast<std::size_t>(nu));
  start_speeds.resize(nu);
  qdot.resize(nq);
  std::size_t deepest = 0;
  for (const auto& c : chain) deepest = std::max(deepest, c.size());
  jacobian.resize(deepest);
  outputs.resize(drives.size());
  for (std::size_t link : foot_links) {
    sphere_normal.emplace_back(config.robot.links[link].spheres.size(), 0.0);
  }
}

// Our mass matrix, inertial forces and contact-point velocities against Simbody's calcM(),
// calcResidualForceIgnoringConstraints() and findStationVelocityInGround(), at a scrambled state
// (every joint bent, the base tilted and moving), so a mistake in either cannot hide.
void SimbodyPlant::Impl::check_against_simbody() {
  Model& m = *models.front();
  const SimTK::State placed = m.state;
  SimTK::State& s = m.state;
  double phase = 0.3;
  auto next = [&phase] {  // a fixed sequence in (-1, 1)
    phase = std::fmod(phase * 7.31 + 0.17, 2.0);
    return phase - 1.0;
  };
  for (const Drive& d : drives) s.updQ()[d.q] = 0.5 * next();
  if (base_first_q >= 0) {
    m.bodies.front().setQToFitTransform(
        s, Transform(SimTK::Rotation(SimTK::BodyRotationSequence, 0.3, SimTK::XAxis, -0.2,
                                     SimTK::YAxis, 0.5, SimTK::ZAxis),
                     SimTK::Vec3(0.1, -0.2, 0.7)));
  }
  for (int k = 0; k < nu; ++k) s.updU()[k] = next();
  m.system.realize(s, SimTK::Stage::Velocity);
  kinematics(m);
  velocity_kinematics(m);
  check_velocity_kinematics(m);
  check_mass_matrix(m);
  check_generalized_forces(m);
  check_contact_velocities(m);
  m.state = placed;
  m.system.realize(m.state, SimTK::Stage::Velocity);
}

// Our velocity pass against Simbody's realize(Velocity): equal to the bit (== , so only the sign of
// a zero may differ), or the step would not be Simbody's.
void SimbodyPlant::Impl::check_velocity_kinematics(const Model& m) const {
  auto same = [](const SpatialVec& a, const SpatialVec& b) {
    for (int k = 0; k < 3; ++k) {
      if (!(a[0][k] == b[0][k] && a[1][k] == b[1][k])) return false;
    }
    return true;
  };
  for (std::size_t i = 0; i < pose.size(); ++i) {
    const SimTK::MobilizedBody& body = m.bodies[i];
    if (!same(body_velocity[i], body.getBodyVelocity(m.state)) ||
        !same(centrifugal[i],
              m.matter.getTotalCentrifugalForces(m.state, body.getMobilizedBodyIndex()))) {
      throw std::logic_error(
          "sim plant: velocity kinematics or inertial forces differ from Simbody's on link '" +
          config.robot.links[i].name + "'");
    }
  }
}

void SimbodyPlant::Impl::check_mass_matrix(const Model& m) {
  SimTK::Matrix reference;
  m.matter.calcM(m.state, reference);
  mass_matrix(system_matrix);
  double scale = 0, error = 0;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nu; ++j) {
      scale = std::max(scale, std::abs(reference(i, j)));
      error = std::max(
          error, std::abs(reference(i, j) - system_matrix[static_cast<std::size_t>(i * nu + j)]));
    }
  }
  if (!(error <= 1e-9 * scale)) {
    throw std::logic_error("sim plant: composite-body mass matrix differs from Simbody's by " +
                           std::to_string(error));
  }
}

// Simbody's residual with udot = 0 and gravity applied is (inertial forces) - (gravity); ours is
// the generalised gravity minus inertial forces.
void SimbodyPlant::Impl::check_generalized_forces(const Model& m) {
  SimTK::Vector_<SpatialVec> weights(m.matter.getNumBodies(),
                                     SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  for (std::size_t i = 0; i < pose.size(); ++i) {
    const SimTK::Vec3 arm = pose[i].R() * m.links[i].com;
    const SimTK::Vec3 weight(0, 0, -config.gravity * m.links[i].mass);
    weights[m.bodies[i].getMobilizedBodyIndex()] = SpatialVec(arm % weight, weight);
  }
  SimTK::Vector residual;
  m.matter.calcResidualForceIgnoringConstraints(m.state, SimTK::Vector(nu, 0.0), weights,
                                                SimTK::Vector(nu, 0.0), residual);
  const SimTK::Vec3 saved_push = push_force;
  push_force = SimTK::Vec3(0);
  body_forces(m);
  push_force = saved_push;
  generalized_forces(generalized);
  double scale = 0, error = 0;
  for (int k = 0; k < nu; ++k) {
    scale = std::max(scale, std::abs(residual[k]));
    error = std::max(error, std::abs(residual[k] + generalized[static_cast<std::size_t>(k)]));
  }
  if (!(error <= 1e-9 * scale)) {
    throw std::logic_error(
        "sim plant: generalised gravity and inertial forces differ from "
        "Simbody's by " +
        std::to_string(error));
  }
}

void SimbodyPlant::Impl::check_contact_velocities(const Model& m) const {
  for (std::size_t link : foot_links) {
    const SimTK::Vec3 station = to_simtk(config.robot.links[link].spheres.front().center);
    const SimTK::Vec3 point = pose[link] * station;
    SimTK::Vec3 velocity(0);
    for (int k : chain[link]) {
      const SpatialVec& unit = motion[static_cast<std::size_t>(k)];
      velocity += (unit[1] + unit[0] % point) * m.state.getU()[k];
    }
    const SimTK::Vec3 expected = m.bodies[link].findStationVelocityInGround(m.state, station);
    if (!((velocity - expected).norm() <= 1e-9 * (1 + expected.norm()))) {
      throw std::logic_error("sim plant: contact-point velocity differs from Simbody's on link '" +
                             config.robot.links[link].name + "'");
    }
  }
}

}  // namespace jointd::sim::simbody
