// Why our own step rather than a Simbody Integrator:
//  - Reflected rotor inertia (N²·J ≈ 0.16 kg·m² per DC joint, far above a foot's own inertia)
//    belongs on the diagonal of the joint-space mass matrix. Simbody has no joint armature; lumping
//    it into the child body adds spurious inertia whenever the parent turns. Here it is exact.
//  - The stiff forces (back-EMF damping, contact springs and dampers, Coulomb and friction
//    regularisation, servo gains, joint stops) enter a linearly implicit Euler step: their
//    derivatives join the mass matrix, so a 2 ms step is stable where explicit methods need far
//    smaller, error-controlled ones.
//  - Fixed steps make runs bit-identical and their cost predictable.
// Simbody supplies the model, its kinematics (realize to Velocity), the velocity-dependent inertial
// forces and N(q) for the quaternion. The mass matrix (composite rigid bodies) and the transposed
// Jacobian products are ours, so a step allocates nothing; the constructor checks both against
// Simbody's own operators.
#include "plant.hpp"

#include "actuators.hpp"
#include "contact.hpp"

#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace jointd::sim {

namespace {

using SimTK::Mat33;
using SimTK::SpatialVec;
using SimTK::Transform;

SimTK::Vec3 to_simtk(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

Mat33 to_simtk(const Mat3& m) {
  return Mat33(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
}

// |d|²·1 − d·dᵀ: the inertia of a unit point mass at d about the origin.
Mat33 point_inertia(const SimTK::Vec3& d) {
  return Mat33(SimTK::dot(d, d)) - SimTK::outer(d, d);
}

// Mass properties of one link, possibly with a payload point mass on it.
struct LinkMass {
  double mass = 0;
  SimTK::Vec3 com{0};    // link frame
  Mat33 inertia_com{0};  // about the centre of mass, link frame
};

// A payload: a point mass fixed to a link.
struct PointMass {
  std::size_t link = 0;
  double mass = 0;
  SimTK::Vec3 point{0};  // link frame
};

LinkMass with_point_mass(const LinkMass& link, double mass, const SimTK::Vec3& point) {
  LinkMass out;
  out.mass = link.mass + mass;
  out.com = (link.mass * link.com + mass * point) / out.mass;
  out.inertia_com = link.inertia_com + link.mass * point_inertia(link.com - out.com) +
                    mass * point_inertia(point - out.com);
  return out;
}

// One Simbody system: the robot with one payload variant.
struct Model {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  std::vector<SimTK::MobilizedBody> bodies;  // per description link
  std::vector<LinkMass> links;
  SimTK::State state;
};

// The spatial inertia of a body about the world origin, in the world frame, in the three parts
// the composite-body sums need.
struct SpatialInertia {
  double mass = 0;
  SimTK::Vec3 first_moment{0};  // mass · centre of mass
  Mat33 rotational{0};          // about the world origin

  SpatialInertia& operator+=(const SpatialInertia& other) {
    mass += other.mass;
    first_moment += other.first_moment;
    rotational += other.rotational;
    return *this;
  }
  // Spatial momentum [angular about the origin; linear] of the motion [w; v at the origin].
  SpatialVec momentum(const SpatialVec& motion) const {
    const SimTK::Vec3& w = motion[0];
    const SimTK::Vec3& v = motion[1];
    return {rotational * w + first_moment % v, mass * v - first_moment % w};
  }
};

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

}  // namespace

class SimbodyPlant final : public Plant {
 public:
  explicit SimbodyPlant(const SimConfig& config);
  ~SimbodyPlant() override;

  void place(const std::vector<double>& joint_positions) override;
  [[nodiscard]] bool step(double dt, const std::vector<PlantDrive>& drives) noexcept override;
  void carry_payload(std::size_t variant) noexcept override;
  void set_friction(double static_friction, double dynamic_friction) noexcept override;
  void set_push(std::size_t link, const Vec3& force) noexcept override;
  double time() const noexcept override;
  double joint_position(std::size_t joint) const noexcept override;
  double joint_velocity(std::size_t joint) const noexcept override;
  double actuator_torque(std::size_t joint) const noexcept override;
  double actuator_current(std::size_t joint) const noexcept override;
  BasePose base() const noexcept override;
  double sphere_normal_force(std::size_t foot, std::size_t sphere) const noexcept override;
  double total_mass() const noexcept override;
  std::array<double, 2> kinetic_and_potential_energy() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SimbodyPlant::Impl {
  const SimConfig config;
  ContactParameters contact;  // friction changes with events
  std::vector<std::unique_ptr<Model>> models;
  std::size_t active = 0;

  // Topology, the same in every model.
  int nq = 0;
  int nu = 0;
  std::vector<int> parent;              // per link
  std::vector<int> first_u, count_u;    // per link
  std::vector<std::vector<int>> chain;  // per link: its own and its ancestors' u indices
  int base_first_q = -1;                // quaternion of a free base, -1 when fixed

  struct Drive {  // a HAL joint's coordinates; its laws are actuators.hpp's
    int q;
    int u;
    double armature;
  };
  std::vector<Drive> drives;                       // per HAL joint
  std::vector<std::size_t> foot_links;             // links with contact spheres
  std::vector<std::vector<double>> sphere_normal;  // per foot link, per sphere: end of last step

  // Scratch, sized once.
  std::vector<Transform> pose;            // per link, X_GB
  std::vector<SpatialInertia> composite;  // per link
  std::vector<SpatialVec> subtree_force;  // per link, at the world origin
  std::vector<SpatialVec> motion;         // per u: unit motion of the world-origin point
  std::vector<double> system_matrix;      // nu x nu
  std::vector<double> rhs;
  std::vector<double> generalized;     // per u
  std::vector<double> predictor_rhs;   // per u: the right-hand side before the midpoint pass
  std::vector<double> inertial_start;  // per u: generalised inertial forces at the start
  SimTK::Vector start_speeds;
  SimTK::Vector qdot;
  std::vector<SimTK::Vec3> jacobian;    // rows of one contact point, per chain entry
  std::vector<ActuatorOutput> outputs;  // per HAL joint, end of the last step

  std::size_t push_link = 0;
  SimTK::Vec3 push_force{0};

  explicit Impl(const SimConfig& c) : config(c), contact(c.contact) {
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

  std::unique_ptr<Model> build(const std::vector<PointMass>& payload) const {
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
          const Transform pinned(
              SimTK::Vec3(0, 0, config.contact.floor_height + config.base_height));
          model->bodies.push_back(
              SimTK::MobilizedBody::Weld(model->matter.updGround(), pinned, body, Transform()));
        } else {
          model->bodies.push_back(SimTK::MobilizedBody::Free(model->matter.updGround(), Transform(),
                                                             body, Transform()));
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

  void index_topology() {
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
    }
    if (!config.fixed_base) base_first_q = model.bodies.front().getFirstQIndex(s);
    for (std::size_t j = 0; j < config.drives.size(); ++j) {
      const std::size_t link = config.drives[j].link;
      drives.push_back(
          {model.bodies[link].getFirstQIndex(s), first_u[link], joint_armature(config, j)});
    }
  }

  void size_scratch() {
    const std::size_t links = config.robot.links.size();
    pose.resize(links);
    composite.resize(links);
    subtree_force.resize(links);
    motion.resize(static_cast<std::size_t>(nu));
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

  Model& model() noexcept { return *models[active]; }
  const Model& model() const noexcept { return *models[active]; }

  // Poses, composite inertias and unit motions at the world origin, for the realized state.
  void kinematics(const Model& m) noexcept {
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
  }

  // M from the composite inertias: M[j][k] = s_jᵀ · I_c(body of k) · s_k for j on k's chain.
  void mass_matrix(std::vector<double>& out) const noexcept {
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

  // Generalised forces Jᵀ·F of the per-link spatial forces in subtree_force (at the world
  // origin), accumulated from the leaves; written into `out`.
  void generalized_forces(std::vector<double>& out) noexcept {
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

  // Gravity and the velocity-dependent inertial forces, per link, at the world origin.
  void body_forces(const Model& m) noexcept {
    const SimTK::Vec3 gravity(0, 0, -config.gravity);
    for (std::size_t i = 0; i < pose.size(); ++i) {
      const LinkMass& mass = m.links[i];
      const SimTK::Vec3 com = pose[i].p() + pose[i].R() * mass.com;
      const SimTK::Vec3 weight = mass.mass * gravity;
      const SpatialVec& inertial =
          m.matter.getTotalCentrifugalForces(m.state, m.bodies[i].getMobilizedBodyIndex());
      subtree_force[i] = SpatialVec(com % weight - (inertial[0] + pose[i].p() % inertial[1]),
                                    weight - inertial[1]);
    }
    if (push_force != SimTK::Vec3(0)) {
      const SimTK::Vec3 com = pose[push_link].p() + pose[push_link].R() * m.links[push_link].com;
      subtree_force[push_link] += SpatialVec(com % push_force, push_force);
    }
  }

  // A sphere's overlap with the floor (m, > 0 in contact) and the contact point (world), halfway
  // into the overlap under its centre, for its link's pose.
  struct Touch {
    double penetration = 0;
    SimTK::Vec3 point{0};
  };
  Touch touch(const Transform& link_pose, const ContactSphere& sphere) const noexcept {
    const SimTK::Vec3 center = link_pose * to_simtk(sphere.center);
    const double penetration = sphere.radius - (center[2] - contact.floor_height);
    return {penetration,
            SimTK::Vec3(center[0], center[1], contact.floor_height - 0.5 * penetration)};
  }

  // Foot spheres on the floor: forces into subtree_force, and the implicit terms of their damping
  // and normal stiffness into the system matrix and right-hand side.
  void contacts(const Model& m, double h) noexcept {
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

  // The velocity-dependent inertial forces alone, generalised, for the realized velocities.
  void inertial_forces(const Model& m, std::vector<double>& out) noexcept {
    for (std::size_t i = 0; i < pose.size(); ++i) {
      const SpatialVec& inertial =
          m.matter.getTotalCentrifugalForces(m.state, m.bodies[i].getMobilizedBodyIndex());
      subtree_force[i] = -SpatialVec(inertial[0] + pose[i].p() % inertial[1], inertial[1]);
    }
    generalized_forces(out);
  }

  bool substep(double h, const std::vector<PlantDrive>& in) noexcept {
    Model& m = model();
    SimTK::State& s = m.state;
    m.system.realize(s, SimTK::Stage::Velocity);
    kinematics(m);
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
    inertial_forces(m, inertial_start);
    SimTK::Vector& midpoint = s.updU();
    for (int k = 0; k < nu; ++k) midpoint[k] += 0.5 * rhs[static_cast<std::size_t>(k)];
    m.system.realize(s, SimTK::Stage::Velocity);
    inertial_forces(m, generalized);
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

  void sample_outputs(const std::vector<PlantDrive>& in) noexcept {
    const Model& m = model();
    const SimTK::State& s = m.state;
    for (std::size_t j = 0; j < drives.size(); ++j) {
      outputs[j] = actuate(config, j, in[j], s.getQ()[drives[j].q], s.getU()[drives[j].u]).drive;
    }
    // The contact law at the realized state, from Simbody's body velocities: only read, so the
    // motion is the same with or without anyone looking at the feet.
    for (std::size_t f = 0; f < foot_links.size(); ++f) {
      const SimTK::MobilizedBody& body = m.bodies[foot_links[f]];
      const Transform& x = body.getBodyTransform(s);
      const SpatialVec& v = body.getBodyVelocity(s);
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

  void check_against_simbody();
};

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

  SimTK::Matrix reference;
  m.matter.calcM(s, reference);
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

  // Simbody's residual with udot = 0 and gravity applied is (inertial forces) - (gravity); ours
  // is the generalised gravity minus inertial forces.
  SimTK::Vector_<SpatialVec> weights(m.matter.getNumBodies(),
                                     SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  for (std::size_t i = 0; i < pose.size(); ++i) {
    const SimTK::Vec3 arm = pose[i].R() * m.links[i].com;
    const SimTK::Vec3 weight(0, 0, -config.gravity * m.links[i].mass);
    weights[m.bodies[i].getMobilizedBodyIndex()] = SpatialVec(arm % weight, weight);
  }
  SimTK::Vector residual;
  m.matter.calcResidualForceIgnoringConstraints(s, SimTK::Vector(nu, 0.0), weights,
                                                SimTK::Vector(nu, 0.0), residual);
  const SimTK::Vec3 saved_push = push_force;
  push_force = SimTK::Vec3(0);
  body_forces(m);
  push_force = saved_push;
  generalized_forces(generalized);
  scale = error = 0;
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

  for (std::size_t link : foot_links) {
    const SimTK::Vec3 station = to_simtk(config.robot.links[link].spheres.front().center);
    const SimTK::Vec3 point = pose[link] * station;
    SimTK::Vec3 velocity(0);
    for (int k : chain[link]) {
      const SpatialVec& unit = motion[static_cast<std::size_t>(k)];
      velocity += (unit[1] + unit[0] % point) * s.getU()[k];
    }
    const SimTK::Vec3 expected = m.bodies[link].findStationVelocityInGround(s, station);
    if (!((velocity - expected).norm() <= 1e-9 * (1 + expected.norm()))) {
      throw std::logic_error("sim plant: contact-point velocity differs from Simbody's on link '" +
                             config.robot.links[link].name + "'");
    }
  }
  m.state = placed;
  m.system.realize(m.state, SimTK::Stage::Velocity);
}

SimbodyPlant::SimbodyPlant(const SimConfig& config) : impl_(std::make_unique<Impl>(config)) {}

SimbodyPlant::~SimbodyPlant() = default;

std::unique_ptr<Plant> make_simbody_plant(const SimConfig& config) {
  return std::make_unique<SimbodyPlant>(config);
}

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
  m.system.realize(s, SimTK::Stage::Velocity);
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
  p.model().system.realize(s, SimTK::Stage::Velocity);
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
  to.system.realize(to.state, SimTK::Stage::Velocity);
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

}  // namespace jointd::sim
