// Foxglove's parameters (app/foxglove_parameters.hpp) through the control socket's own methods,
// in-process on the mock backend with the loop ticked by the test: names are
// <joint>.<controller>.<param>, values keep their types, a set is answered once the RT thread
// applied it and the control socket's params.get agrees, a refusal (out of range, not an operator,
// a malformed name) leaves the value and says why, and the audit line names the Foxglove client.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "app/foxglove_parameters.hpp"
#include "control_mock.hpp"
#include "local_daemon.hpp"

namespace jointd::test {
namespace {

using control::Json;

constexpr const char* kClient = "foxglove client 127.0.0.1:51234";

class FoxgloveParameters : public ::testing::Test {
 protected:
  FoxgloveParameters()
      : state_dir_(std::filesystem::temp_directory_path() /
                   ("jointd-foxglove-params-" + std::to_string(::getpid()))),
        daemon_(kConfig, JOINTD_PLUGIN_BUILD_DIR, state_dir_) {}
  ~FoxgloveParameters() override { std::filesystem::remove_all(state_dir_); }

  // Polls until answered, the loop ticking meanwhile; how many ticks it took in `ticks`.
  live::ParameterAnswer answer(const live::ParameterPoll& poll, std::size_t* ticks = nullptr) {
    std::size_t waited = 0;
    for (;;) {
      if (std::optional<live::ParameterAnswer> answer = poll()) {
        if (ticks != nullptr) *ticks = waited;
        return *answer;
      }
      daemon_.tick(1);
      ++waited;
    }
  }
  static Json by_name(const Json& parameters, const std::string& name) {
    for (const Json& p : parameters) {
      if (p["name"] == name) return p;
    }
    ADD_FAILURE() << name << " not in " << parameters;
    return Json();
  }
  double socket_value(const char* joints, const char* param) {
    return daemon_.call("params.get",
                        {{"joints", joints}, {"param", param}})["result"]["params"][0]["value"];
  }
  app::FoxgloveParameters store(control::Access access) {
    return app::FoxgloveParameters(daemon_.dispatcher(), access);
  }

  std::filesystem::path state_dir_;
  LocalDaemon daemon_;
};

TEST_F(FoxgloveParameters, EveryParameterWithItsType) {
  app::FoxgloveParameters params = store(control::Access::kReadOnly);
  const live::ParameterAnswer all = answer(params.get({}, kClient));
  EXPECT_TRUE(all.problems.empty());
  EXPECT_EQ(by_name(all.parameters, "knee.fam.alpha"),
            (Json{{"name", "knee.fam.alpha"}, {"value", 0.05}, {"type", "float64"}}));
  EXPECT_EQ(by_name(all.parameters, "knee.fam.learning")["value"], true);
  EXPECT_EQ(by_name(all.parameters, "knee.fam.update_rule")["value"], "weighted");
  EXPECT_EQ(by_name(all.parameters, "hip.pi.output_limit")["value"], 12.0);
  // As many as params.list has.
  const Json list = daemon_.call("params.list", {{"joints", "all"}});
  EXPECT_EQ(all.parameters.size(), list["result"]["params"].size());
}

TEST_F(FoxgloveParameters, NamesThatAreNoParameterAreTold) {
  app::FoxgloveParameters params = store(control::Access::kReadOnly);
  const live::ParameterAnswer got =
      answer(params.get({"hip.pi.kp", "knee.fam.nope", "alpha", "ankle.pi.kp"}, kClient));
  ASSERT_EQ(got.parameters.size(), 1u);
  EXPECT_EQ(got.parameters[0]["name"], "hip.pi.kp");
  EXPECT_EQ(got.parameters[0]["value"], 20.0);
  ASSERT_EQ(got.problems.size(), 3u);
  EXPECT_NE(got.problems[0].find("alpha: not a parameter name"), std::string::npos)
      << got.problems[0];
  EXPECT_NE(got.problems[1].find("knee.fam.nope: joint knee has no parameter"), std::string::npos)
      << got.problems[1];
  EXPECT_NE(got.problems[2].find("ankle.pi.kp: "), std::string::npos) << got.problems[2];
}

TEST_F(FoxgloveParameters, ASetIsAnsweredOnceTheLoopAppliedItAndLogged) {
  std::ostringstream log;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log)));
  app::FoxgloveParameters params = store(control::Access::kOperator);
  std::size_t ticks = 0;
  const live::ParameterAnswer set =
      answer(params.set(Json::array({{{"name", "knee.fam.alpha"}, {"value", 0.1}},
                                     {{"name", "hip.pi.kp"}, {"value", 50}, {"type", "float64"}}}),
                        kClient),
             &ticks);
  spdlog::set_default_logger(previous);
  EXPECT_GT(ticks, 0u) << "answered before the RT thread took it";
  EXPECT_TRUE(set.problems.empty()) << set.problems.front();
  EXPECT_EQ(by_name(set.parameters, "knee.fam.alpha")["value"], 0.1);
  EXPECT_EQ(by_name(set.parameters, "hip.pi.kp")["value"], 50.0);
  EXPECT_EQ(socket_value("knee", "fam.alpha"), 0.1);
  EXPECT_EQ(socket_value("hip", "pi.kp"), 50.0);
  const std::string text = log.str();
  EXPECT_NE(text.find(std::string("control: ") + kClient +
                      " params.set: knee fam.alpha 0.05 -> 0.1 from tick "),
            std::string::npos)
      << text;
}

TEST_F(FoxgloveParameters, ARefusedSetLeavesTheValueAndSaysWhy) {
  app::FoxgloveParameters params = store(control::Access::kOperator);
  const live::ParameterAnswer set =
      answer(params.set(Json::array({{{"name", "knee.fam.alpha"}, {"value", 50}},
                                     {{"name", "knee.fam.learning"}},
                                     {{"name", "hip.pi.kp"}, {"value", Json::array({1, 2})}}}),
                        kClient));
  ASSERT_EQ(set.problems.size(), 3u);
  EXPECT_NE(set.problems[0].find("knee.fam.learning not set: jointd's parameters cannot be unset"),
            std::string::npos)
      << set.problems[0];
  EXPECT_NE(set.problems[1].find("hip.pi.kp not set: [1,2] is not a single value"),
            std::string::npos)
      << set.problems[1];
  EXPECT_NE(set.problems[2].find("knee.fam.alpha not set: joint knee: fam.alpha: 50 is outside"),
            std::string::npos)
      << set.problems[2];
  EXPECT_EQ(by_name(set.parameters, "knee.fam.alpha")["value"], 0.05);
  EXPECT_EQ(by_name(set.parameters, "knee.fam.learning")["value"], true);
  EXPECT_EQ(socket_value("knee", "fam.alpha"), 0.05);
}

TEST_F(FoxgloveParameters, AReadOnlyClientSetsNothing) {
  app::FoxgloveParameters params = store(control::Access::kReadOnly);
  const live::ParameterAnswer set =
      answer(params.set(Json::array({{{"name", "knee.fam.alpha"}, {"value", 0.1}}}), kClient));
  ASSERT_EQ(set.problems.size(), 1u);
  EXPECT_NE(set.problems[0].find(std::string(kClient) + " may only read"), std::string::npos)
      << set.problems[0];
  EXPECT_EQ(by_name(set.parameters, "knee.fam.alpha")["value"], 0.05);
  EXPECT_EQ(socket_value("knee", "fam.alpha"), 0.05);
}

}  // namespace
}  // namespace jointd::test
