#include "app/daemon_app.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>

#include <jointd/settings/document.hpp>
#include "config/daemon_config.hpp"
#include "kinematics/robot_model.hpp"
#include "loader/plugin_loader.hpp"

#ifndef JOINTD_INSTALL_PLUGIN_DIR
#define JOINTD_INSTALL_PLUGIN_DIR "/usr/local/lib/jointd/plugins"
#endif

namespace jointd::app {

namespace {

// Loads each plugin once and keeps it mapped for the life of the run.
class PluginCache {
 public:
  explicit PluginCache(std::vector<std::filesystem::path> dirs) : dirs_(std::move(dirs)) {}
  const jointd_controller_descriptor& get(std::string_view name) {
    auto found = plugins_.find(name);
    if (found == plugins_.end()) {
      found =
          plugins_.emplace(std::string(name), loader::load_controller_plugin_by_name(name, dirs_))
              .first;
      spdlog::debug("loaded controller plugin {} from {}", name, found->second.path().string());
    }
    return found->second.descriptor();
  }

 private:
  std::vector<std::filesystem::path> dirs_;
  std::map<std::string, loader::ControllerPlugin, std::less<>> plugins_;
};

std::vector<core::JointStack> build_stacks(const std::vector<hal::JointInfo>& joints,
                                           std::vector<config::JointSpec> specs,
                                           double joint_period, double trajectory_period) {
  std::vector<core::JointStack> stacks;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    core::JointStack stack;
    stack.info = joints[j];
    stack.position_gain = specs[j].position_gain;
    for (const config::StageSpec& stage : specs[j].stack) {
      const bool joint_rate = stage.descriptor->rate == JOINTD_RATE_JOINT;
      auto instance = std::make_unique<core::ControllerInstance>(
          *stage.descriptor, joints[j].name, joint_rate ? joint_period : trajectory_period,
          stage.params);
      if (joint_rate) {
        stack.velocity_stage = std::move(instance);
      } else {
        stack.trajectory_stages.push_back(std::move(instance));
      }
    }
    stacks.push_back(std::move(stack));
  }
  return stacks;
}

}  // namespace

std::vector<std::filesystem::path> default_plugin_dirs() {
  std::vector<std::filesystem::path> dirs;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path().parent_path() / "plugins");                     // build tree
    dirs.push_back(exe.parent_path().parent_path() / "lib" / "jointd" / "plugins");  // prefix
  }
  dirs.emplace_back(JOINTD_INSTALL_PLUGIN_DIR);
  return dirs;
}

std::unique_ptr<balance::BalanceEstimator> balance_estimator(
    const balance::BalanceSettings& settings, const hal::Backend& backend) {
  if (settings.urdf.empty() || backend.feet().empty()) return nullptr;
  const kinematics::RobotModel model = kinematics::RobotModel::from_file(settings.urdf);
  std::vector<std::string> joints;
  for (const hal::JointInfo& joint : backend.joints()) joints.push_back(joint.name);
  std::vector<std::string> links;
  for (const hal::FootInfo& foot : backend.feet()) links.push_back(foot.link);
  return std::make_unique<balance::BalanceEstimator>(
      backend.feet(), model.foot_kinematics(links, model.order(joints)), joints.size(), settings);
}

Assembly assemble(const RunOptions& options, const hal::Registry& backends) {
  Assembly a;
  a.document = settings::Document::load(options.config);
  const settings::Document& document = *a.document;
  settings::ConfigReader(document.section(""), "")
      .allow_only({"daemon", "hal", "motion", "joints", "supervisor", "balance", "setpoints"});
  a.settings = config::parse_daemon_settings(document);
  a.supervisor = config::parse_supervisor(document);
  a.balance_guard = config::parse_balance_guard(document);
  a.stabiliser = config::parse_stabiliser(document);
  const settings::ConfigReader hal_section(document.section("hal"), "hal");
  if (!hal_section.defined()) hal_section.fail("missing: the hardware backend's section");
  const settings::ConfigReader backend_name = hal_section["backend"];
  try {
    a.backend = backends.create(backend_name.text());
  } catch (const settings::ConfigError& e) {
    backend_name.fail(e.what());
  }
  a.backend->configure(document.section("hal"));
  const double trajectory_period =
      core::ControlLoop::Options{}.trajectory_period(a.backend->period());
  config::check_telemetry_rate(document, a.settings, trajectory_period);
  const std::vector<hal::JointInfo> joints(a.backend->joints().begin(), a.backend->joints().end());

  std::vector<std::filesystem::path> dirs = options.plugin_dirs;
  dirs.insert(dirs.end(), a.settings.plugin_dirs.begin(), a.settings.plugin_dirs.end());
  for (auto& d : default_plugin_dirs()) dirs.push_back(std::move(d));
  auto plugins = std::make_shared<PluginCache>(dirs);
  a.plugins = plugins;
  auto specs = config::parse_joints(
      document, joints, [&plugins](std::string_view name) -> const jointd_controller_descriptor& {
        return plugins->get(name);
      });
  config::MotionLibrary library = config::parse_motions(document, joints);
  std::vector<std::unique_ptr<motion::CyclicMotion>> motions;
  for (config::LoadedMotion& loaded : library.motions) {
    motions.push_back(std::move(loaded.motion));
    a.motion_hashes.push_back(loaded.hash);
  }
  a.trajectory = std::make_unique<motion::Trajectory>(std::move(motions), library.names,
                                                      library.run, library.settle_s);
  a.stream = config::parse_stream_settings(document, library.limits);
  a.motion_start = config::parse_motion_settings(document).start_for(a.backend->drives_hardware());
  a.stacks = build_stacks(joints, std::move(specs), a.backend->period(), trajectory_period);
  a.balance = balance_estimator(config::parse_balance(document), *a.backend);
  return a;
}

core::ControlLoop::Options loop_options(const Assembly& assembly, const RunOptions& run) {
  core::ControlLoop::Options options;
  options.duration_s = run.duration_s;
  options.supervisor = assembly.supervisor;
  options.balance_guard = assembly.balance_guard;
  options.stabiliser = assembly.stabiliser;
  options.stream = assembly.stream;
  options.stage_timing = assembly.settings.stage_timing;
  options.telemetry_every = config::telemetry_every(
      assembly.settings.telemetry_rate_hz, options.trajectory_period(assembly.backend->period()));
  return options;
}

std::unique_ptr<core::ControlLoop> build_loop(Assembly& assembly,
                                              const core::ControlLoop::Options& options,
                                              hal::Backend& backend) {
  auto loop = std::make_unique<core::ControlLoop>(backend, std::move(assembly.stacks),
                                                  std::move(assembly.trajectory), options);
  if (assembly.balance) loop->attach_balance(std::move(assembly.balance));
  loop->prepare();
  return loop;
}

}  // namespace jointd::app
