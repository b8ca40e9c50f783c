// What the live view's link poses cost the daemon's main thread at the telemetry rate: one
// RobotModel::update() for GuRoo's 21 joints (23 transforms), against its peers in the same run:
// building the model from the URDF text once (parse + KDL tree) and KDL's tree solver for one
// link's pose in the base frame.
#include "kinematics/robot_model.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using jointd::kinematics::RobotModel;

const RobotModel& guroo() {
  static const RobotModel model =
      RobotModel::from_file(std::filesystem::path(JOINTD_SOURCE_DIR) / "config/guroo.urdf");
  return model;
}

void BM_UpdateAllLinks(benchmark::State& state) {
  const RobotModel& model = guroo();
  const auto order = model.order(model.joint_names());
  auto poses = model.frame_transforms();
  std::vector<double> positions(order.size(), 0.2);
  for (auto _ : state) {
    positions[0] += 1e-9;  // new angles each time, as from the telemetry ring
    model.update(order, positions, {{0, 0, 0.78}, 0.01, 0.02, 0.03}, poses);
    benchmark::DoNotOptimize(poses.data());
    benchmark::ClobberMemory();
  }
  state.counters["transforms"] = static_cast<double>(poses.size());
}
BENCHMARK(BM_UpdateAllLinks);

void BM_BuildModelFromUrdf(benchmark::State& state) {
  const std::string urdf = guroo().urdf();
  for (auto _ : state) benchmark::DoNotOptimize(RobotModel::from_text(urdf, "guroo.urdf"));
}
BENCHMARK(BM_BuildModelFromUrdf);

void BM_TreeSolverOneFootInBase(benchmark::State& state) {
  const RobotModel& model = guroo();
  for (auto _ : state)
    benchmark::DoNotOptimize(model.pose_in_base("l_foot", {{"l_knee_pitch", 0.5}}));
}
BENCHMARK(BM_TreeSolverOneFootInBase);

}  // namespace

BENCHMARK_MAIN();
