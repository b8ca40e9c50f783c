// The control socket's JSON-RPC 2.0 layer on its own: every kind of malformed line gets the error
// the spec prescribes, notifications are never answered, batches come back as arrays, a handler
// may answer later, and the peer policy admits exactly who it should.
#include <gtest/gtest.h>

#include <string>

#include "control/dispatcher.hpp"
#include "control/json_rpc.hpp"
#include "control/server.hpp"

namespace jointd::control {
namespace {

class NoSession : public Session {
 public:
  explicit NoSession(Access access = Access::kOperator) : peer_{4242, 1234, access} {}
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
