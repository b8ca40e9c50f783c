// Set-points streamed from outside (setpoints.start/send/stop) against the real control loop on the
// mock backend, ticked by the test: a stream starts only from a held motion; a sample reaches the
// joints at the next trajectory tick; limits are refused naming the joint; a stream that stops
// holds its posture after the timeout and says so; the knee's FAM table does not change while it
// streams (and does once the motion runs again); the sends are counted, not audited one by one.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "control_mock.hpp"
#include "local_daemon.hpp"

namespace jointd::test {
namespace {

using control::Json;

constexpr std::size_t kDivider = 5;  // joint-loop ticks per trajectory tick
constexpr double kTrajectoryPeriod = 0.02;

class SetpointStream : public ::testing::Test {
 protected:
  SetpointStream()
      : dir_(std::filesystem::temp_directory_path() /
             ("jointd-stream-" + std::to_string(::getpid()))),
        daemon_(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir_) {}
  ~SetpointStream() override { std::filesystem::remove_all(dir_); }

  // The motion stopped at the end of its cycle, holding its rest posture.
  void hold_motion() {
    for (std::size_t i = 0; i < kTicksPerCycle && !daemon_.loop().motion_running(); ++i) {
      daemon_.tick(1);  // past the settle
    }
    ASSERT_TRUE(daemon_.call("motion.stop").contains("result"));
    for (std::size_t i = 0; i < 3 * kTicksPerCycle && daemon_.loop().motion_running(); ++i) {
      daemon_.tick(1);
    }
    ASSERT_FALSE(daemon_.loop().motion_running());
  }
  Json start() {
    const Json started = daemon_.call("setpoints.start");
    EXPECT_TRUE(started.contains("result")) << started;
    return started.value("result", Json::object());
  }
  // The knee's FAM table as its learner exports it (the test is the RT thread: between ticks).
  std::vector<std::byte> knee_table() {
    core::ControllerInstance& fam = *daemon_.loop().joints()[0].trajectory_stages.at(0);
    std::vector<std::byte> blob(fam.learner()->state_size(fam.handle()));
    EXPECT_EQ(fam.learner()->export_state(fam.handle(), blob.data(), blob.size()), 0);
    return blob;
  }
  // Ticks until the next trajectory tick's telemetry row, which it returns.
  core::TelemetryRow next_row() {
    daemon_.loop().telemetry().drain([](const core::TelemetryRow&) {});
    core::TelemetryRow latest;
    bool found = false;
    for (std::size_t i = 0; i < kDivider && !found; ++i) {
      daemon_.tick(1);
      daemon_.loop().telemetry().drain([&](const core::TelemetryRow& row) {
        latest = row;
        found = true;
      });
    }
    EXPECT_TRUE(found);
    return latest;
  }
  Json stream_stats() { return daemon_.call("stats")["result"]["setpoints"]; }

  std::filesystem::path dir_;
  LocalDaemon daemon_;
};

TEST_F(SetpointStream, StartsOnlyFromAHeldMotion) {
  daemon_.tick(100);  // settling into the crouch
  const Json refused = daemon_.call("setpoints.start");
  ASSERT_TRUE(refused.contains("error")) << refused;
  EXPECT_EQ(refused["error"]["code"], control::kRefused);
  EXPECT_NE(refused["error"]["message"].get<std::string>().find("motion.stop"), std::string::npos);
  const Json send = daemon_.call("setpoints.send", {{"joints", {{"knee", 0.2}}}});
  ASSERT_TRUE(send.contains("error"));
  EXPECT_NE(send["error"]["message"].get<std::string>().find("setpoints.start"), std::string::npos);

  hold_motion();
  const Json started = start();
  // The posture it starts at is the held rest posture (the knee's at 10 deg, plus nothing the
  // FAM corrects: its table is still zero at phase 0 in the first cycles).
  EXPECT_NEAR(started["posture_rad"]["knee"].get<double>(), 10 * std::numbers::pi / 180, 1e-3);
  EXPECT_EQ(started["period_s"], kTrajectoryPeriod);
  EXPECT_EQ(stream_stats()["state"], "streaming");
  EXPECT_FALSE(daemon_.call("stats")["result"]["motion_waiting"].get<bool>());
}

TEST_F(SetpointStream, ASampleReachesTheJointsAtTheNextTrajectoryTick) {
  hold_motion();
  const double knee = start()["posture_rad"]["knee"].get<double>();
  daemon_.tick(2);  // somewhere between two trajectory ticks
  const Json sent =
      daemon_.call("setpoints.send", {{"joints", {{"knee", {knee + 0.02, 0.5}}, {"hip", -0.01}}}});
  ASSERT_TRUE(sent.contains("result")) << sent;
  const core::TelemetryRow row = next_row();
  EXPECT_EQ(row.joints[0].desired, knee + 0.02);
  EXPECT_EQ(row.joints[1].desired, -0.01);
  EXPECT_EQ(row.joints[0].correction, 0.0) << "no correction while streaming";
  EXPECT_EQ(daemon_.loop().stream().setpoints().velocity[0], 0.5);
  // The notification form: no answer, the same effect.
  EXPECT_EQ(daemon_.request(
                R"({"jsonrpc":"2.0","method":"setpoints.send","params":{"joints":{"knee":0.2}}})"),
            "");
  EXPECT_EQ(next_row().joints[0].desired, 0.2);
  EXPECT_EQ(stream_stats()["messages"], 2);
  EXPECT_EQ(stream_stats()["samples"], 2);
}

TEST_F(SetpointStream, LimitsAreRefusedNamingTheJointAndNothingIsPublished) {
  hold_motion();
  const Json posture = start()["posture_rad"];
  const double knee = posture["knee"].get<double>();
  const auto refusal = [&](const Json& joints) {
    const Json reply = daemon_.call("setpoints.send", {{"joints", joints}});
    EXPECT_TRUE(reply.contains("error")) << reply;
    return reply.value("error", Json::object());
  };
  // The hip's range is [-1, 1] rad; its sample is refused and the knee's beside it too.
  const Json range = refusal({{"knee", knee + 0.01}, {"hip", 1.2}});
  EXPECT_EQ(range["code"], control::kRefused);
  EXPECT_EQ(range["data"]["joint"], "hip");
  EXPECT_NE(range["message"].get<std::string>().find("hip: 1.2000 rad is outside its range "
                                                     "[-1.0000, 1.0000] rad"),
            std::string::npos)
      << range;
  // motion.limits' default: 180 deg/s.
  const Json velocity = refusal({{"knee", {knee, 3.5}}});
  EXPECT_EQ(velocity["data"]["joint"], "knee");
  EXPECT_NE(velocity["message"].get<std::string>().find("beyond its velocity limit of 3.142 "
                                                        "rad/s"),
            std::string::npos)
      << velocity;
  // 0.1 rad in one 20 ms tick is 5 rad/s.
  const Json step = refusal({{"knee", knee + 0.1}});
  EXPECT_EQ(step["data"]["limit"], "velocity");
  EXPECT_NE(step["message"].get<std::string>().find("5.000 rad/s"), std::string::npos) << step;
  EXPECT_EQ(refusal({{"wrist", 0.0}})["code"], control::kInvalidParams);
  EXPECT_EQ(refusal({{"knee", "up"}})["code"], control::kInvalidParams);

  const core::TelemetryRow row = next_row();
  EXPECT_EQ(row.joints[0].desired, knee) << "a refused sample moves nothing";
  EXPECT_EQ(row.joints[1].desired, posture["hip"].get<double>());
  EXPECT_EQ(stream_stats()["refused"], 5);
  EXPECT_EQ(stream_stats()["samples"], 0);
}

TEST_F(SetpointStream, AStreamThatStopsHoldsAfterTheTimeoutAndSaysSo) {
  hold_motion();
  double knee = start()["posture_rad"]["knee"].get<double>();
  // Moving at 1 rad/s for 10 trajectory ticks, then nothing.
  for (int i = 0; i < 10; ++i) {
    knee += 0.02;
    ASSERT_TRUE(
        daemon_.call("setpoints.send", {{"joints", {{"knee", {knee, 1.0}}}}}).contains("result"));
    next_row();
  }
  EXPECT_TRUE(daemon_.stream_events().empty());
  // The timeout is 0.2 s: 10 trajectory ticks without a sample still stream, the 11th holds.
  for (int i = 0; i < 10; ++i) next_row();
  EXPECT_EQ(stream_stats()["state"], "streaming");
  EXPECT_EQ(daemon_.loop().stream().setpoints().velocity[0], 1.0);
  const core::TelemetryRow held = next_row();
  EXPECT_EQ(stream_stats()["state"], "holding");
  EXPECT_EQ(stream_stats()["holds"], 1);
  EXPECT_EQ(held.joints[0].desired, knee) << "held where the last sample was: no step";
  EXPECT_EQ(daemon_.loop().stream().setpoints().velocity[0], 0.0);
  const std::vector<std::string> events = daemon_.stream_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("no sample for 0.2 s: holding the last posture"), std::string::npos);
  EXPECT_TRUE(daemon_.stream_events().empty()) << "told once";
  // The next message's reply says so, and moves the stream on.
  const Json next = daemon_.call("setpoints.send", {{"joints", {{"knee", knee}}}});
  EXPECT_EQ(next["result"]["held"], true) << next;
  EXPECT_EQ(next["result"]["state"], "holding");
  next_row();
  EXPECT_EQ(stream_stats()["state"], "streaming");
  EXPECT_EQ(daemon_.call("setpoints.send", {{"joints", {{"knee", knee}}}})["result"]["held"],
            false);
}

TEST_F(SetpointStream, LearningIsFrozenWhileStreaming) {
  daemon_.tick(2 * kTicksPerCycle);  // the FAM learns its first cycles (no warm-up here)
  hold_motion();
  const std::vector<std::byte> before = knee_table();
  const Json posture = start()["posture_rad"];
  const double rest = posture["knee"].get<double>();
  // Two seconds of a knee swing the FAM would learn from, were it on: 0.2 rad at 0.5 Hz.
  for (int i = 1; i <= 100; ++i) {
    const double t = i * kTrajectoryPeriod;
    const double w = std::numbers::pi;
    const double q = rest + 0.1 * (1 - std::cos(w * t));
    const Json sent =
        daemon_.call("setpoints.send", {{"joints", {{"knee", {q, 0.1 * w * std::sin(w * t)}}}}});
    ASSERT_TRUE(sent.contains("result")) << sent;
    const core::TelemetryRow row = next_row();
    ASSERT_EQ(row.joints[0].correction, 0.0);
  }
  EXPECT_EQ(knee_table(), before) << "not one cell changed";

  // setpoints.stop: the motion waits; motion.start settles from the streamed posture (no step)
  // and the FAM learns again.
  const double last = daemon_.loop().stream().setpoints().position[0];
  const Json stopped = daemon_.call("setpoints.stop");
  EXPECT_EQ(stopped["result"]["messages"], 100) << stopped;
  EXPECT_TRUE(daemon_.loop().motion_waiting());
  ASSERT_TRUE(daemon_.call("motion.start").contains("result"));
  EXPECT_NEAR(next_row().joints[0].desired, last, 1e-4);
  daemon_.tick(3 * kTicksPerCycle);
  EXPECT_NE(knee_table(), before) << "the FAM learns when the motion runs";
}

TEST_F(SetpointStream, SendsAreCountedAndTheStartAndStopAudited) {
  std::ostringstream text;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(text)));
  hold_motion();
  const double knee = start()["posture_rad"]["knee"].get<double>();
  for (int i = 0; i < 20; ++i) {
    daemon_.call("setpoints.send", {{"joints", {{"knee", knee}}}});
    next_row();
  }
  daemon_.call("setpoints.stop");
  spdlog::set_default_logger(previous);
  const std::string log = text.str();
  EXPECT_NE(log.find("setpoints.start: set-point stream"), std::string::npos) << log;
  EXPECT_NE(log.find("stopped: 20 messages, 0 refused, 0 holds"), std::string::npos) << log;
  EXPECT_EQ(log.find("setpoints.send"), std::string::npos) << log;
}

TEST_F(SetpointStream, DisarmingEndsTheStreamAndSaysWhy) {
  hold_motion();
  start();
  ASSERT_TRUE(daemon_.call("drives.disarm").contains("result"));
  next_row();
  EXPECT_EQ(stream_stats()["state"], "off");
  EXPECT_NE(stream_stats()["ended"].get<std::string>().find("drives"), std::string::npos);
  const std::vector<std::string> events = daemon_.stream_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("the drives are not armed"), std::string::npos);
  const Json send = daemon_.call("setpoints.send", {{"joints", {{"knee", 0.2}}}});
  EXPECT_NE(send["error"]["message"].get<std::string>().find("has ended"), std::string::npos);
}

}  // namespace
}  // namespace jointd::test
