// Simbody's plant inside (plant.hpp): the robot as Simbody bodies, one system per payload variant,
// and the state of our own step. Split by what each part does: simbody_model.cpp builds the models
// from the description and checks our dynamics operators against Simbody's once; plant.cpp steps
// them. C++17 (the plant's object library): Simbody 3.7's headers do not compile as C++20.
#pragma once

#include "actuators.hpp"
#include "contact.hpp"
#include "plant.hpp"

#include <Simbody.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace jointd::sim::simbody {

using SimTK::Mat33;
using SimTK::SpatialVec;
using SimTK::Transform;

inline SimTK::Vec3 to_simtk(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

inline Mat33 to_simtk(const Mat3& m) {
  return Mat33(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
}

// A diagonal matrix written out: GCC 12 takes Mat33's scalar constructor (a strided view of the
// diagonal) for a write past the matrix once it is inlined across files (-Warray-bounds).
inline Mat33 diagonal(double value) {
  return Mat33(value, 0, 0, 0, value, 0, 0, 0, value);
}

// |d|²·1 − d·dᵀ: the inertia of a unit point mass at d about the origin.
inline Mat33 point_inertia(const SimTK::Vec3& d) {
  return diagonal(SimTK::dot(d, d)) - SimTK::outer(d, d);
}

// Mass properties of one link, possibly with a payload point mass on it.
struct LinkMass {
  double mass = 0;
  SimTK::Vec3 com{0};               // link frame
  Mat33 inertia_com = diagonal(0);  // about the centre of mass, link frame
};

// A payload: a point mass fixed to a link.
struct PointMass {
  std::size_t link = 0;
  double mass = 0;
  SimTK::Vec3 point{0};  // link frame
};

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
  std::vector<Drive> drives;  // per HAL joint
  // The fixed inboard frame X_PF of each link's mobilizer: its origin in the parent, and its z (a
  // Pin's axis) in the parent.
  std::vector<SimTK::Vec3> inboard_origin, inboard_z;
  std::vector<std::size_t> foot_links;             // links with contact spheres
  std::vector<std::vector<double>> sphere_normal;  // per foot link, per sphere: end of last step

  // Scratch, sized once.
  std::vector<Transform> pose;            // per link, X_GB
  std::vector<SpatialInertia> composite;  // per link
  std::vector<SpatialVec> subtree_force;  // per link, at the world origin
  std::vector<SpatialVec> motion;         // per u: unit motion of the world-origin point
  // Simbody's velocity stage, computed by velocity_kinematics() as Simbody computes it.
  std::vector<SimTK::Vec3> inboard_shift;  // per link: from the parent's origin, world frame
  std::vector<SimTK::Vec3> joint_axis;     // per link: a Pin's axis in the world
  std::vector<SpatialVec> body_velocity;   // per link: V_GB
  std::vector<SpatialVec> coriolis;        // per link: total Coriolis acceleration
  std::vector<SpatialVec> centrifugal;     // per link: velocity-dependent inertial force
  std::vector<SimTK::SpatialInertia> inertia_in_ground;  // per link: Simbody's, about its origin
  bool kinematics_current = false;    // all of the above is for the state as it is
  std::vector<double> system_matrix;  // nu x nu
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

  Model& model() noexcept { return *models[active]; }
  const Model& model() const noexcept { return *models[active]; }

  // A sphere's overlap with the floor (m, > 0 in contact) and the contact point (world), halfway
  // into the overlap under its centre, for its link's pose.
  struct Touch {
    double penetration = 0;
    SimTK::Vec3 point{0};
  };

  explicit Impl(const SimConfig& c);
  std::unique_ptr<Model> build(const std::vector<PointMass>& payload) const;
  void index_topology();
  void size_scratch();
  // Poses, composite inertias and unit motions at the world origin, for the realized state.
  void kinematics(const Model& m) noexcept;
  // What Simbody's realize(Velocity) computes from the realized positions and the state's speeds
  // (RigidBodyNode::calcJointIndependentKinematicsVel and RigidBodyNodeSpec::realizeVelocity):
  // body velocities and the velocity-dependent inertial forces, with the same operations in the
  // same order, so the same bits, for a fraction of the cost of Simbody's generic pass.
  void velocity_kinematics(const Model& m) noexcept;
  void free_base_velocity(const Model& m, std::size_t link) noexcept;
  // realize(Position), kinematics() and velocity_kinematics(): everything a step reads.
  void realize_kinematics(Model& m) noexcept;
  // M from the composite inertias: M[j][k] = s_jᵀ · I_c(body of k) · s_k for j on k's chain.
  void mass_matrix(std::vector<double>& out) const noexcept;
  // Generalised forces Jᵀ·F of the per-link spatial forces in subtree_force (at the world
  // origin), accumulated from the leaves; written into `out`.
  void generalized_forces(std::vector<double>& out) noexcept;
  // Gravity and the velocity-dependent inertial forces, per link, at the world origin.
  void body_forces(const Model& m) noexcept;
  Touch touch(const Transform& link_pose, const ContactSphere& sphere) const noexcept;
  // Foot spheres on the floor: forces into subtree_force, and the implicit terms of their damping
  // and normal stiffness into the system matrix and right-hand side.
  void contacts(const Model& m, double h) noexcept;
  // The velocity-dependent inertial forces alone, generalised, as velocity_kinematics() left them.
  void inertial_forces(std::vector<double>& out) noexcept;
  bool substep(double h, const std::vector<PlantDrive>& in) noexcept;
  void sample_outputs(const std::vector<PlantDrive>& in) noexcept;
  void check_against_simbody();
  void check_mass_matrix(const Model& m);
  void check_generalized_forces(const Model& m);
  void check_contact_velocities(const Model& m) const;
  void check_velocity_kinematics(const Model& m) const;
};

}  // namespace jointd::sim::simbody
