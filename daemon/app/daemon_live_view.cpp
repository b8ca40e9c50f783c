// The daemon's live view and recording: the Foxglove server and the MCAP file opened, and what
// the main thread publishes and records on them (the loop's rows, cycles, health, log lines).
#include <spdlog/spdlog.h>

#include <csignal>

#include "app/daemon.hpp"
#include "live/channels.hpp"
#include "live/log_sink.hpp"

namespace jointd::app {

namespace {

// How often /jointd/health is published while a client subscribes to it.
constexpr std::chrono::seconds kHealthInterval{1};

}  // namespace

std::optional<int> Daemon::open_live_view() {
  const live::FoxgloveSettings& settings = daemon_settings().foxglove;
  if (settings.listen.empty() && options_.record.empty()) return std::nullopt;
  try {
    if (!settings.urdf.empty()) {
      std::vector<std::string> hal_order;  // the telemetry rows' joint order
      for (const hal::JointInfo& joint : assembly_.backend->joints())
        hal_order.push_back(joint.name);
      robot_poses_.emplace(kinematics::RobotModel::from_file(settings.urdf), hal_order);
      for (const std::string& name : robot_poses_->order().unmatched()) {
        spdlog::warn("joint {} is not in {}: left out of /jointd/transforms", name,
                     settings.urdf.string());
      }
      if (!assembly_.backend->feet().empty()) {
        balance_scene_.emplace(
            *robot_poses_, assembly_.backend->feet(),
            assembly_.balance ? assembly_.balance->settings().min_foot_load_n : 0.0);
      }
    }
    if (settings.listen.empty()) return std::nullopt;  // the robot's model for a recording only
    live_ = std::make_unique<live::FoxgloveServer>(
        settings, live::channels_for(robot_poses_.has_value(), balance_scene_.has_value()));
    if (robot_poses_) {
      live_->latch(live::kRobotDescription,
                   live::robot_description_message(robot_poses_->model().urdf()));
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRuntimeError;
  }
  std::signal(SIGPIPE, SIG_IGN);
  return std::nullopt;
}

std::optional<int> Daemon::open_recording() {
  if (options_.record.empty()) return std::nullopt;
  try {
    recorder_.emplace(options_.record,
                      live::channels_for(robot_poses_.has_value(), balance_scene_.has_value()));
    if (robot_poses_) {
      record(live::kRobotDescription, 0.0,
             live::robot_description_message(robot_poses_->model().urdf()));
    }
  } catch (const live::McapWriteError& e) {
    spdlog::error("cannot record: {}", e.what());
    return kExitRuntimeError;
  }
  return std::nullopt;
}

void Daemon::install_log_sink() {
  if (!live_ && !recorder_) return;
  // Added while only this thread logs; taken out in shut_down(), before live_ goes.
  live_log_sink_ = std::make_shared<live::LogSink>(live_.get(), recorder_.has_value());
  spdlog::default_logger()->sinks().push_back(live_log_sink_);
}

void Daemon::record_log_lines() {
  if (!recorder_ || !live_log_sink_) return;
  const double now = loop_->time();
  for (const std::string& line : live_log_sink_->take_recorded()) {
    if (recorder_) record(live::kLog, now, line);
  }
}

void Daemon::publish_health(Clock::time_point now) {
  if (now < next_health_ || !wanted(live::kHealth)) return;
  next_health_ = now + kHealthInterval;
  publish(live::kHealth, loop_->time(), live::health_message(service_->stats()));
}

// The transforms carry their own stamp: the loop's time in a recording (as its log times), the
// Unix clock live (lockstep's simulated time may run ahead of it).
void Daemon::publish_transforms(const core::TelemetryRow& row) {
  const auto loop_ns = static_cast<std::uint64_t>(row.time * 1e9);
  if (recorder_) record(live::kTransforms, row.time, robot_poses_->message(row, loop_ns));
  if (live_ && live_->subscribed(live::kTransforms)) {
    live_->publish(live::kTransforms, live::unix_now_ns(),
                   robot_poses_->message(row, live_start_ns_ + loop_ns));
  }
}

// Stamped as the transforms are, which place the robot it is drawn beside.
void Daemon::publish_balance(const core::TelemetryRow& row) {
  const auto loop_ns = static_cast<std::uint64_t>(row.time * 1e9);
  const kinematics::BasePose base = robot_poses_->base(row);
  if (recorder_) record(live::kBalance, row.time, balance_scene_->message(row, base, loop_ns));
  if (live_ && live_->subscribed(live::kBalance)) {
    live_->publish(live::kBalance, live::unix_now_ns(),
                   balance_scene_->message(row, base, live_start_ns_ + loop_ns));
  }
}

bool Daemon::wanted(live::Channel channel) const noexcept {
  return recorder_ || (live_ && live_->subscribed(channel));
}

void Daemon::record(live::Channel channel, double loop_time_s, std::string_view payload) {
  try {
    recorder_->record(channel, loop_time_s, payload);
  } catch (const live::McapWriteError& e) {
    // The run goes on (the robot is mid-motion); the recording ends here and the exit says so.
    spdlog::error("recording stopped: {}", e.what());
    recorder_.reset();
    live_log_sink_->stop_recording();
    recording_failed_ = true;
  }
}

void Daemon::publish(live::Channel channel, double loop_time_s, std::string payload) {
  if (recorder_) record(channel, loop_time_s, payload);
  if (live_ && live_->subscribed(channel)) {
    live_->publish(channel, live::unix_now_ns(), std::move(payload));
  }
}

void Daemon::close_recording() {
  if (!recorder_) return;
  record_log_lines();
  if (const std::uint64_t lost = live_log_sink_->stop_recording(); lost > 0) {
    spdlog::warn("{} log lines not recorded: the main thread fell behind", lost);
  }
  try {
    recorder_->close();
    spdlog::info("recorded the live view's channels in {}", recorder_->path().string());
  } catch (const live::McapWriteError& e) {
    spdlog::error("recording not finished: {}", e.what());
    recording_failed_ = true;
  }
  recorder_.reset();
}

}  // namespace jointd::app
