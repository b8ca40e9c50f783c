#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/sim/sim_backend.hpp>

#include "board_firmware.hpp"
#include "load_cells.hpp"
#include "sim_config.hpp"
#include "simulator.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace jointd::sim {

namespace {

// What an event does at its tick. A push is two actions: its start and its end.
struct Action {
  std::uint64_t tick = 0;
  enum class Kind : std::uint8_t { kPayload, kPushStart, kPushEnd, kFriction } kind{};
  std::size_t event = 0;    // index into the config's events
  std::size_t variant = 0;  // payload variant of the plant
};

std::uint64_t tick_of(double seconds, double period) {
  return static_cast<std::uint64_t>(std::llround(seconds / period));
}

class Simulator final : public SimBackend {
 public:
  Simulator(std::string name, PlantFactory make_plant)
      : name_(std::move(name)), make_plant_(std::move(make_plant)) {}

  void configure(const settings::ConfigSource& source) override {
    hal::HalConfig hal = hal::parse_hal_config(source);
    SimConfig config = parse_sim_config(settings::ConfigReader(source), hal);
    std::unique_ptr<Plant> plant = make_plant_(config);
    plant->place(config.initial_posture);
    auto firmware =
        std::make_unique<BoardFirmware>(hal.joints, hal.boards, config.sensors, config.can,
                                        config.motor.gear_ratio, hal.period_s, config.seed);
    std::vector<double> positions(hal.joints.size()), currents(hal.joints.size());
    for (std::size_t j = 0; j < hal.joints.size(); ++j) {
      positions[j] = plant->joint_position(j);
      currents[j] = plant->actuator_current(j);
    }
    firmware->start(positions, currents);
    const settings::ConfigReader reader(source);
    const FootSensorSettings foot_sensors = parse_foot_sensors(reader);
    std::vector<hal::FootInfo> feet = foot_cells(reader, config, foot_sensors);
    auto load_cells = std::make_unique<LoadCells>(feet, foot_sensors, config.seed);
    std::vector<hal::FootState> foot_forces(feet.size());
    true_foot_forces(*plant, feet, foot_forces);
    load_cells->start(foot_forces);

    // Commit only once everything above has succeeded.
    period_ = hal.period_s;
    actions_ = schedule(config, period_);
    next_action_ = 0;
    joints_ = std::move(hal.joints);
    boards_ = hal.boards;
    config_ = std::move(config);
    plant_ = std::move(plant);
    firmware_ = std::move(firmware);
    positions_ = std::move(positions);
    currents_ = std::move(currents);
    feet_ = std::move(feet);
    load_cells_ = std::move(load_cells);
    foot_forces_ = std::move(foot_forces);
    drives_.assign(joints_.size(), PlantDrive{});
    ticks_ = 0;
    faulted_ = false;
  }

  std::span<const hal::JointInfo> joints() const override { return joints_; }
  std::size_t board_count() const override { return boards_; }
  std::span<const hal::FootInfo> feet() const override { return feet_; }
  double period() const override { return period_; }

  void request_arm() noexcept override {
    if (firmware_ && !faulted_ && !firmware_->armed()) firmware_->arm();
  }
  void request_disarm() noexcept override {
    if (firmware_) firmware_->disarm();
  }
  std::string arming_refusal() const override {
    if (!plant_) return name_ + " backend not configured";
    if (faulted_) return "the simulation has diverged; configure it again";
    return "";
  }
  hal::Drives drives() const noexcept override {
    if (faulted_) return hal::Drives::kLatched;
    return firmware_ && firmware_->armed() ? hal::Drives::kArmed : hal::Drives::kDisarmed;
  }

  void read(hal::StateFrame& out) noexcept override {
    if (!plant_) return;
    out.time = static_cast<double>(ticks_) * period_;
    firmware_->read(out);
    const BasePose base = plant_->base();
    out.base = hal::BaseState{.valid = true,
                              .roll = base.roll,
                              .pitch = base.pitch,
                              .height = base.position[2] - config_.contact.floor_height,
                              .placed = true,
                              .x = base.position[0],
                              .y = base.position[1],
                              .yaw = base.yaw};
    load_cells_->read(out.feet);
  }

  void write(const hal::CommandFrame& commands) noexcept override {
    if (firmware_) firmware_->write(commands.commands);
  }

  void advance() noexcept override {
    if (!plant_) return;
    if (!faulted_) {
      run_actions();
      firmware_->transmit();
      for (std::size_t j = 0; j < joints_.size(); ++j) {
        drives_[j] = PlantDrive{firmware_->applied(j), firmware_->armed()};
      }
      if (!plant_->step(period_, drives_)) {
        faulted_ = true;
        firmware_->fault(kFaultPlantDiverged);
      }
    }
    ++ticks_;
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      positions_[j] = plant_->joint_position(j);
      currents_[j] = plant_->actuator_current(j);
    }
    firmware_->sample(positions_, currents_);
    true_foot_forces(*plant_, feet_, foot_forces_);
    load_cells_->sample(foot_forces_);
  }

  double time() const override { return static_cast<double>(ticks_) * period_; }
  double total_mass() const override { return plant_->total_mass(); }
  MechanicalEnergy mechanical_energy() const override {
    const auto [kinetic, potential] = plant_->kinetic_and_potential_energy();
    return {kinetic, potential};
  }
  double joint_angle(std::size_t joint) const override { return plant_->joint_position(joint); }
  double actuator_torque(std::size_t joint) const override {
    return plant_->actuator_torque(joint);
  }

 private:
  // The plant's sphere forces: its feet are feet()'s, in the same order (both the description's
  // links with spheres), a cell per sphere.
  static void true_foot_forces(const Plant& plant, std::span<const hal::FootInfo> feet,
                               std::span<hal::FootState> into) noexcept {
    for (std::size_t f = 0; f < feet.size(); ++f) {
      into[f].valid = true;
      for (std::size_t c = 0; c < feet[f].cells; ++c) {
        into[f].force[c] = plant.sphere_normal_force(f, c);
      }
    }
  }

  static std::vector<Action> schedule(const SimConfig& config, double period) {
    std::vector<Action> actions;
    std::size_t variant = 0;
    for (std::size_t e = 0; e < config.events.size(); ++e) {
      const SimEvent& event = config.events[e];
      const std::uint64_t tick = tick_of(event.at, period);
      switch (event.kind) {
        case EventKind::kPayload:
          actions.push_back({tick, Action::Kind::kPayload, e, ++variant});
          break;
        case EventKind::kPush:
          actions.push_back({tick, Action::Kind::kPushStart, e, 0});
          actions.push_back(
              {tick + std::max<std::uint64_t>(1, tick_of(event.push.duration, period)),
               Action::Kind::kPushEnd, e, 0});
          break;
        case EventKind::kFriction:
          actions.push_back({tick, Action::Kind::kFriction, e, 0});
          break;
      }
    }
    std::stable_sort(actions.begin(), actions.end(),
                     [](const Action& a, const Action& b) { return a.tick < b.tick; });
    return actions;
  }

  void run_actions() noexcept {
    for (; next_action_ < actions_.size() && actions_[next_action_].tick <= ticks_;
         ++next_action_) {
      const Action& action = actions_[next_action_];
      const SimEvent& event = config_.events[action.event];
      switch (action.kind) {
        case Action::Kind::kPayload:
          plant_->carry_payload(action.variant);
          break;
        case Action::Kind::kPushStart:
          plant_->set_push(event.push.link, event.push.force);
          break;
        case Action::Kind::kPushEnd:
          plant_->set_push(event.push.link, Vec3{});
          break;
        case Action::Kind::kFriction:
          plant_->set_friction(event.friction.static_friction, event.friction.dynamic_friction);
          break;
      }
    }
  }

  const std::string name_;
  const PlantFactory make_plant_;
  SimConfig config_;
  std::vector<hal::JointInfo> joints_;
  std::size_t boards_ = 0;
  double period_ = 0;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<BoardFirmware> firmware_;
  std::vector<Action> actions_;
  std::size_t next_action_ = 0;
  std::vector<PlantDrive> drives_;
  std::vector<double> positions_, currents_;
  std::vector<hal::FootInfo> feet_;
  std::unique_ptr<LoadCells> load_cells_;
  std::vector<hal::FootState> foot_forces_;  // the plant's, per foot
  std::uint64_t ticks_ = 0;
  bool faulted_ = false;
};

}  // namespace

std::unique_ptr<SimBackend> make_simulator(std::string name, PlantFactory make_plant) {
  return std::make_unique<Simulator>(std::move(name), std::move(make_plant));
}

}  // namespace jointd::sim
