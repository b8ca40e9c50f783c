// The control socket's JSON-RPC 2.0 layer on its own: every kind of malformed line gets the error
// the spec prescribes (its own examples too), notifications are never answered, batches come back
// as arrays, a handler may answer later, the peer policy admits exactly who it should, a
// read-only peer is refused what only operators may do, and every operator call is logged.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <sstream>
#include <string>

#include "control/dispatcher.hpp"
#include "control/json_rpc.hpp"
#include "control/server.hpp"

namespace jointd::control {
namespace {

class NoSession : public Session {
 public:
  explicit NoSession(Access access = Access::kOperator) : peer_{4242, 1234, access, {}} {}
  const Peer& peer() const override { return peer_; }
  void subscribe(std::string_view, bool) override {}

 private:
  Peer peer_;
};

Json answer(Dispatcher& dispatcher, std::string_view line) {
  NoSession session;
  Exchange exchange = dispatcher.handle(line, session);
  EXPECT_TRUE(exchange.poll());
  const std::string response = exchange.response();
  return response.empty() ? Json() : Json::parse(response);
}

// A dispatcher with two methods: echo and fail.
void add_test_methods(Dispatcher& dispatcher) {
  dispatcher.add({"echo", "text", "returns its text"}, [](const Params& params, Session&) -> Reply {
    params.allow_only({"text"});
    return Json{{"text", params.string("text")}};
  });
  dispatcher.add({"fail", "", "throws"}, [](const Params&, Session&) -> Reply {
    throw std::runtime_error("broken handler");
  });
}

int error_code(const Json& message) {
  return message.at("error").at("code").get<int>();
}

TEST(JsonRpc, AnswersARequestWithItsId) {
  Dispatcher d;
  add_test_methods(d);
  const Json a = answer(d, R"({"jsonrpc":"2.0","id":"x1","method":"echo","params":{"text":"hi"}})");
  EXPECT_EQ(a["jsonrpc"], "2.0");
  EXPECT_EQ(a["id"], "x1");
  EXPECT_EQ(a["result"]["text"], "hi");
  EXPECT_FALSE(a.contains("error"));
}

struct Malformed {
  const char* name;
  const char* line;
  int code;
  const char* words;  // expected in the message
};

void PrintTo(const Malformed& m, std::ostream* os) {
  *os << m.name;
}

class MalformedLines : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedLines, GetTheSpecifiedError) {
  Dispatcher d;
  add_test_methods(d);
  const Json a = answer(d, GetParam().line);
  ASSERT_TRUE(a.contains("error")) << a;
  EXPECT_EQ(error_code(a), GetParam().code) << a;
  EXPECT_NE(a["error"]["message"].get<std::string>().find(GetParam().words), std::string::npos)
      << a;
  EXPECT_EQ(d.counters().errors, 1u);
}

INSTANTIATE_TEST_SUITE_P(
    JsonRpc, MalformedLines,
    ::testing::Values(
        Malformed{"NotJson", "hello", kParseError, "parse error"},
        Malformed{"TruncatedJson", R"({"jsonrpc":"2.0","id":1,"met)", kParseError, "parse error"},
        Malformed{"TrailingGarbage", R"({"jsonrpc":"2.0","id":1,"method":"echo"} x)", kParseError,
                  "parse error"},
        Malformed{"NotAnObject", "42", kInvalidRequest, "expected an object"},
        Malformed{"NoVersion", R"({"id":1,"method":"echo"})", kInvalidRequest, "jsonrpc"},
        Malformed{"WrongVersion", R"({"jsonrpc":"1.0","id":1,"method":"echo"})", kInvalidRequest,
                  "jsonrpc"},
        Malformed{"MethodNotAString", R"({"jsonrpc":"2.0","id":1,"method":7})", kInvalidRequest,
                  "method"},
        Malformed{"IdAnObject", R"({"jsonrpc":"2.0","id":{},"method":"echo"})", kInvalidRequest,
                  "id must be"},
        Malformed{"ParamsAString", R"({"jsonrpc":"2.0","id":1,"method":"echo","params":"x"})",
                  kInvalidRequest, "params must be an object"},
        Malformed{"ParamsByPosition", R"({"jsonrpc":"2.0","id":1,"method":"echo","params":["x"]})",
                  kInvalidParams, "named parameters"},
        Malformed{"UnknownMethod", R"({"jsonrpc":"2.0","id":1,"method":"ech0"})", kMethodNotFound,
                  "ech0"},
        Malformed{"MissingParam", R"({"jsonrpc":"2.0","id":1,"method":"echo"})", kInvalidParams,
                  "missing parameter \"text\""},
        Malformed{"WrongType", R"({"jsonrpc":"2.0","id":1,"method":"echo","params":{"text":3}})",
                  kInvalidParams, "\"text\" must be a string, not number"},
        Malformed{"UnknownParam",
                  R"({"jsonrpc":"2.0","id":1,"method":"echo","params":{"text":"a","txet":1}})",
                  kInvalidParams, "unknown parameter \"txet\""},
        Malformed{"EmptyBatch", "[]", kInvalidRequest, "empty batch"},
        Malformed{
            "TooDeep",
            "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]",
            kInvalidRequest, "nested deeper than 32"},
        Malformed{"HandlerThrows", R"({"jsonrpc":"2.0","id":1,"method":"fail"})", kInternalError,
                  "broken handler"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(JsonRpc, BracketsInsideStringsDoNotCountAsNesting) {
  Dispatcher d;
  add_test_methods(d);
  const std::string text(100, '[');
  const Json a = answer(
      d, R"({"jsonrpc":"2.0","id":1,"method":"echo","params":{"text":")" + text + R"(\"["}})");
  EXPECT_EQ(a["result"]["text"], text + "\"[");
}

TEST(JsonRpc, NotificationsAreNeverAnsweredEvenWhenTheyFail) {
  Dispatcher d;
  add_test_methods(d);
  NoSession session;
  for (const char* line :
       {R"({"jsonrpc":"2.0","method":"echo","params":{"text":"x"}})",
        R"({"jsonrpc":"2.0","method":"nope"})", R"({"jsonrpc":"2.0","method":"fail"})"}) {
    Exchange exchange = d.handle(line, session);
    EXPECT_TRUE(exchange.poll());
    EXPECT_EQ(exchange.response(), "") << line;
  }
}

TEST(JsonRpc, ABatchIsAnsweredAsAnArrayWithoutItsNotifications) {
  Dispatcher d;
  add_test_methods(d);
  const Json a = answer(d, R"([{"jsonrpc":"2.0","id":1,"method":"echo","params":{"text":"a"}},
                              {"jsonrpc":"2.0","method":"echo","params":{"text":"n"}},
                              5,
                              {"jsonrpc":"2.0","id":2,"method":"nope"}])");
  ASSERT_TRUE(a.is_array()) << a;
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0]["result"]["text"], "a");
  EXPECT_EQ(error_code(a[1]), kInvalidRequest);
  EXPECT_TRUE(a[1]["id"].is_null());
  EXPECT_EQ(error_code(a[2]), kMethodNotFound);
  EXPECT_EQ(a[2]["id"], 2);
}

TEST(JsonRpc, ABatchLargerThanTheLimitIsOneError) {
  Dispatcher d(ParseLimits{32, 3});
  const Json a = answer(d, "[1,2,3,4]");
  EXPECT_EQ(error_code(a), kInvalidRequest);
  EXPECT_NE(a["error"]["message"].get<std::string>().find("at most 3"), std::string::npos);
}

TEST(JsonRpc, AReplyCanArriveAfterPolls) {
  Dispatcher d;
  int polls_left = 3;
  d.add({"slow", "", "answers on the third poll"}, [&](const Params&, Session&) {
    return Reply::later([&]() -> std::optional<Json> {
      if (--polls_left > 0) return std::nullopt;
      return Json("done");
    });
  });
  NoSession session;
  Exchange exchange = d.handle(R"({"jsonrpc":"2.0","id":9,"method":"slow"})", session);
  EXPECT_FALSE(exchange.poll());
  EXPECT_FALSE(exchange.poll());
  EXPECT_TRUE(exchange.poll());
  EXPECT_EQ(Json::parse(exchange.response())["result"], "done");
}

TEST(JsonRpc, ALaterReplyMayFailWithItsError) {
  Dispatcher d;
  d.add({"late_error", "", "fails when polled"}, [](const Params&, Session&) {
    return Reply::later([]() -> std::optional<Json> { throw RpcError(kTimeout, "too slow"); });
  });
  const Json a = answer(d, R"({"jsonrpc":"2.0","id":1,"method":"late_error"})");
  EXPECT_EQ(error_code(a), kTimeout);
  EXPECT_EQ(d.counters().errors, 1u);
}

TEST(JsonRpc, BytesThatAreNotUtf8AreReplacedInTheAnswer) {
  Dispatcher d;
  add_test_methods(d);
  // An unknown method name with an invalid byte is echoed in the error message.
  const std::string line = "{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"x\xff\"}";
  NoSession session;
  Exchange exchange = d.handle(line, session);
  ASSERT_TRUE(exchange.poll());
  const std::string response = exchange.response();
  const Json a = Json::parse(response, nullptr, false);
  ASSERT_FALSE(a.is_discarded()) << response;
  EXPECT_TRUE(a.contains("error"));
}

TEST(JsonRpc, ANumberBeyondADoubleIsAParseErrorNotAnInternalError) {
  Dispatcher d;
  add_test_methods(d);
  for (const char* line : {R"({"jsonrpc":"2.0","id":1,"method":"echo","params":{"text":1e400}})",
                           R"({"jsonrpc":"2.0","id":-1e400,"method":"echo"})",
                           R"([{"jsonrpc":"2.0","id":1,"method":"echo","params":{"text":"a"}},
                               {"jsonrpc":"2.0","id":2,"method":"echo","params":{"x":1e999}}])"}) {
    const Json a = answer(d, line);
    ASSERT_TRUE(a.is_object()) << a;
    EXPECT_EQ(error_code(a), kParseError) << line;
    EXPECT_NE(a["error"]["message"].get<std::string>().find("number overflow"), std::string::npos)
        << a;
    EXPECT_TRUE(a["id"].is_null());
  }
}

TEST(JsonRpc, NotificationsAreNeverAnsweredWhateverTheirParams) {
  Dispatcher d;
  add_test_methods(d);
  NoSession session;
  for (const char* line : {R"({"jsonrpc":"2.0","method":"echo","params":["x"]})",
                           R"({"jsonrpc":"2.0","method":"echo","params":"x"})",
                           R"({"jsonrpc":"2.0","method":"echo","params":3})",
                           R"({"jsonrpc":"2.0","method":"echo","params":null})",
                           R"({"jsonrpc":"2.0","method":"echo","params":{"text":7}})",
                           R"([{"jsonrpc":"2.0","method":"echo","params":[1,2]},
                               {"jsonrpc":"2.0","method":"nope","params":"x"}])"}) {
    Exchange exchange = d.handle(line, session);
    EXPECT_TRUE(exchange.poll());
    EXPECT_EQ(exchange.response(), "") << line;
  }
  // With an id, the same mistakes are answered.
  EXPECT_EQ(error_code(answer(d, R"({"jsonrpc":"2.0","id":1,"method":"echo","params":[1]})")),
            kInvalidParams);
  EXPECT_EQ(error_code(answer(d, R"({"jsonrpc":"2.0","id":1,"method":"echo","params":"x"})")),
            kInvalidRequest);
}

// The examples of the JSON-RPC 2.0 specification (section 7), with "subtract" taking named
// params: jointd takes no positional ones, so those examples get -32602 instead of a result.
TEST(JsonRpc, TheSpecificationsExamplesGetItsAnswers) {
  Dispatcher d;
  int updates = 0;
  d.add({"subtract", "minuend, subtrahend", "minuend - subtrahend"},
        [](const Params& params, Session&) -> Reply {
          params.allow_only({"minuend", "subtrahend"});
          return Json(params.required("minuend").get<int>() -
                      params.required("subtrahend").get<int>());
        });
  d.add({"update", "", "counts"}, [&](const Params&, Session&) -> Reply {
    ++updates;
    return Json(nullptr);
  });
  d.add({"get_data", "", "data"}, [](const Params&, Session&) -> Reply {
    return Json::array({"hello", 5});
  });
  const auto check = [&](const char* line, const char* expected) {
    NoSession session;
    Exchange exchange = d.handle(line, session);
    ASSERT_TRUE(exchange.poll());
    if (expected == nullptr) {
      EXPECT_EQ(exchange.response(), "") << line;
      return;
    }
    Json got = Json::parse(exchange.response());
    // Our messages say more than the spec's; the codes, ids and results must match.
    const auto strip = [](Json& m) {
      if (m.contains("error")) m["error"].erase("message");
    };
    if (got.is_array()) {
      for (Json& m : got) strip(m);
    } else {
      strip(got);
    }
    EXPECT_EQ(got, Json::parse(expected)) << line;
  };
  check(
      R"({"jsonrpc": "2.0", "method": "subtract", "params": {"subtrahend": 23, "minuend": 42}, "id": 3})",
      R"({"jsonrpc": "2.0", "result": 19, "id": 3})");
  check(R"({"jsonrpc": "2.0", "method": "subtract", "params": [42, 23], "id": 1})",
        R"({"jsonrpc": "2.0", "error": {"code": -32602}, "id": 1})");
  check(R"({"jsonrpc": "2.0", "method": "update", "params": [1,2,3,4,5]})", nullptr);
  check(R"({"jsonrpc": "2.0", "method": "foobar"})", nullptr);
  check(R"({"jsonrpc": "2.0", "method": "foobar", "id": "1"})",
        R"({"jsonrpc": "2.0", "error": {"code": -32601}, "id": "1"})");
  check(R"({"jsonrpc": "2.0", "method": "foobar, "params": "bar", "baz])",
        R"({"jsonrpc": "2.0", "error": {"code": -32700}, "id": null})");
  check(R"({"jsonrpc": "2.0", "method": 1, "params": "bar"})",
        R"({"jsonrpc": "2.0", "error": {"code": -32600}, "id": null})");
  check(R"([
  {"jsonrpc": "2.0", "method": "sum", "params": [1,2,4], "id": "1"},
  {"jsonrpc": "2.0", "method"
])",
        R"({"jsonrpc": "2.0", "error": {"code": -32700}, "id": null})");
  check("[]", R"({"jsonrpc": "2.0", "error": {"code": -32600}, "id": null})");
  check("[1]", R"([{"jsonrpc": "2.0", "error": {"code": -32600}, "id": null}])");
  check("[1,2,3]", R"([{"jsonrpc": "2.0", "error": {"code": -32600}, "id": null},
                       {"jsonrpc": "2.0", "error": {"code": -32600}, "id": null},
                       {"jsonrpc": "2.0", "error": {"code": -32600}, "id": null}])");
  check(R"([
        {"jsonrpc": "2.0", "method": "sum", "params": [1,2,4], "id": "1"},
        {"jsonrpc": "2.0", "method": "notify_hello", "params": [7]},
        {"jsonrpc": "2.0", "method": "subtract", "params": [42,23], "id": "2"},
        {"foo": "boo"},
        {"jsonrpc": "2.0", "method": "foo.get", "params": {"name": "myself"}, "id": "5"},
        {"jsonrpc": "2.0", "method": "get_data", "id": "9"}
    ])",
        R"([
        {"jsonrpc": "2.0", "error": {"code": -32601}, "id": "1"},
        {"jsonrpc": "2.0", "error": {"code": -32602}, "id": "2"},
        {"jsonrpc": "2.0", "error": {"code": -32600}, "id": null},
        {"jsonrpc": "2.0", "error": {"code": -32601}, "id": "5"},
        {"jsonrpc": "2.0", "result": ["hello", 5], "id": "9"}
    ])");
  check(R"([
        {"jsonrpc": "2.0", "method": "notify_sum", "params": [1,2,4]},
        {"jsonrpc": "2.0", "method": "update", "params": [7]}
    ])",
        nullptr);
  EXPECT_EQ(updates, 0);  // positional params are refused, even silently
}

// A dispatcher with a read-only "get", an operator "set" with its own audit, a "reset" registered
// without an access level, and a "slow_set" that answers after a poll.
class OperatorAccess : public ::testing::Test {
 protected:
  OperatorAccess() {
    d_.set_operators("root and group robot");
    d_.add({"get", "", "reads", control::Access::kReadOnly},
           [this](const Params&, Session&) -> Reply { return Json(value_); });
    d_.add({"set", "value", "writes", control::Access::kOperator,
            [](const Json& params, const Json& result) {
              return fmt::format("x {} -> {}", result.at("previous").dump(),
                                 params.at("value").dump());
            }},
           [this](const Params& params, Session&) -> Reply {
             const int previous = value_;
             value_ = params.required("value").get<int>();
             return Json{{"previous", previous}};
           });
    d_.add({"reset", "", "added by someone who did not think of access"},
           [this](const Params&, Session&) -> Reply {
             value_ = 0;
             return Json{{"reset", true}};
           });
    d_.add({"slow_set", "", "answers on the second poll", control::Access::kOperator},
           [](const Params&, Session&) -> Reply {
             auto polls = std::make_shared<int>(0);
             return Reply::later([polls]() -> std::optional<Json> {
               if (++*polls < 2) return std::nullopt;
               return Json{{"done", true}};
             });
           });
    log_ = std::make_shared<spdlog::sinks::ostream_sink_mt>(text_);
    previous_ = spdlog::default_logger();
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("test", log_));
  }
  ~OperatorAccess() override { spdlog::set_default_logger(previous_); }

  Json call(control::Access as, const std::string& line) {
    NoSession session(as);
    Exchange exchange = d_.handle(line, session);
    while (!exchange.poll()) {
    }
    const std::string response = exchange.response();
    return response.empty() ? Json() : Json::parse(response);
  }
  std::string log() const { return text_.str(); }

  Dispatcher d_;
  int value_ = 5;
  std::ostringstream text_;
  std::shared_ptr<spdlog::sinks::ostream_sink_mt> log_;
  std::shared_ptr<spdlog::logger> previous_;
};

TEST_F(OperatorAccess, AReadOnlyPeerMayReadButIsRefusedEveryOperatorMethodNamingWhoMay) {
  constexpr auto kReadOnly = control::Access::kReadOnly;
  EXPECT_EQ(call(kReadOnly, R"({"jsonrpc":"2.0","id":1,"method":"get"})")["result"], 5);
  for (const char* line : {R"({"jsonrpc":"2.0","id":2,"method":"set","params":{"value":9}})",
                           R"({"jsonrpc":"2.0","id":3,"method":"reset"})",
                           R"({"jsonrpc":"2.0","id":4,"method":"slow_set"})"}) {
    const Json refused = call(kReadOnly, line);
    EXPECT_EQ(error_code(refused), kNotPermitted) << refused;
    EXPECT_EQ(refused["error"]["message"].get<std::string>().find("is for operators (root and "
                                                                  "group robot); uid 1234 may "
                                                                  "only read") == std::string::npos,
              false)
        << refused;
    EXPECT_EQ(refused["error"]["data"]["needs"], "operator");
  }
  EXPECT_EQ(value_, 5);  // no handler ran
  EXPECT_NE(log().find("[warning] control: uid 1234 pid 4242 refused set: read-only peer"),
            std::string::npos)
      << log();
  // An operator may do both.
  EXPECT_EQ(
      call(control::Access::kOperator,
           R"({"jsonrpc":"2.0","id":5,"method":"set","params":{"value":9}})")["result"]["previous"],
      5);
  EXPECT_EQ(
      call(control::Access::kOperator, R"({"jsonrpc":"2.0","id":6,"method":"get"})")["result"], 9);
}

TEST_F(OperatorAccess, EveryAnsweredOperatorCallIsLoggedWithThePeerAndWhatChanged) {
  constexpr auto kOperator = control::Access::kOperator;
  call(kOperator, R"({"jsonrpc":"2.0","id":1,"method":"set","params":{"value":7}})");
  EXPECT_NE(log().find("[info] control: uid 1234 pid 4242 set: x 5 -> 7\n"), std::string::npos)
      << log();
  // Without an audit of its own: the params and the result; a notification is logged too.
  call(kOperator, R"({"jsonrpc":"2.0","method":"reset"})");
  EXPECT_EQ(value_, 0);
  EXPECT_NE(log().find("control: uid 1234 pid 4242 reset: params null, result {\"reset\":true}"),
            std::string::npos)
      << log();
  // A later answer is logged when it comes; a failed call says why; reads are not logged.
  call(kOperator, R"({"jsonrpc":"2.0","id":2,"method":"slow_set"})");
  EXPECT_NE(log().find("slow_set: params null, result {\"done\":true}"), std::string::npos)
      << log();
  call(kOperator, R"({"jsonrpc":"2.0","id":3,"method":"set","params":{"valeu":1}})");
  EXPECT_NE(log().find("uid 1234 pid 4242 set not done (-32602): missing parameter \"value\""),
            std::string::npos)
      << log();
  call(kOperator, R"({"jsonrpc":"2.0","id":4,"method":"get"})");
  EXPECT_EQ(log().find(" get"), std::string::npos) << log();
  // A call whose connection closed before its answer may have changed something: logged too.
  NoSession session(kOperator);
  Exchange exchange = d_.handle(R"({"jsonrpc":"2.0","id":5,"method":"slow_set"})", session);
  ASSERT_FALSE(exchange.poll());
  exchange.abandon();
  EXPECT_NE(log().find("uid 1234 pid 4242 slow_set: params null; the connection closed before its "
                       "answer"),
            std::string::npos)
      << log();
}

TEST(JsonRpc, AMethodRegisteredTwiceIsABug) {
  Dispatcher d;
  add_test_methods(d);
  EXPECT_THROW(d.add({"echo", "", "again"}, [](const Params&, Session&) -> Reply { return {1}; }),
               std::logic_error);
}

TEST(PeerPolicy, OperatorsAreRootJointdItselfAndMembersOfTheOperatorGroup) {
  ControlSettings settings;
  const uid_t daemon_uid = 998;
  EXPECT_EQ(access_of({1, 0, 0, {}}, settings, daemon_uid), control::Access::kOperator);
  EXPECT_EQ(access_of({1, 998, 998, {}}, settings, daemon_uid), control::Access::kOperator);
  EXPECT_EQ(access_of({1, 1000, 60, {60}}, settings, daemon_uid), control::Access::kReadOnly);
  settings.operator_group = 60;
  EXPECT_EQ(access_of({1, 1000, 60, {}}, settings, daemon_uid), control::Access::kOperator);
  EXPECT_EQ(access_of({1, 1000, 1000, {27, 60}}, settings, daemon_uid), control::Access::kOperator);
  EXPECT_EQ(access_of({1, 1000, 1000, {27}}, settings, daemon_uid), control::Access::kReadOnly);
  EXPECT_NE(
      operators_description(settings, daemon_uid).find("gid 60, daemon.control.operator_group"),
      std::string::npos);
}

TEST(PeerPolicy, AdmitsRootItselfListedUsersAndMembersOfListedGroups) {
  ControlSettings settings;
  settings.allow_uids = {1000};
  settings.allow_gids = {50};
  const uid_t daemon_uid = 998;
  EXPECT_TRUE(peer_allowed({1, 0, 0, {}}, settings, daemon_uid));
  EXPECT_TRUE(peer_allowed({1, 998, 998, {}}, settings, daemon_uid));
  EXPECT_TRUE(peer_allowed({1, 1000, 1000, {}}, settings, daemon_uid));
  EXPECT_TRUE(peer_allowed({1, 1001, 50, {}}, settings, daemon_uid));          // primary group
  EXPECT_TRUE(peer_allowed({1, 1001, 1001, {27, 50}}, settings, daemon_uid));  // supplementary
  EXPECT_FALSE(peer_allowed({1, 1001, 1001, {27}}, settings, daemon_uid));
  EXPECT_FALSE(peer_allowed({1, 65534, 65534, {}}, settings, daemon_uid));
}

}  // namespace
}  // namespace jointd::control
