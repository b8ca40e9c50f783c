#include "live/balance_scene.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>

namespace jointd::live {

using Json = nlohmann::json;

namespace {

constexpr double kLine_m = 0.004;    // the outlines' thickness
constexpr double kSphere_m = 0.025;  // the ZMPs' diameter
constexpr double kLift_m = 0.001;    // the ground's drawings just above the floor, not in it

struct Rgba {
  double r, g, b, a;
};
constexpr Rgba kLoaded{0.1, 0.7, 0.2, 1};
constexpr Rgba kUnloaded{0.55, 0.55, 0.55, 1};
constexpr Rgba kSupport{0.95, 0.75, 0.1, 1};
constexpr Rgba kSupportFill{0.95, 0.75, 0.1, 0.25};
constexpr Rgba kMeasured{0.9, 0.15, 0.1, 1};
constexpr Rgba kPlanned{0.15, 0.35, 0.95, 1};

Json color(const Rgba& c) {
  return Json{{"r", c.r}, {"g", c.g}, {"b", c.b}, {"a", c.a}};
}
Json point(double x, double y, double z) {
  return Json{{"x", x}, {"y", y}, {"z", z}};
}
Json identity_pose() {
  return Json{{"position", point(0, 0, 0)},
              {"orientation", Json{{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}};
}

Json line_loop(Json points, const Rgba& c) {
  return Json{{"type", 1},  // LINE_LOOP
              {"pose", identity_pose()},
              {"thickness", kLine_m},
              {"scale_invariant", false},
              {"points", std::move(points)},
              {"color", color(c)},
              {"colors", Json::array()},
              {"indices", Json::array()}};
}

Json sphere(const Json& at, const Rgba& c) {
  Json pose = identity_pose();
  pose["position"] = at;
  return Json{{"pose", std::move(pose)},
              {"size", point(kSphere_m, kSphere_m, kSphere_m)},
              {"color", color(c)}};
}

// A scene entity in `world`, lasting until the next update deletes it.
Json entity(const char* id, const Json& stamp) {
  return Json{{"timestamp", stamp},
              {"frame_id", "world"},
              {"id", id},
              {"lifetime", Json{{"sec", 0}, {"nsec", 0}}},
              {"frame_locked", false},
              {"metadata", Json::array()},
              {"arrows", Json::array()},
              {"cubes", Json::array()},
              {"spheres", Json::array()},
              {"cylinders", Json::array()},
              {"lines", Json::array()},
              {"triangles", Json::array()},
              {"texts", Json::array()},
              {"models", Json::array()}};
}

Json key_value(const std::string& key, const std::string& value) {
  return Json{{"key", key}, {"value", value}};
}

// R = Rz(yaw) Ry(pitch) Rx(roll), row-major, as kinematics::BasePose defines it.
std::array<double, 9> rotation(const kinematics::BasePose& base) noexcept {
  const double cr = std::cos(base.roll), sr = std::sin(base.roll);
  const double cp = std::cos(base.pitch), sp = std::sin(base.pitch);
  const double cy = std::cos(base.yaw), sy = std::sin(base.yaw);
  return {cy * cp,
          cy * sp * sr - sy * cr,
          cy * sp * cr + sy * sr,
          sy * cp,
          sy * sp * sr + cy * cr,
          sy * sp * cr - cy * sr,
          -sp,
          cp * sr,
          cp * cr};
}

std::array<double, 3> apply(const std::array<double, 9>& r, const std::array<double, 3>& t,
                            const std::array<double, 3>& p) noexcept {
  return {r[0] * p[0] + r[1] * p[1] + r[2] * p[2] + t[0],
          r[3] * p[0] + r[4] * p[1] + r[5] * p[2] + t[1],
          r[6] * p[0] + r[7] * p[1] + r[8] * p[2] + t[2]};
}

// The ground frame of the balance estimate (under the pelvis, x its heading) into the world: the
// base's yaw and its place on the floor.
Json on_floor(const kinematics::BasePose& base, balance::Point p) {
  const double c = std::cos(base.yaw), s = std::sin(base.yaw);
  return point(base.position.x + c * p.x - s * p.y, base.position.y + s * p.x + c * p.y, kLift_m);
}

const char* support_name(int support) {
  return support == 1 ? "left" : support == 2 ? "right" : "double";
}

// The support polygon on the floor under the base: its outline and, for three vertices or more,
// its translucent fill.
Json support_polygon(const core::TelemetryRow& row, const kinematics::BasePose& base,
                     const Json& stamp) {
  Json support = entity("support_polygon", stamp);
  Json outline = Json::array();
  for (std::size_t v = 0; v < row.support_count; ++v) {
    outline.push_back(on_floor(base, row.support[v]));
  }
  if (row.support_count >= 3) {  // a fan from the first vertex: the hull is convex
    Json fill = Json::array();
    for (std::size_t v = 1; v + 1 < row.support_count; ++v) {
      fill.push_back(outline[0]);
      fill.push_back(outline[v]);
      fill.push_back(outline[v + 1]);
    }
    support["triangles"].push_back(Json{{"pose", identity_pose()},
                                        {"points", std::move(fill)},
                                        {"color", color(kSupportFill)},
                                        {"colors", Json::array()},
                                        {"indices", Json::array()}});
  }
  support["lines"].push_back(line_loop(std::move(outline), kSupport));
  return support;
}

}  // namespace

BalanceScene::BalanceScene(const RobotPoses& poses, std::span<const hal::FootInfo> feet,
                           double min_load_n)
    : feet_(feet.begin(), feet.end()),
      angles_(poses.order().size(), 0.0),
      poses_(feet_.size()),
      min_load_n_(min_load_n) {
  std::vector<std::string> links;
  for (const hal::FootInfo& foot : feet_) {
    links.push_back(foot.link);
    // The sole's outline: its cells in the order of their convex hull on the sole.
    std::array<balance::Point, hal::kMaxFootCells> cells{};
    for (std::size_t c = 0; c < foot.cells; ++c) {
      cells[c] = {foot.cell_position[c][0], foot.cell_position[c][1]};
    }
    balance::SupportPolygon hull;
    hull.build(std::span(cells.data(), foot.cells));
    std::vector<std::size_t>& outline = outlines_.emplace_back();
    for (const balance::Point& vertex : hull.vertices()) {
      for (std::size_t c = 0; c < foot.cells; ++c) {
        if (cells[c].x == vertex.x && cells[c].y == vertex.y) {
          outline.push_back(c);
          break;
        }
      }
    }
  }
  kinematics_ = poses.model().foot_kinematics(links, poses.order());
}

std::string BalanceScene::message(const core::TelemetryRow& row, const kinematics::BasePose& base,
                                  std::uint64_t unix_ns) {
  const Json stamp = timestamp(static_cast<std::int64_t>(unix_ns));
  for (std::size_t j = 0; j < angles_.size() && j < row.joint_count; ++j) {
    angles_[j] = row.joints[j].measured;
  }
  kinematics_->foot_poses(angles_, poses_);
  const std::array<double, 9> world_base = rotation(base);
  const std::array<double, 3> base_position{base.position.x, base.position.y, base.position.z};

  Json feet = entity("feet", stamp);
  for (std::size_t f = 0; f < feet_.size() && f < row.foot_count; ++f) {
    const balance::Pose& pose = poses_[f];
    double load = 0;
    for (std::size_t c = 0; c < feet_[f].cells; ++c) load += row.feet[f].force[c];
    Json outline = Json::array();
    for (const std::size_t c : outlines_[f]) {
      const auto in_world =
          apply(world_base, base_position,
                apply(pose.rotation, pose.translation, feet_[f].cell_position[c]));
      outline.push_back(point(in_world[0], in_world[1], in_world[2]));
    }
    const bool loaded = row.feet[f].valid && load >= min_load_n_;
    feet["lines"].push_back(line_loop(std::move(outline), loaded ? kLoaded : kUnloaded));
    feet["metadata"].push_back(
        key_value(feet_[f].name + ".load_n", row.feet[f].valid ? std::to_string(load) : "stale"));
  }
  Json update{{"deletions", Json::array({Json{{"timestamp", stamp}, {"type", 1}, {"id", ""}}})},
              {"entities", Json::array({std::move(feet)})}};  // type 1: ALL
  Json& entities = update["entities"];

  if (row.balance_valid) {
    entities.push_back(support_polygon(row, base, stamp));

    Json measured = entity("measured_zmp", stamp);
    measured["spheres"].push_back(sphere(on_floor(base, row.cop), kMeasured));
    measured["metadata"].push_back(key_value("margin_mm", std::to_string(row.margin * 1e3)));
    entities.push_back(std::move(measured));
  }
  if (row.walking) {
    Json planned = entity("planned_zmp", stamp);
    planned["spheres"].push_back(
        sphere(on_floor(base, {row.plan.zmp_x, row.plan.zmp_y}), kPlanned));
    planned["metadata"].push_back(key_value("support", support_name(row.plan.support)));
    planned["metadata"].push_back(
        key_value("plan_step", std::to_string(static_cast<long long>(row.plan.step))));
    planned["metadata"].push_back(key_value("phase", std::to_string(row.phase)));
    entities.push_back(std::move(planned));
  }
  return update.dump();
}

}  // namespace jointd::live
