// The balance of the body, every tick, from the feet's load cells: each foot's centre of pressure,
// both feet's (on flat ground the zero moment point), the support polygon (the convex hull of the
// loaded feet's cells) and the centre of pressure's margin to its edge.
//
// The cells' positions come from their foot links' poses (FootKinematics, from the measured joint
// angles) and the body's attitude (roll and pitch: the HAL's BaseState), projected onto the
// ground. The ground frame's origin is under the base link, its x axis the base's heading: the
// margin and the excursions do not depend on where the robot stands or faces.
//
// Construction and settings are off the RT path; update() is [RT].
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <tuple>
#include <vector>

#include "balance/foot_kinematics.hpp"
#include "balance/support_polygon.hpp"

namespace jointd::balance {

struct BalanceSettings {
  std::filesystem::path urdf;  // hal.urdf; empty = no balance estimate
  double min_foot_load_n = 20;
  double near_edge_m = 0.01;

  static constexpr auto fields() {
    using S = BalanceSettings;
    return std::tuple{
        settings::number(
            "min_foot_load_n", &S::min_foot_load_n, 0, 1e4, "N",
            "a foot carrying less is left out of the support polygon and the centre of "
            "pressure"),
        settings::number(
            "near_edge_mm", &S::near_edge_m, 0, 1000, "mm",
            "a centre of pressure this close to the polygon's edge (or outside) counts "
            "as near the edge",
            0.001),
    };
  }
};

// One tick's balance.
struct BalanceSample {
  bool valid = false;  // feet and attitude measured, at least one foot loaded
  double load = 0;     // N, on all feet
  Point cop;           // m, all feet's centre of pressure: the ZMP on flat ground
  double margin = 0;   // m, cop's signed distance to the support polygon's edge, > 0 inside
  Point support_centre;
  std::size_t feet = 0;
  std::array<double, kMaxFeet> foot_load{};   // N
  std::array<Point, kMaxFeet> foot_cop{};     // m, each loaded foot's centre of pressure
  std::array<bool, kMaxFeet> foot_loaded{};   // carrying balance.min_foot_load_n or more
  std::array<Point, kMaxFeet> foot_origin{};  // m, each foot link's origin (its ankle)
  // m, the whole body's centre of mass from the model's link masses, levelled like the feet;
  // com_valid false where the model gives none.
  bool com_valid = false;
  Point com;
};

class BalanceEstimator {
 public:
  // `kinematics` gives the poses of `feet`' links, in their order, from the joints' angles in the
  // HAL's order. Throws std::invalid_argument when they do not match or exceed kMaxFeet.
  BalanceEstimator(std::span<const hal::FootInfo> feet, std::unique_ptr<FootKinematics> kinematics,
                   std::size_t joints, const BalanceSettings& settings);

  // [RT] The balance for these joint readings, body attitude and load cells.
  const BalanceSample& update(std::span<const hal::JointState> joints, const hal::BaseState& base,
                              std::span<const hal::FootState> feet) noexcept;
  const BalanceSample& sample() const noexcept { return sample_; }
  const SupportPolygon& support() const noexcept { return support_; }
  const BalanceSettings& settings() const noexcept { return settings_; }
  // Whether update() measures the centre of mass (off: com_valid stays false). Only the gait
  // stabiliser's DCM term reads it, so the 250 Hz tick does the body's forward kinematics only
  // for a loop that uses it. Before the loop runs.
  void measure_centre_of_mass(bool on) noexcept { centre_of_mass_ = on; }

 private:
  std::vector<hal::FootInfo> feet_;
  std::unique_ptr<FootKinematics> kinematics_;
  BalanceSettings settings_;
  std::vector<double> angles_;
  std::array<Pose, kMaxFeet> poses_{};
  std::array<Point, kMaxSupportPoints> support_points_{};
  SupportPolygon support_;
  BalanceSample sample_;
  bool centre_of_mass_ = false;
};

}  // namespace jointd::balance
